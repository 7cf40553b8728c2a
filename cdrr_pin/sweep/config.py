"""Sweep files: parse and validate a Monte Carlo / grid study over a base scenario.

A sweep file (TOML) names a base scenario, the controllers to compare, the sampled parameters
and their distributions, the number of samples and a seed::

    base = "paper"                 # the shipped scenario, or a path relative to this file
    controllers = ["lyapunov", "computed_torque_like_compensated"]
    samples = 200
    seed = 2024
    duration = 10.0                # [s] optional: simulate only this long

    [parameters.mass_scale]        # the plant's mass factor in the base's uncertainty windows
    distribution = "uniform"
    low = 0.8
    high = 1.3

What each parameter changes in the base scenario (see :func:`cdrr_pin.sweep.task.vary`):

- ``mass_scale`` [-]: replaces the scale of every uncertainty window of the base scenario; a
  base without windows gets one window over the whole run ``[0, duration)``.
- ``disturbance_amplitude`` [N]: Ω's amplitude on every cable (the base needs a disturbance).
- ``disturbance_start`` [s]: the window's start; its length stays the base's unless
  ``disturbance_length`` [s] is sampled too.
- ``kp_scale``, ``kd_scale`` [-]: multiply the ``kp`` / ``kd`` gains of every compared controller.

Distributions: ``uniform`` (low, high), ``loguniform`` (low > 0, high), ``normal`` (mean, std,
optional low/high to clip), ``choice`` (values: drawn at random), ``grid`` (values: the grid
parameters' Cartesian product, sample i takes point ``i mod size``) and ``fixed`` (value).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cdrr_pin._toml import read_toml
from cdrr_pin.errors import ScenarioError
from cdrr_pin.paper.scenario import paper_scenario_path
from cdrr_pin.scenario.config import (
    MAX_DISTURBANCE,
    MAX_MASS_SCALE,
    Scenario,
    load_scenario,
)

_TOP = {
    "name",
    "description",
    "base",
    "controllers",
    "samples",
    "seed",
    "duration",
    "allocator",
    "parameters",
}
#: Sampled parameters and the open/closed range of values they accept.
PARAMETERS: dict[str, tuple[float, float, bool, str]] = {
    # name: (low, high, low is strict, units)
    "mass_scale": (0.0, MAX_MASS_SCALE, True, "-"),
    "disturbance_amplitude": (-MAX_DISTURBANCE, MAX_DISTURBANCE, False, "N"),
    "disturbance_start": (0.0, math.inf, False, "s"),
    "disturbance_length": (0.0, math.inf, True, "s"),
    "kp_scale": (0.0, math.inf, True, "-"),
    "kd_scale": (0.0, math.inf, True, "-"),
}
DISTRIBUTIONS: dict[str, set[str]] = {
    "uniform": {"low", "high"},
    "loguniform": {"low", "high"},
    "normal": {"mean", "std", "low", "high"},
    "choice": {"values"},
    "grid": {"values"},
    "fixed": {"value"},
}
_REQUIRED: dict[str, set[str]] = {
    "uniform": {"low", "high"},
    "loguniform": {"low", "high"},
    "normal": {"mean", "std"},
    "choice": {"values"},
    "grid": {"values"},
    "fixed": {"value"},
}
_LABEL = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9_.-]*$")
#: Largest number of runs (samples × controllers) of one sweep: one record file each, and
#: the list of pending runs is built in memory.
MAX_RUNS = 10_000_000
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


def _fail(source: str, key: str, problem: str) -> ScenarioError:
    return ScenarioError(source, key, problem)


def _number(source: str, table: Mapping[str, Any], key: str, full: str) -> float:
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(source, full, f"expected a finite number, got {value!r}")
    return float(value)


def _check_range(source: str, full: str, name: str, value: float) -> None:
    low, high, strict, units = PARAMETERS[name]
    if (value <= low if strict else value < low) or value > high:
        rel = ">" if strict else ">="
        upper = f" and <= {high:g}" if math.isfinite(high) else ""
        raise _fail(source, full, f"{name} must be {rel} {low:g}{upper} [{units}], got {value:g}")


def _parameter(source: str, name: str, table: Any) -> ParameterSpec:
    key = f"parameters.{name}"
    if name not in PARAMETERS:
        raise _fail(source, key, f"unknown parameter; expected one of {sorted(PARAMETERS)}")
    if not isinstance(table, Mapping):
        raise _fail(source, key, "expected a table with distribution = ... and its arguments")
    dist = table.get("distribution")
    if dist not in DISTRIBUTIONS:
        raise _fail(
            source, f"{key}.distribution", f"expected one of {sorted(DISTRIBUTIONS)}, got {dist!r}"
        )
    allowed = DISTRIBUTIONS[dist] | {"distribution"}
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise _fail(
            source,
            f"{key}.{unknown[0]}",
            f"unknown key for a {dist} distribution; expected {sorted(allowed)}",
        )
    missing = sorted(_REQUIRED[dist] - set(table))
    if missing:
        raise _fail(
            source,
            f"{key}.{missing[0]}",
            f"missing; a {dist} distribution needs {sorted(_REQUIRED[dist])}",
        )
    nums = {
        k: _number(source, table, k, f"{key}.{k}")
        for k in table
        if k not in ("distribution", "values")
    }
    if dist in ("choice", "grid"):
        raw = table["values"]
        if (
            not isinstance(raw, list)
            or not raw
            or not all(
                isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)
                for x in raw
            )
        ):
            raise _fail(
                source, f"{key}.values", f"expected a non-empty list of finite numbers, got {raw!r}"
            )
        values = tuple(float(x) for x in raw)
        for v in values:
            _check_range(source, f"{key}.values", name, v)
        return ParameterSpec(name, dist, values=values)
    if dist == "fixed":
        _check_range(source, f"{key}.value", name, nums["value"])
        return ParameterSpec(name, dist, values=(nums["value"],))
    if dist == "normal":
        if nums["std"] < 0.0:
            raise _fail(source, f"{key}.std", f"expected a number >= 0, got {nums['std']:g}")
        for k in ("low", "high"):
            if k in nums:
                _check_range(source, f"{key}.{k}", name, nums[k])
        lo, hi = nums.get("low", -math.inf), nums.get("high", math.inf)
        if hi <= lo:
            raise _fail(source, f"{key}.high", f"expected high > low = {lo:g}, got {hi:g}")
        return ParameterSpec(name, dist, low=lo, high=hi, mean=nums["mean"], std=nums["std"])
    lo, hi = nums["low"], nums["high"]
    if dist == "loguniform" and lo <= 0.0:
        raise _fail(source, f"{key}.low", f"a loguniform distribution needs low > 0, got {lo:g}")
    _check_range(source, f"{key}.low", name, lo)
    _check_range(source, f"{key}.high", name, hi)
    if hi < lo:
        raise _fail(source, f"{key}.high", f"expected high >= low = {lo:g}, got {hi:g}")
    return ParameterSpec(name, dist, low=lo, high=hi)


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
    extended by raising ``samples``), the base scenario file and its URDF and cable files.
    """
    h = hashlib.sha256()
    kept = {k: v for k, v in data.items() if k not in _UNHASHED}
    h.update(json.dumps(kept, sort_keys=True, default=str).encode())
    for content in (base_file.read_bytes(), _file_bytes(base.urdf), _file_bytes(base.cables)):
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
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise _fail(source, unknown[0], f"unknown key; expected one of {sorted(_TOP)}")
    for key in ("name", "description", "base", "allocator"):
        if key in data and not isinstance(data[key], str):
            raise _fail(source, key, f"expected a string, got {data[key]!r}")
    if "base" not in data:
        raise _fail(source, "base", 'missing; expected "paper" or a scenario file path')
    base_name = data["base"]
    base_file = (
        paper_scenario_path() if base_name == "paper" else Path(os.path.expanduser(base_name))
    )
    if not base_file.is_absolute():
        base_file = base_dir / base_file
    base = load_scenario(base_file)

    ctrls = data.get("controllers")
    if not isinstance(ctrls, list) or not ctrls or not all(isinstance(c, str) for c in ctrls):
        raise _fail(
            source,
            "controllers",
            f"expected a non-empty list of controller labels of "
            f"the base scenario ({sorted(base.controllers)}), got {ctrls!r}",
        )
    for c in ctrls:
        if c not in base.controllers:
            raise _fail(
                source,
                "controllers",
                f"{c!r} is not a controller of {base.source}; "
                f"expected one of {sorted(base.controllers)}",
            )
        if not _LABEL.match(c):
            raise _fail(
                source,
                "controllers",
                f"label {c!r} must use only letters, digits, "
                f"'_', '.' and '-', not starting with '.' (it names the result files)",
            )
    if len(set(ctrls)) != len(ctrls):
        raise _fail(source, "controllers", f"duplicate labels in {ctrls!r}")

    for key in ("samples", "seed"):
        value = data.get(key)
        if isinstance(value, bool) or not isinstance(value, int):
            raise _fail(source, key, f"expected an integer, got {value!r}")
    samples, seed = int(data["samples"]), int(data["seed"])
    if samples < 1:
        raise _fail(source, "samples", f"expected an integer >= 1, got {samples}")
    if seed < 0:
        raise _fail(source, "seed", f"expected an integer >= 0, got {seed}")
    runs = samples * len(ctrls)
    if runs > MAX_RUNS:
        from cdrr_pin.errors import SizeError

        raise SizeError(
            f"{source}: key 'samples' = {samples} with {len(ctrls)} controller(s)",
            f"{runs:.3g} runs (one record file each)",
            f"the {MAX_RUNS:,} runs a sweep may hold",
            "lower samples, or split the study into several sweeps",
        )

    duration = base.duration
    if "duration" in data:
        duration = _number(source, data, "duration", "duration")
        if duration < base.dt or duration <= 0.0:
            raise _fail(
                source,
                "duration",
                f"expected a number >= the base's step dt = {base.dt:g} s, got {duration:g}",
            )
    allocator = data.get("allocator", base.allocator)

    raw = data.get("parameters", {})
    if not isinstance(raw, Mapping):
        raise _fail(source, "parameters", "expected a table of [parameters.NAME] tables")
    params = tuple(_parameter(source, name, table) for name, table in raw.items())
    dist_params = [p.name for p in params if p.name.startswith("disturbance_")]
    if dist_params and base.disturbance.kind == "none":
        raise _fail(
            source,
            f"parameters.{dist_params[0]}",
            f"the base scenario {base.source} "
            "has no disturbance; give it a [disturbance] table with a kind",
        )

    return Sweep(
        source=source,
        name=data.get("name", Path(source).stem),
        description=data.get("description", ""),
        base=base,
        controllers=tuple(ctrls),
        samples=samples,
        seed=seed,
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
