"""Design files (``cdrr-pin design DESIGN.toml``): every input of a layout optimisation.

::

    description = "..."

    [robot]
    urdf = "example-robot-data:human_description/robots/human.urdf"  # or a path
    joints = ["right_shoulder_Z", ...]   # optional: keep only these joints
    hand_frame = "right_hand"

    [range]                       # the therapy range: a joint box and/or a scenario's path
    lower_deg = [...]             # joint box [deg] ...
    upper_deg = [...]
    points = 3                    # ... sampled with this many points per joint
    scenario = "human_arm.toml"   # the planned path of this scenario ...
    path_step = 0.05              # ... sampled every path_step [s]

    [required]                    # as the [workspace] table of a scenario
    gravity = true
    torque_box = [2.0]            # [N m]
    hand_force_box = [0, 0, 0]    # [N]

    [optimiser]
    seed = 1
    maxiter = 100
    popsize = 15
    tension_weight = 0.0          # w of the tension cost

    [boxes.room]                  # named anchor boxes, world frame [m]
    lower = [-0.8, -0.8, -0.8]
    upper = [0.8, 1.2, 1.2]

    [defaults]
    f_min = 1.0
    f_max = 150.0

    [[cable]]
    name = "ua_front"
    frame = "right_upperarm"
    offset = [0.03, -0.14, 0.0]
    box = "room"                  # a named box, or {lower = [...], upper = [...]}
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from cdrr_pin._toml import read_toml
from cdrr_pin.design.layout import AnchorBox, CableSpec
from cdrr_pin.errors import DesignError
from cdrr_pin.workspace.config import parse_workspace
from cdrr_pin.workspace.required import RequiredSet

_TOP = {"description", "robot", "range", "required", "optimiser", "boxes", "defaults", "cable"}
_ROBOT = {"urdf", "joints", "hand_frame"}
_RANGE = {"lower_deg", "upper_deg", "points", "scenario", "path_step"}
_OPT = {"seed", "maxiter", "popsize", "tension_weight"}
_CABLE = {"name", "frame", "offset", "box", "f_min", "f_max"}


@dataclass(frozen=True)
class DesignSpec:
    """A validated design file (radians inside)."""

    source: str
    description: str
    urdf: str | None
    joints: tuple[str, ...] | None
    hand_frame: str
    lower: tuple[float, ...] | None
    upper: tuple[float, ...] | None
    points: int
    scenario: str | None
    path_step: float
    required: RequiredSet
    seed: int
    maxiter: int
    popsize: int
    tension_weight: float
    cables: tuple[CableSpec, ...]


def _fail(source: str, key: str, problem: str) -> DesignError:
    return DesignError(source, key, problem)


def _table(source: str, data: Mapping[str, Any], key: str, allowed: set[str] | None) -> Any:
    value = data.get(key, {})
    if not isinstance(value, Mapping):
        raise _fail(source, key, f"expected a table, got {type(value).__name__}")
    if allowed is not None:
        unknown = sorted(set(value) - allowed)
        if unknown:
            raise _fail(
                source, f"{key}.{unknown[0]}", f"unknown key; expected one of {sorted(allowed)}"
            )
    return value


def _vec(source: str, key: str, value: Any, size: int | None = None) -> tuple[float, ...]:
    if not isinstance(value, list) or not all(
        isinstance(x, int | float) and not isinstance(x, bool) for x in value
    ):
        raise _fail(source, key, f"expected a list of numbers, got {value!r}")
    if size is not None and len(value) != size:
        raise _fail(source, key, f"expected {size} numbers, got {len(value)}")
    return tuple(float(x) for x in value)


def _int(source: str, key: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise _fail(source, key, f"expected an integer >= {low}, got {value!r}")
    return value


def _number(source: str, key: str, value: Any, low: float) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(source, key, f"expected a finite number, got {value!r}")
    if value < low:
        raise _fail(source, key, f"expected a number >= {low:g}, got {value!r}")
    return float(value)


def _box(source: str, key: str, value: Any, name: str) -> AnchorBox:
    if not isinstance(value, Mapping) or set(value) != {"lower", "upper"}:
        raise _fail(
            source, key, "expected a table with lower = [x, y, z] and upper = [x, y, z] [m]"
        )
    lower = _vec(source, f"{key}.lower", value["lower"], 3)
    upper = _vec(source, f"{key}.upper", value["upper"], 3)
    return AnchorBox(lower, upper, name)  # type: ignore[arg-type]


def parse_design(data: Mapping[str, Any], source: str, base: Path) -> DesignSpec:
    """Validate a parsed design file.

    Raises:
        DesignError: A key is unknown, missing or of the wrong type (the message names it).
        AnchorBoxError: An anchor box is inverted or infinite (the message names the box).
    """
    from cdrr_pin.model.resources import resolve_model_path

    unknown = sorted(set(data) - _TOP)
    if unknown:
        raise _fail(source, unknown[0], f"unknown key; expected one of {sorted(_TOP)}")
    robot = _table(source, data, "robot", _ROBOT)
    urdf_raw = robot.get("urdf", "")
    if not isinstance(urdf_raw, str):
        raise _fail(source, "robot.urdf", f"expected a path, got {urdf_raw!r}")
    urdf = str(resolve_model_path(urdf_raw, base)) if urdf_raw else None
    joints = robot.get("joints")
    if joints is not None and (
        not isinstance(joints, list) or not all(isinstance(j, str) for j in joints)
    ):
        raise _fail(source, "robot.joints", "expected a list of joint names")
    hand = robot.get("hand_frame", "hand")
    if not isinstance(hand, str):
        raise _fail(source, "robot.hand_frame", f"expected a frame name, got {hand!r}")

    rng = _table(source, data, "range", _RANGE)
    lower = upper = None
    if ("lower_deg" in rng) != ("upper_deg" in rng):
        raise _fail(source, "range", "give both lower_deg and upper_deg, or neither")
    if "lower_deg" in rng:
        lower = tuple(math.radians(x) for x in _vec(source, "range.lower_deg", rng["lower_deg"]))
        upper = tuple(math.radians(x) for x in _vec(source, "range.upper_deg", rng["upper_deg"]))
        if len(lower) != len(upper):
            raise _fail(source, "range.upper_deg", "expected as many angles as lower_deg")
        bad = [i for i, (a, b) in enumerate(zip(lower, upper)) if b < a]
        if bad:
            raise _fail(source, "range.upper_deg", f"joint {bad[0]}: upper < lower; swap them")
    points = _int(source, "range.points", rng.get("points", 3), 1)
    scen = rng.get("scenario")
    if scen is not None and not isinstance(scen, str):
        raise _fail(source, "range.scenario", f"expected a scenario file path, got {scen!r}")
    scenario = None if scen is None else str(resolve_model_path(scen, base))
    if lower is None and scenario is None:
        raise _fail(
            source, "range", "the therapy range is empty: give lower_deg/upper_deg or a scenario"
        )
    path_step = _number(source, "range.path_step", rng.get("path_step", 0.05), 1e-4)

    req_table = _table(source, data, "required", {"gravity", "torque_box", "hand_force_box"})
    required = parse_workspace(req_table, source).required

    opt = _table(source, data, "optimiser", _OPT)
    seed = _int(source, "optimiser.seed", opt.get("seed", 0), 0)
    maxiter = _int(source, "optimiser.maxiter", opt.get("maxiter", 100), 1)
    popsize = _int(source, "optimiser.popsize", opt.get("popsize", 15), 2)
    weight = _number(source, "optimiser.tension_weight", opt.get("tension_weight", 0.0), 0.0)

    boxes_raw = _table(source, data, "boxes", None)
    boxes = {name: _box(source, f"boxes.{name}", b, name) for name, b in boxes_raw.items()}
    defaults = _table(source, data, "defaults", {"f_min", "f_max"})
    raw = data.get("cable")
    if not isinstance(raw, list) or not raw:
        raise _fail(source, "cable", "no cable defined (add [[cable]] tables)")
    cables = []
    for i, c in enumerate(raw):
        key = f"cable[{i}]"
        if not isinstance(c, Mapping):
            raise _fail(source, key, "expected a table")
        extra = sorted(set(c) - _CABLE)
        if extra:
            raise _fail(
                source, f"{key}.{extra[0]}", f"unknown key; expected one of {sorted(_CABLE)}"
            )
        for need in ("name", "frame", "box"):
            if need not in c:
                raise _fail(source, f"{key}.{need}", "missing")
        name = c["name"]
        if not isinstance(name, str) or not isinstance(c["frame"], str):
            raise _fail(source, key, "name and frame must be strings")
        box_value = c["box"]
        if isinstance(box_value, str):
            if box_value not in boxes:
                raise _fail(
                    source,
                    f"{key}.box",
                    f"no box {box_value!r}; boxes: {sorted(boxes) or 'none ([boxes.NAME])'}",
                )
            box = boxes[box_value]
        else:
            box = _box(source, f"{key}.box", box_value, f"of cable {name!r}")
        bounds = []
        for b in ("f_min", "f_max"):
            if b not in c and b not in defaults:
                raise _fail(source, f"{key}.{b}", "missing (give it here or in [defaults])")
            bounds.append(_number(source, f"{key}.{b}", c.get(b, defaults.get(b)), 0.0))
        if bounds[0] > bounds[1]:
            raise _fail(
                source, f"{key}.f_min", f"f_min = {bounds[0]:g} N > f_max = {bounds[1]:g} N"
            )
        offset = _vec(source, f"{key}.offset", c.get("offset", [0.0, 0.0, 0.0]), 3)
        cables.append(CableSpec(name, c["frame"], offset, box, bounds[0], bounds[1]))  # type: ignore[arg-type]
    names = [c.name for c in cables]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise _fail(source, "cable", f"duplicate cable name {dup[0]!r}")
    desc = data.get("description", "")
    return DesignSpec(
        source=source,
        description=str(desc),
        urdf=urdf,
        joints=None if joints is None else tuple(joints),
        hand_frame=hand,
        lower=lower,
        upper=upper,
        points=points,
        scenario=scenario,
        path_step=path_step,
        required=required,
        seed=seed,
        maxiter=maxiter,
        popsize=popsize,
        tension_weight=weight,
        cables=tuple(cables),
    )


def load_design(path: str | os.PathLike[str]) -> DesignSpec:
    """Read and validate a design file."""
    p = Path(path)
    data = read_toml(p, "design file", lambda f, msg: DesignError(f, "(file)", msg))
    return parse_design(data, str(p), p.parent)


def range_configurations(spec: DesignSpec, robot: Any) -> np.ndarray:
    """The therapy range's configurations (k, n) [rad]: the joint box grid, then the path."""
    from cdrr_pin.workspace.maps import joint_grid

    parts = []
    if spec.lower is not None and spec.upper is not None:
        if len(spec.lower) != robot.nq:
            raise _fail(
                spec.source, "range.lower_deg", f"expected {robot.nq} angles, got {len(spec.lower)}"
            )
        parts.append(joint_grid(spec.lower, spec.upper, spec.points)[0])
    if spec.scenario is not None:
        from cdrr_pin.scenario.config import load_scenario
        from cdrr_pin.scenario.runner import build_trajectory

        scenario = load_scenario(spec.scenario)
        parts.append(build_trajectory(scenario, robot, dt=spec.path_step).q)
    return np.concatenate(parts)
