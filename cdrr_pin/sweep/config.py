"""Sweep files: parse and validate a Monte Carlo / grid study over a base scenario.

A sweep file (TOML) names a base scenario, the controllers to compare, the sampled parameters
and their distributions, the number of samples and a seed; its format is the spec
:class:`cdrr_pin.schema.sweep.SweepFile` (an example: ``cdrr_pin/sweep/example_sweep.toml``).

What each parameter changes in the base scenario (see :func:`cdrr_pin.sweep.task.vary`):

- ``mass_scale`` [-]: replaces the scale of every uncertainty window of the base scenario; a
  base without windows gets one window over the whole run ``[0, duration)``.
- ``disturbance_amplitude`` [N]: Ω's amplitude on every cable (the base needs a disturbance).
- ``disturbance_start`` [s]: the window's start; its length stays the base's unless
  ``disturbance_length`` [s] is sampled too.
- ``kp_scale``, ``kd_scale`` [-]: multiply the ``kp`` / ``kd`` gains of every compared controller.

Distributions: ``uniform`` (low, high), ``loguniform`` (low > 0, high), ``normal`` (mean, std,
clipped to low and high: low is required, and so is high for a parameter with an upper bound),
``choice`` (values: drawn at random), ``grid`` (values: the grid
parameters' Cartesian product, sample i takes point ``i mod size``) and ``fixed`` (value).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cdrr_pin._toml import read_toml
from cdrr_pin.errors import ScenarioError, SizeError
from cdrr_pin.paper.scenario import paper_scenario_path
from cdrr_pin.scenario.config import Scenario, load_scenario
from cdrr_pin.schema.decode import decode
from cdrr_pin.schema.sweep import (
    DISTRIBUTIONS,
    MAX_RUNS,
    PARAMETERS,
    ParameterTable,
    SweepFile,
)

__all__ = [
    "DISTRIBUTIONS",
    "MAX_RUNS",
    "PARAMETERS",
    "ParameterSpec",
    "Sweep",
    "definition_digest",
    "load_sweep",
    "parse_sweep",
]

#: Keys left out of the definition hash: they do not change any sample's result.
_UNHASHED = ("name", "description", "samples")


@dataclass(frozen=True)
class ParameterSpec:
    """One sampled parameter: its name, distribution and the distribution's arguments."""

    name: str
    distribution: str
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    std: float = math.nan
    values: tuple[float, ...] = ()


@dataclass(frozen=True)
class Sweep:
    """A validated sweep definition (picklable: it travels to the workers).

    Attributes:
        source: The sweep file, for messages.
        name: A label for tables and figures.
        base: The base scenario (already validated).
        controllers: Controller labels of the base to compare (one run each per sample).
        samples: Number of samples; sample i is fixed by ``(seed, i)`` alone.
        seed: The seed of every draw.
        duration: Simulated time per run [s] (the base's unless overridden).
        allocator: The tension allocator (the base's unless overridden).
        parameters: The sampled parameters, in the file's order.
        digest: SHA-256 of everything that decides a sample's result (hex).
    """

    source: str
    name: str
    description: str
    base: Scenario
    controllers: tuple[str, ...]
    samples: int
    seed: int
    duration: float
    allocator: str
    parameters: tuple[ParameterSpec, ...]
    digest: str

    @property
    def total(self) -> int:
        """Number of runs: samples × controllers."""
        return self.samples * len(self.controllers)

    def parameter(self, name: str) -> ParameterSpec | None:
        """The spec of parameter ``name``, or None when it is not sampled."""
        for p in self.parameters:
            if p.name == name:
                return p
        return None


def _parameter(name: str, p: ParameterTable) -> ParameterSpec:
    """The sampled parameter of a (validated) ``[parameters.NAME]`` table."""
    if p.distribution in ("choice", "grid"):
        return ParameterSpec(name, p.distribution, values=p.values or ())
    if p.distribution == "fixed":
        return ParameterSpec(name, p.distribution, values=(float(p.value or 0.0),))
    low = -math.inf if p.low is None else p.low
    high = math.inf if p.high is None else p.high
    if p.distribution == "normal":
        return ParameterSpec(
            name, p.distribution, low=low, high=high, mean=float(p.mean or 0.0), std=p.std or 0.0
        )
    return ParameterSpec(name, p.distribution, low=low, high=high)


def _file_bytes(path: str | None) -> bytes:
    if path is None:
        return b""
    try:
        return Path(path).read_bytes()
    except OSError:
        return b""  # the scenario loader already reported unreadable files


def definition_digest(data: Mapping[str, Any], base_file: Path, base: Scenario) -> str:
    """SHA-256 (hex) of the sweep's definition and the files its results depend on.

    Covers the sweep table except ``name``, ``description`` and ``samples`` (so a sweep can be
    extended by raising ``samples``), the base scenario file and every file it reads (its URDF,
    its cable set and each patient's, :meth:`~cdrr_pin.scenario.config.Scenario.input_files`).
    """
    h = hashlib.sha256()
    kept = {k: v for k, v in data.items() if k not in _UNHASHED}
    h.update(json.dumps(kept, sort_keys=True, default=str).encode())
    robot = (base.robot.urdf, base.robot.cables)  # hashed as before, also when absent
    files = (*robot, *(f for f in base.input_files() if f not in robot))
    for content in (base_file.read_bytes(), *map(_file_bytes, files)):
        h.update(hashlib.sha256(content).digest())
    return h.hexdigest()


def parse_sweep(
    data: Mapping[str, Any], source: str = "<sweep>", base_dir: Path | None = None
) -> Sweep:
    """Validate a parsed sweep TOML document and build a :class:`Sweep`.

    Args:
        data: The parsed TOML document.
        source: Its file name, for messages.
        base_dir: Directory that a relative ``base`` path is relative to (default: cwd).

    Raises:
        ScenarioError: A key is unknown, missing, of the wrong type or out of range (the message
            names the key and what was expected), or the base scenario is invalid.
    """
    base_dir = base_dir or Path.cwd()

    def fail(key: str, message: str) -> ScenarioError:
        return ScenarioError(source, key, message)

    spec = decode(SweepFile, data, fail, base=base_dir)
    base_file = (
        paper_scenario_path() if spec.base == "paper" else Path(os.path.expanduser(spec.base))
    )
    if not base_file.is_absolute():
        base_file = base_dir / base_file
    base = load_scenario(base_file)
    if base.session.repetitions > 1:  # a run would be the whole session, not one motion
        raise fail(
            "base",
            f"the base scenario {base.source} is a therapy session of "
            f"{base.session.repetitions} repetitions ([session] repetitions); a sweep's run is "
            f"one motion of duration = {base.duration:g} s (its uncertainty window, the "
            "length of its records): sweep a copy of the base with repetitions = 1",
        )
    if len(base.patients) > 1:  # a sweep's run is a controller, not a case naming a patient
        raise fail(
            "base",
            f"the base scenario {base.source} has {len(base.patients)} patients "
            f"({', '.join(base.patients)}) and a sweep's run names no case to choose one: "
            "sweep a copy of the base with one patient ([patient], or one [patients.NAME])",
        )

    for c in spec.controllers:
        if c not in base.controllers:
            raise fail(
                "controllers",
                f"{c!r} is not a controller of {base.source}; "
                f"expected one of {sorted(base.controllers)}",
            )
    runs = spec.samples * len(spec.controllers)
    if runs > MAX_RUNS:
        raise SizeError(
            f"{source}: key 'samples' = {spec.samples} with {len(spec.controllers)} controller(s)",
            f"{runs:.3g} runs (one record file each)",
            f"the {MAX_RUNS:,} runs a sweep may hold",
            "lower samples, or split the study into several sweeps",
        )
    duration = base.duration if spec.duration is None else spec.duration
    if duration < base.simulation.dt:
        raise fail(
            "duration",
            f"expected a number >= the base's step dt = {base.simulation.dt:g} s, got {duration:g}",
        )
    allocator = spec.allocator or base.simulation.allocator
    params = tuple(_parameter(name, table) for name, table in spec.parameters.items())
    dist_params = [p.name for p in params if p.name.startswith("disturbance_")]
    if dist_params and base.disturbance.kind == "none":
        raise fail(
            f"parameters.{dist_params[0]}",
            f"the base scenario {base.source} "
            "has no disturbance; give it a [disturbance] table with a kind",
        )

    return Sweep(
        source=source,
        name=spec.name or Path(source).stem,
        description=spec.description,
        base=base,
        controllers=spec.controllers,
        samples=spec.samples,
        seed=spec.seed,
        duration=duration,
        allocator=allocator,
        parameters=params,
        digest=definition_digest(data, base_file, base),
    )


def load_sweep(path: str | os.PathLike[str]) -> Sweep:
    """Read and validate a sweep TOML file.

    Raises:
        ScenarioError: Missing or unreadable file, invalid TOML, or an invalid key.
    """
    p = Path(path)
    data = read_toml(p, "sweep file", lambda f, msg: ScenarioError(f, "(file)", msg))
    return parse_sweep(data, source=str(p), base_dir=p.parent)
