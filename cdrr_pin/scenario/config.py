"""Scenario files: parse and validate a study's TOML definition (e.g. ``paper/paper.toml``).

Every error names the file, the key (dotted, e.g. ``controllers.lyapunov.kp``) and what was
expected. Angles are typed in degrees in the file (keys ending in ``_deg``) and converted to
radians here; everything else is SI.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from cdrr_pin._defaults import DEFAULT_DT
from cdrr_pin._toml import read_toml
from cdrr_pin.allocation import ALLOCATOR_NAMES, DEFAULT_ALLOCATOR
from cdrr_pin.errors import ScenarioError
from cdrr_pin.planning import MODES, PlannerParams
from cdrr_pin.sim.integrators import DEFAULT_INTEGRATOR, INTEGRATOR_NAMES
from cdrr_pin.sim.loop import CABLE_UPDATES, DEFAULT_CABLE_UPDATE

_TOP = {
    "name",
    "description",
    "duration",
    "robot",
    "initial",
    "trajectory",
    "simulation",
    "uncertainty",
    "disturbance",
    "metrics",
    "controllers",
    "cases",
    "workspace",  # read by cdrr_pin.workspace.config (maps of `cdrr-pin workspace`)
}
_ROBOT = {"urdf", "cables", "hand_frame", "joints"}
_INITIAL = {"q0_deg"}
_TRAJ = {
    "path",
    "jla",
    "mode",
    "b0",
    "rho_deg",
    "l_e",
    "l_s",
    "task_gain",
    "plan_dt",
    "limit_guard",
    "guard_margin_deg",
}
_SIM = {"dt", "integrator", "cable_update", "allocator", "allocator_options", "plant"}
_DIST = {"kind", "amplitude", "frequency", "start", "end"}
_METRICS = {"track_from", "tension_from"}
_CASE = {"name", "controller", "uncertainty", "disturbance", "same_as", "allocator"}
#: Largest disturbance amplitude [N] (the cable set's largest tension bound).
MAX_DISTURBANCE = 1e6  # [N]
#: Largest plant mass factor [-]: a thousand times the model's masses is no longer uncertainty.
MAX_MASS_SCALE = 1e3

#: Allocator options that are not numbers (every other option must be a number or a list).
ALLOCATOR_OPTION_KINDS = {
    "fallback": "bool",
    "strict": "bool",
    "reference": "numeric_or_str",
    "settings": "table",
    "solver": "numeric_or_str",
}
#: Names that become file names (cases: ``CASE.npz``): letters, digits, ``_ . -``, not
#: starting with a dot (no path separators, no ``..``, no hidden files).
FILE_NAME = re.compile(r"^[A-Za-z0-9_-][A-Za-z0-9_.-]*$")
PATHS = ("paper", "cross_body_reach")
DISTURBANCE_KINDS = ("none", "cosine", "sine", "constant")
PLANTS = ("pinocchio", "mujoco")


@dataclass(frozen=True)
class ControllerSpec:
    """A controller of the scenario: its label, its kind (a ``make_controller`` name), params."""

    label: str
    kind: str
    params: dict[str, Any]


@dataclass(frozen=True)
class CaseSpec:
    """One run: a controller with or without the uncertainty and the disturbance.

    ``same_as`` names an earlier case whose simulation this one reuses (identical inputs).
    """

    name: str
    controller: str = ""
    uncertainty: bool = False
    disturbance: bool = False
    same_as: str | None = None
    allocator: str | None = None


@dataclass(frozen=True)
class DisturbanceSpec:
    """Ω(t) = amplitude · f(frequency · t) on every cable in [start, end) [N, rad/s, s]."""

    kind: str = "none"
    amplitude: float | tuple[float, ...] = 0.0
    frequency: float = 0.0
    start: float = 0.0
    end: float = 0.0


@dataclass(frozen=True)
class Scenario:
    """A validated scenario (radians and SI units inside)."""

    source: str
    name: str
    description: str
    duration: float
    urdf: str | None
    cables: str | None
    hand_frame: str
    joints: tuple[str, ...] | None
    q0: tuple[float, ...] | None
    path: str
    jla: bool
    planner: PlannerParams
    dt: float
    integrator: str
    cable_update: str
    allocator: str
    allocator_options: dict[str, Any]
    uncertainty: tuple[tuple[float, float, float], ...]
    disturbance: DisturbanceSpec
    track_from: float
    tension_from: float
    controllers: dict[str, ControllerSpec]
    cases: tuple[CaseSpec, ...] = field(default=())
    plant: str = "pinocchio"  # who integrates the plant: "pinocchio" or "mujoco" (MujocoPlant)

    def case(self, name: str) -> CaseSpec:
        """The case called ``name`` (ScenarioError listing the cases otherwise)."""
        for c in self.cases:
            if c.name == name:
                return c
        raise ScenarioError(
            self.source,
            "cases",
            f"no case {name!r}; cases: " + ", ".join(c.name for c in self.cases),
        )

    def resolved(self, case: CaseSpec) -> CaseSpec:
        """Follow ``same_as`` to the case that is actually simulated."""
        return self.case(case.same_as) if case.same_as else case

    def with_changes(self, **changes: Any) -> Scenario:
        """A copy with some fields replaced (dataclasses.replace)."""
        return replace(self, **changes)


class _Reader:
    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, problem: str) -> ScenarioError:
        return ScenarioError(self.source, key, problem)

    def table(
        self, data: Mapping[str, Any], key: str, allowed: set[str] | None, prefix: str = ""
    ) -> Mapping[str, Any]:
        value = data.get(key, {})
        full = prefix + key
        if not isinstance(value, Mapping):
            raise self.fail(full, f"expected a table, got {type(value).__name__}")
        if allowed is not None:
            unknown = sorted(set(value) - allowed)
            if unknown:
                raise self.fail(
                    f"{full}.{unknown[0]}", f"unknown key; expected one of {sorted(allowed)}"
                )
        return value

    def number(
        self,
        data: Mapping[str, Any],
        key: str,
        full: str,
        default: float | None = None,
        low: float | None = None,
        high: float | None = None,
        strict_low: bool = False,
    ) -> float:
        if key not in data:
            if default is None:
                raise self.fail(full, "missing; expected a number")
            return default
        value = data[key]
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(full, f"expected a number, got {value!r}")
        f = float(value)
        if not math.isfinite(f):
            raise self.fail(full, f"expected a finite number, got {value!r}")
        if low is not None and (f <= low if strict_low else f < low):
            raise self.fail(
                full, f"expected a number {'>' if strict_low else '>='} {low:g}, got {value!r}"
            )
        if high is not None and f > high:
            raise self.fail(full, f"expected a number <= {high:g}, got {value!r}")
        return f

    def boolean(self, data: Mapping[str, Any], key: str, full: str, default: bool) -> bool:
        value = data.get(key, default)
        if not isinstance(value, bool):
            raise self.fail(full, f"expected true or false, got {value!r}")
        return value

    def string(
        self,
        data: Mapping[str, Any],
        key: str,
        full: str,
        default: str | None = None,
        choices: tuple[str, ...] | None = None,
    ) -> str:
        if key not in data:
            if default is None:
                raise self.fail(full, "missing; expected a string")
            return default
        value = data[key]
        if not isinstance(value, str):
            raise self.fail(full, f"expected a string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.fail(full, f"expected one of {list(choices)}, got {value!r}")
        return value

    def numbers(self, value: Any, full: str, size: int | None = None) -> tuple[float, ...]:
        if (
            isinstance(value, bool)
            or not isinstance(value, list)
            or not all(isinstance(x, int | float) and not isinstance(x, bool) for x in value)
        ):
            raise self.fail(full, f"expected a list of numbers, got {value!r}")
        if size is not None and len(value) != size:
            raise self.fail(full, f"expected {size} numbers, got {len(value)}")
        out = tuple(float(x) for x in value)
        if not all(math.isfinite(x) for x in out):
            raise self.fail(full, f"expected finite numbers, got {value!r}")
        return out

    def param(self, value: Any, full: str, kind: str = "numeric") -> Any:
        """A controller or allocator parameter of the given kind.

        Kinds: ``"numeric"`` (a number or a list of numbers: strings and booleans refused, so
        ``kp = "90"`` or ``kp = true`` never run as 90 or 1.0), ``"bool"``, ``"numeric_or_str"``
        (a number, a list of numbers or a string) and ``"table"`` (a table of numbers, booleans
        and strings, passed to a solver as its settings).
        """
        if kind == "bool":
            if not isinstance(value, bool):
                raise self.fail(full, f"expected true or false, got {value!r}")
            return value
        if kind == "table":
            if not isinstance(value, Mapping):
                raise self.fail(full, f"expected a table of settings, got {value!r}")
            out: dict[str, Any] = {}
            for k, v in value.items():
                if isinstance(v, bool | str):
                    out[k] = v
                else:
                    out[k] = self.param(v, f"{full}.{k}")
            return out
        if kind == "numeric_or_str" and isinstance(value, str):
            return value
        if isinstance(value, bool) or not isinstance(value, int | float | list):
            expected = "a number or a list of numbers" + (
                " or a string" if kind == "numeric_or_str" else ""
            )
            raise self.fail(full, f"expected {expected}, got {value!r} ({type(value).__name__})")
        if isinstance(value, list):
            return list(self.numbers(value, full))
        if not math.isfinite(float(value)):
            raise self.fail(full, f"expected a finite number, got {value!r}")
        return float(value)


def _path_value(value: str, base: Path) -> str | None:
    if not value:
        return None
    from cdrr_pin.model.resources import resolve_model_path  # example-robot-data:<path> too

    return str(resolve_model_path(value, base))


def parse_scenario(
    data: Mapping[str, Any], source: str = "<scenario>", base: Path | None = None
) -> Scenario:
    """Validate parsed TOML and build a :class:`Scenario`.

    Args:
        data: The parsed TOML document.
        source: Its file name, for messages.
        base: Directory that relative paths (urdf, cables) are relative to.

    Raises:
        ScenarioError: A key is unknown, missing, of the wrong type or out of range.
    """
    from cdrr_pin.control import CONTROLLER_PARAMETERS

    r = _Reader(source)
    base = base or Path.cwd()
    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise r.fail(unknown[0], f"unknown key; expected one of {sorted(_TOP)}")
    name = r.string(data, "name", "name", default=Path(source).stem)
    description = r.string(data, "description", "description", default="")
    duration = r.number(data, "duration", "duration", low=0.0, strict_low=True)

    robot = r.table(data, "robot", _ROBOT)
    urdf = _path_value(r.string(robot, "urdf", "robot.urdf", default=""), base)
    cables = _path_value(r.string(robot, "cables", "robot.cables", default=""), base)
    hand_frame = r.string(robot, "hand_frame", "robot.hand_frame", default="hand")
    joints = None
    if "joints" in robot:
        if not isinstance(robot["joints"], list) or not all(
            isinstance(j, str) for j in robot["joints"]
        ):
            raise r.fail("robot.joints", "expected a list of joint names")
        joints = tuple(robot["joints"])

    initial = r.table(data, "initial", _INITIAL)
    q0 = None
    if "q0_deg" in initial:
        q0 = tuple(math.radians(x) for x in r.numbers(initial["q0_deg"], "initial.q0_deg"))

    traj = r.table(data, "trajectory", _TRAJ)
    defaults = PlannerParams()
    rho = traj.get("rho_deg", math.degrees(float(np.min(defaults.rho))))
    rho_rad: float | tuple[float, ...]
    if isinstance(rho, list):
        rho_rad = tuple(math.radians(x) for x in r.numbers(rho, "trajectory.rho_deg"))
    else:
        rho_rad = math.radians(
            r.number(
                traj, "rho_deg", "trajectory.rho_deg", default=float(rho), low=0.0, strict_low=True
            )
        )
    try:
        planner = PlannerParams(
            b0=r.number(traj, "b0", "trajectory.b0", defaults.b0, low=0.0, strict_low=True),
            rho=rho_rad,
            l_e=r.number(
                traj, "l_e", "trajectory.l_e", float(np.min(defaults.l_e)), low=0.0, strict_low=True
            ),
            l_s=r.number(
                traj, "l_s", "trajectory.l_s", float(np.min(defaults.l_s)), low=0.0, strict_low=True
            ),
            mode=r.string(traj, "mode", "trajectory.mode", defaults.mode, MODES),  # type: ignore[arg-type]
            task_gain=r.number(
                traj,
                "task_gain",
                "trajectory.task_gain",
                defaults.task_gain,
                low=0.0,
                strict_low=True,
            ),
            plan_dt=r.number(
                traj, "plan_dt", "trajectory.plan_dt", defaults.plan_dt, low=0.0, strict_low=True
            ),
            limit_guard=r.boolean(
                traj, "limit_guard", "trajectory.limit_guard", defaults.limit_guard
            ),
            guard_margin=math.radians(
                r.number(
                    traj,
                    "guard_margin_deg",
                    "trajectory.guard_margin_deg",
                    math.degrees(defaults.guard_margin),
                    low=0.0,
                )
            ),
        )
    except ValueError as exc:  # PlanningError
        raise r.fail("trajectory", str(exc)) from None
    path = r.string(traj, "path", "trajectory.path", "paper", PATHS)
    jla = r.boolean(traj, "jla", "trajectory.jla", True)

    sim = r.table(data, "simulation", _SIM)
    dt = r.number(sim, "dt", "simulation.dt", DEFAULT_DT, low=0.0, strict_low=True)
    if dt > duration:
        raise r.fail(
            "simulation.dt", f"expected a step shorter than duration = {duration:g} s, got {dt:g}"
        )
    integrator = r.string(
        sim, "integrator", "simulation.integrator", DEFAULT_INTEGRATOR, INTEGRATOR_NAMES
    )
    cable_update = r.string(
        sim, "cable_update", "simulation.cable_update", DEFAULT_CABLE_UPDATE, CABLE_UPDATES
    )
    allocator = r.string(sim, "allocator", "simulation.allocator", DEFAULT_ALLOCATOR)
    _check_allocator(r, allocator, "simulation.allocator")
    alloc_opts = r.table(sim, "allocator_options", None, "simulation.")
    allocator_options = {
        k: r.param(v, f"simulation.allocator_options.{k}", ALLOCATOR_OPTION_KINDS.get(k, "numeric"))
        for k, v in alloc_opts.items()
    }
    if "dt" in allocator_options:
        raise r.fail(
            "simulation.allocator_options.dt",
            "the allocator's step is the simulation's: remove it (a rate-limited allocator "
            "gets simulation.dt)",
        )

    # the plant's integrator: the loop's own (Pinocchio), or MuJoCo's RK4 (cdrr_pin.sim.MujocoPlant)
    plant = r.string(sim, "plant", "simulation.plant", "pinocchio", PLANTS)
    if plant == "mujoco" and integrator != "rk4":
        raise r.fail("simulation.plant", f'"mujoco" integrates with RK4; got {integrator=!r}')

    unc = r.table(data, "uncertainty", {"windows"})
    windows = []
    raw_windows = unc.get("windows", [])
    if not isinstance(raw_windows, list):
        raise r.fail("uncertainty.windows", "expected a list of {start, end, mass_scale} tables")
    for i, w in enumerate(raw_windows):
        key = f"uncertainty.windows[{i}]"
        if not isinstance(w, Mapping):
            raise r.fail(key, "expected a table {start, end, mass_scale}")
        extra = sorted(set(w) - {"start", "end", "mass_scale"})
        if extra:
            raise r.fail(f"{key}.{extra[0]}", "unknown key; expected start, end, mass_scale")
        start = r.number(w, "start", f"{key}.start", low=0.0)
        end = r.number(w, "end", f"{key}.end", low=0.0)
        if end <= start:
            raise r.fail(f"{key}.end", f"expected end > start = {start:g}, got {end:g}")
        scale = r.number(
            w, "mass_scale", f"{key}.mass_scale", low=0.0, strict_low=True, high=MAX_MASS_SCALE
        )
        windows.append((start, end, scale))

    dist = r.table(data, "disturbance", _DIST)
    kind = r.string(dist, "kind", "disturbance.kind", "none", DISTURBANCE_KINDS)
    if kind == "none":
        disturbance = DisturbanceSpec()
    else:
        amp_raw = dist.get("amplitude")
        amplitude: float | tuple[float, ...]
        if isinstance(amp_raw, list):
            amplitude = r.numbers(amp_raw, "disturbance.amplitude")
            worst = max((abs(a) for a in amplitude), default=0.0)
        else:
            amplitude = r.number(dist, "amplitude", "disturbance.amplitude")
            worst = abs(amplitude)
        if worst > MAX_DISTURBANCE:
            raise r.fail(
                "disturbance.amplitude",
                f"expected |amplitude| <= {MAX_DISTURBANCE:g} N (a physical cable force), "
                f"got {amp_raw!r}",
            )
        start = r.number(dist, "start", "disturbance.start", low=0.0)
        end = r.number(dist, "end", "disturbance.end", low=0.0)
        if end <= start:
            raise r.fail("disturbance.end", f"expected end > start = {start:g}, got {end:g}")
        freq = r.number(
            dist, "frequency", "disturbance.frequency", 0.0 if kind == "constant" else None
        )
        disturbance = DisturbanceSpec(kind, amplitude, freq, start, end)

    metrics = r.table(data, "metrics", _METRICS)
    track_from = r.number(metrics, "track_from", "metrics.track_from", 0.0, low=0.0)
    tension_from = r.number(metrics, "tension_from", "metrics.tension_from", 0.0, low=0.0)

    ctrl_tables = r.table(data, "controllers", None)
    if not ctrl_tables:
        raise r.fail("controllers", "expected at least one [controllers.NAME] table")
    controllers: dict[str, ControllerSpec] = {}
    for label, spec in ctrl_tables.items():
        key = f"controllers.{label}"
        if not isinstance(spec, Mapping):
            raise r.fail(key, "expected a table with kind = ... and its parameters")
        kind_c = r.string(spec, "kind", f"{key}.kind", choices=tuple(CONTROLLER_PARAMETERS))
        accepted = CONTROLLER_PARAMETERS[kind_c]
        params = {}
        for pkey, pval in spec.items():
            if pkey == "kind":
                continue
            if pkey not in accepted:
                raise r.fail(
                    f"{key}.{pkey}",
                    f"unknown parameter for {kind_c!r}; expected one of {sorted(accepted)}",
                )
            params[pkey] = r.param(pval, f"{key}.{pkey}")
        controllers[label] = ControllerSpec(label, kind_c, params)

    raw_cases = data.get("cases", None)
    if raw_cases is None:
        raw_cases = [
            {
                "name": label,
                "controller": label,
                "uncertainty": bool(windows),
                "disturbance": kind != "none",
            }
            for label in controllers
        ]
    if not isinstance(raw_cases, list) or not raw_cases:
        raise r.fail("cases", "expected a list of [[cases]] tables")
    cases: list[CaseSpec] = []
    names: set[str] = set()
    for i, c in enumerate(raw_cases):
        key = f"cases[{i}]"
        if not isinstance(c, Mapping):
            raise r.fail(key, "expected a table")
        extra = sorted(set(c) - _CASE)
        if extra:
            raise r.fail(f"{key}.{extra[0]}", f"unknown key; expected one of {sorted(_CASE)}")
        cname = r.string(c, "name", f"{key}.name")
        if not FILE_NAME.match(cname) or len(cname) > 200:
            raise r.fail(
                f"{key}.name",
                f"case name {cname!r} names its result file ({cname}.npz in --out): use only "
                "letters, digits, '_', '.' and '-', not starting with '.', at most 200 "
                "characters",
            )
        if cname in names:
            raise r.fail(f"{key}.name", f"duplicate case name {cname!r}")
        names.add(cname)
        if "same_as" in c:
            target = r.string(c, "same_as", f"{key}.same_as")
            if target not in names or target == cname:
                raise r.fail(
                    f"{key}.same_as", f"expected the name of an earlier case, got {target!r}"
                )
            cases.append(CaseSpec(cname, same_as=target))
            continue
        ctrl = r.string(c, "controller", f"{key}.controller", choices=tuple(controllers))
        alloc = c.get("allocator")
        if alloc is not None:
            alloc = r.string(c, "allocator", f"{key}.allocator")
            _check_allocator(r, alloc, f"{key}.allocator")
        cases.append(
            CaseSpec(
                cname,
                ctrl,
                r.boolean(c, "uncertainty", f"{key}.uncertainty", False),
                r.boolean(c, "disturbance", f"{key}.disturbance", False),
                None,
                alloc,
            )
        )
    return Scenario(
        source=source,
        name=name,
        description=description,
        duration=duration,
        urdf=urdf,
        cables=cables,
        hand_frame=hand_frame,
        joints=joints,
        q0=q0,
        path=path,
        jla=jla,
        planner=planner,
        dt=dt,
        integrator=integrator,
        cable_update=cable_update,
        allocator=allocator,
        allocator_options=allocator_options,
        uncertainty=tuple(windows),
        disturbance=disturbance,
        track_from=track_from,
        tension_from=tension_from,
        controllers=controllers,
        cases=tuple(cases),
        plant=plant,
    )


def _check_allocator(r: _Reader, name: str, key: str) -> None:
    from cdrr_pin.allocation import is_allocator_name

    if is_allocator_name(name):
        return
    names = ", ".join(repr(n) for n in ALLOCATOR_NAMES)
    raise r.fail(key, f"expected one of {names}, got {name!r}")


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read and validate a scenario TOML file.

    Raises:
        ScenarioError: Missing or unreadable file, invalid TOML, or an invalid key.
    """
    p = Path(path)
    data = read_toml(p, "scenario file", lambda f, msg: ScenarioError(f, "(file)", msg))
    return parse_scenario(data, source=str(p), base=p.parent)


_MOVED = {
    "PAPER_SCENARIO": "cdrr_pin.paper.scenario",
    "paper_scenario_path": "cdrr_pin.paper.scenario",
    "load_paper_scenario": "cdrr_pin.paper.scenario",
}


def __getattr__(name: str) -> Any:
    """The paper's scenario moved to :mod:`cdrr_pin.paper.scenario`; old imports still work."""
    if name in _MOVED:
        import importlib

        return getattr(importlib.import_module(_MOVED[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
