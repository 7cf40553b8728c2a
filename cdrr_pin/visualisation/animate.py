"""`cdrr-pin animate`: a run as one self-contained HTML page with a 3-D view (three.js).

The page holds everything inline: the three.js build vendored in ``vendor/`` (MIT licence, the
parts listed in ``vendor/three.entry.js``), the page's script ``page.js`` and the run's data as
JSON. It loads nothing from the network, so it opens offline and can be mailed.

It shows the links (the URDF's visual meshes and primitives where the URDF has them, capsules
along the links otherwise), the anchors and via points, the cables as polylines of cylinders
(one per segment: anchor → via points → end) coloured by the cable force
F + Ω [N] with a colour bar, the desired hand path X_des and the hand's trace, with play/pause,
a time slider, a speed control, and the URL fragment ``#t=SECONDS`` to open at a time.

The run is decimated to the display rate (default 60 frames per second of simulated time):
a 10 s run at 0.1 ms (10⁵ samples) becomes 601 frames; the page says so. The poses are
computed here, by Pinocchio's forward kinematics at each frame, so the page needs no model.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import re
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from cdrr_pin._io import atomic_write_text
from cdrr_pin._types import FloatArray
from cdrr_pin.errors import CdrrError, InvalidArgument
from cdrr_pin.model.shapes import link_segments
from cdrr_pin.visualisation.run_robot import RobotSpec, run_robot_spec

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot
    from cdrr_pin.sim.result import SimResult


DISPLAY_RATE = 60.0  # [frames per simulated second] default decimation
MAX_DISPLAY_RATE = 1000.0  # [Hz]
CAPSULE_RADIUS = 0.025  # [m] links drawn without a URDF mesh
MESH_TRIANGLE_LIMIT = 400_000  # triangles over all meshes; beyond this, capsules (file size)


def _b64(array: Any, dtype: str = "<f4") -> str:
    return base64.b64encode(np.ascontiguousarray(array, dtype=dtype).tobytes()).decode("ascii")


def load_run(path: str | os.PathLike[str]) -> SimResult:
    """Read a run file, with an error that names it.

    Raises:
        InvalidArgument: The file is missing or is not a run written by ``SimResult.save``.
    """
    from cdrr_pin.sim.result import SimResult

    p = Path(path)
    if not p.is_file():
        raise InvalidArgument(f"{p}: run file not found (a .npz written by cdrr-pin run)")
    try:
        return SimResult.load(p)
    except (OSError, ValueError, KeyError, TypeError, json.JSONDecodeError) as exc:
        raise InvalidArgument(
            f"{p}: not a run file written by cdrr-pin ({type(exc).__name__}: {exc})"
        ) from None


def check_run(robot: CableRobot, result: SimResult, source: str = "the run") -> None:
    """Refuse a run that does not fit the robot or holds non-finite values.

    Raises:
        InvalidArgument: Sizes differ, or q, the tensions or the hand paths are not finite
            (the message names the array and the first bad sample).
    """
    if result.q.ndim != 2 or result.q.shape[1] != robot.nq:
        raise InvalidArgument(
            f"{source} has {result.q.shape[-1]} joints per sample, {robot.source} has "
            f"{robot.nq}: give the scenario it was run with (--scenario FILE)"
        )
    if result.tensions.ndim != 2 or result.tensions.shape[1] != robot.ncables:
        raise InvalidArgument(
            f"{source} has {result.tensions.shape[-1]} cables, the robot's cable set has "
            f"{robot.ncables}: give the scenario it was run with (--scenario FILE)"
        )
    if result.t.size < 1:
        raise InvalidArgument(f"{source} holds no samples")
    for name in ("t", "q", "tensions", "disturbance", "hand", "hand_des"):
        values = np.asarray(getattr(result, name), dtype=np.float64)
        bad = ~np.isfinite(values)
        if bad.any():
            k = int(np.argwhere(bad)[0][0])
            raise InvalidArgument(
                f"{source}: {name} is not finite at sample {k} (t = {result.t[k]:g} s)"
            )


def frame_indices(t: FloatArray, rate: float) -> NDArray[np.int64]:
    """Indices of the samples shown at ``rate`` frames per simulated second (last one kept).

    Raises:
        InvalidArgument: ``rate`` is not a finite number in (0, 1000] Hz.
    """
    if not (math.isfinite(rate) and 0.0 < rate <= MAX_DISPLAY_RATE):
        raise InvalidArgument(
            f"display rate must be in (0, {MAX_DISPLAY_RATE:g}] frames/s, got {rate!r}"
        )
    if t.size == 1:
        return np.zeros(1, dtype=np.int64)
    wanted = np.arange(t[0], t[-1], 1.0 / rate)
    idx = np.searchsorted(t, wanted - 1e-9 * (t[-1] - t[0]))
    idx = np.unique(np.append(np.clip(idx, 0, t.size - 1), t.size - 1))
    return idx.astype(np.int64)


def _visual_items(robot: CableRobot, notes: list[str]) -> list[dict[str, Any]]:
    """The URDF's visual geometry, reduced as the robot was (or [] when it has none)."""
    from cdrr_pin.model.robot import load_pinocchio_model

    path = Path(robot.source)
    if not path.is_file():
        return []
    try:
        full = load_pinocchio_model(path)
        dirs = [str(p) for p in path.resolve().parents]
        geom = pin.buildGeomFromUrdf(full, str(path), pin.GeometryType.VISUAL, package_dirs=dirs)
    except (CdrrError, RuntimeError, ValueError) as exc:
        notes.append(f"URDF visual meshes could not be loaded ({exc}); links drawn as capsules")
        return []
    if geom.ngeoms == 0:
        return []
    names = list(full.names)
    if names != list(robot.model.names):
        kept = set(robot.joint_names)
        lock = [full.getJointId(n) for n in names[1:] if n not in kept]
        full, geom = pin.buildReducedModel(full, geom, lock, pin.neutral(full))
    if list(full.names) != list(robot.model.names):
        notes.append("the URDF's joints do not match the run's; links drawn as capsules")
        return []
    items: list[dict[str, Any]] = []
    triangles = 0
    base = robot.world.base if robot.world.moves_base else None
    for obj in geom.geometryObjects:
        if base is not None and obj.parentJoint == 0:  # fixed to the root: placed with it
            obj.placement = base * obj.placement
        item = _geometry_item(obj)
        if item is None:
            notes.append(f"visual {obj.name!r}: unsupported geometry, not drawn")
            continue
        triangles += int(item.pop("triangles", 0))
        items.append(item)
    if triangles > MESH_TRIANGLE_LIMIT:
        notes.append(
            f"URDF meshes have {triangles} triangles (more than {MESH_TRIANGLE_LIMIT}); "
            "links drawn as capsules to keep the file small"
        )
        return []
    return items


def _geometry_item(obj: Any) -> dict[str, Any] | None:
    """One visual geometry object as page data (placement in its joint's frame)."""
    g = obj.geometry
    placement = obj.placement
    quat = pin.Quaternion(placement.rotation)
    item: dict[str, Any] = {
        "joint": int(obj.parentJoint),
        "pos": np.asarray(placement.translation, dtype=np.float64).tolist(),
        "quat": [quat.x, quat.y, quat.z, quat.w],
        "color": np.asarray(obj.meshColor, dtype=np.float64).tolist(),
    }
    kind = type(g).__name__
    if kind.startswith("BVHModel"):
        vertices = np.asarray(g.vertices(), dtype=np.float64)
        n = int(g.num_tris)
        tris = np.array([[x[0], x[1], x[2]] for x in map(g.tri_indices, range(n))]).reshape(-1)
        if vertices.size == 0 or tris.size == 0:
            return None
        big = vertices.shape[0] > 65535
        item.update(
            kind="mesh",
            vertices=_b64(vertices),
            indices=_b64(tris, "<u4" if big else "<u2"),
            index_bytes=4 if big else 2,
            triangles=n,
        )
    elif kind == "Box":
        item.update(kind="box", size=(2.0 * np.asarray(g.halfSide)).tolist())
    elif kind == "Sphere":
        item.update(kind="sphere", radius=float(g.radius))
    elif kind in ("Cylinder", "Capsule"):
        item.update(kind=kind.lower(), radius=float(g.radius), length=2.0 * float(g.halfLength))
    else:
        return None
    return item


def _capsule_items(robot: CableRobot, skip: set[int]) -> list[dict[str, Any]]:
    return [
        {"joint": j, "kind": "segment", "to": far.tolist(), "radius": CAPSULE_RADIUS}
        for j, far in link_segments(robot).items()
        if j not in skip
    ]


def scene_data(
    robot: CableRobot,
    result: SimResult,
    rate: float = DISPLAY_RATE,
    title: str = "",
    meshes: bool = True,
) -> dict[str, Any]:
    """Everything the page draws, decimated to ``rate`` frames per simulated second.

    Poses are the world placements of the robot's joints (position [m] and quaternion
    x, y, z, w) from Pinocchio's forward kinematics at each shown sample; ``path`` holds every
    cable's polyline (anchor, via points, end: ``path_counts[i]`` points for cable i, cables
    in order) in world coordinates [m] at each shown sample.

    Raises:
        InvalidArgument: The run does not fit the robot, or the rate is out of range.
    """
    check_run(robot, result)
    idx = frame_indices(np.asarray(result.t, dtype=np.float64), rate)
    model, data = robot.model, robot.model.createData()
    nj = model.njoints - 1
    geo = robot.cable_geometry
    counts = [len(path) for path in geo.paths]  # anchor, via points, end
    poses = np.empty((idx.size, nj, 7))
    path = np.empty((idx.size, sum(counts), 3))
    for f, k in enumerate(idx):
        path[f] = np.concatenate(geo.path_points(model, data, result.q[k]))  # runs FK
        for j in range(1, model.njoints):
            placement = data.oMi[j]
            quat = pin.Quaternion(placement.rotation)
            poses[f, j - 1, :3] = placement.translation
            poses[f, j - 1, 3:] = (quat.x, quat.y, quat.z, quat.w)
    # the elastic plant's runs show what the cables actually pull, and which are slack
    actual = result.cable_tension
    pulled = result.tensions if actual is None else actual
    force = np.asarray(pulled + result.disturbance, dtype=np.float64)[idx]
    slack = None if actual is None else np.asarray(actual)[idx] <= 0.0
    notes: list[str] = []
    visuals = _visual_items(robot, notes) if meshes else []
    drawn = {int(v["joint"]) for v in visuals}
    items = visuals + _capsule_items(robot, drawn)
    t = np.asarray(result.t, dtype=np.float64)
    dt = float(t[1] - t[0]) if t.size > 1 else 0.0
    # colour range: the shown forces up to their 99th percentile, so that a few saturated
    # samples (an infeasible start) do not wash out the rest; the bar says when it clips
    lo, hi = float(force.min()), float(np.percentile(force, 99.0))
    clipped = float(force.max()) > hi + 0.01 * (hi - lo) + 1e-9
    if hi - lo < 1e-9:
        lo, hi = lo - 0.5, hi + 0.5
    return {
        "title": title,
        "robot": robot.source,
        "cable_source": None if robot.cables is None else robot.cables.source,
        "joint_names": robot.joint_names,
        "cable_names": list(geo.cables.names),
        "anchors": geo.cables.anchors.tolist(),
        "path_counts": counts,
        "up": list(robot.world.up),  # the camera's up: against gravity
        "samples": int(t.size),
        "dt": dt,
        "duration": float(t[-1] - t[0]),
        "rate": float(rate),
        "frames": int(idx.size),
        "t": _b64(t[idx]),
        "poses": _b64(poses),
        "path": _b64(path),
        "force": _b64(force),
        "force_range": [lo, hi],
        "force_max": float(force.max()),
        "force_clipped": clipped,
        "force_kind": "commanded" if actual is None else "actual",
        "slack": None if slack is None else _b64(slack, "u1"),
        "hand": _b64(np.asarray(result.hand)[idx]),
        "hand_des": _b64(np.asarray(result.hand_des)[idx]),
        "items": items,
        "notes": notes,
    }


def _asset(name: str) -> str:
    return resources.files("cdrr_pin.visualisation").joinpath(name).read_text(encoding="utf-8")


def _script_safe(text: str) -> str:
    """JavaScript source that cannot end the <script> element it is inlined in."""
    return text.replace("</", "<\\/")


def json_for_script(data: Any) -> str:
    """``data`` as JSON that the HTML parser cannot read as markup inside a <script> element.

    Every ``<``, ``>`` and ``&`` is written as its JSON escape (``\\u003c`` ...), which
    ``JSON.parse`` reads back as the same character: no name in the run (a cable called
    ``<!--<script>``, a scenario called ``</script>``) can end the element or switch the parser
    into the script-data escaped states.
    """
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


#: The page template's placeholders (page.html), each replaced once, in a single pass.
PLACEHOLDERS = ("{{TITLE}}", "{{THREE_LICENSE}}", "/*{{THREE}}*/", "/*{{PAGE}}*/", "{{DATA}}")
_PLACEHOLDER = re.compile("|".join(map(re.escape, PLACEHOLDERS)))


def animation_html(scene: dict[str, Any]) -> str:
    """The self-contained page for :func:`scene_data`'s dictionary.

    The template's placeholders are substituted in one pass, so text put in by one of them (a
    scenario named ``{{DATA}}``) is never read as another placeholder.
    """
    page = _asset("page.html")
    three = _asset("vendor/three.min.js")
    if "</script" in three.lower():
        raise RuntimeError("the vendored three.js cannot be inlined (it contains </script)")
    parts = {
        "{{TITLE}}": html.escape(scene.get("title") or "cdrr-pin run"),
        "{{THREE_LICENSE}}": html.escape(_asset("vendor/three.LICENSE")),
        "/*{{THREE}}*/": three,
        "/*{{PAGE}}*/": _script_safe(_asset("page.js")),
        "{{DATA}}": json_for_script(scene),
    }
    return _PLACEHOLDER.sub(lambda m: parts[m.group(0)], page)


def page_for_run(
    run: str | os.PathLike[str],
    scenario: str | os.PathLike[str] | RobotSpec | None = None,
    rate: float = DISPLAY_RATE,
) -> tuple[str, dict[str, Any]]:
    """Read a run, find its robot and build the page.

    Args:
        run: The run's ``.npz`` (``SimResult.save``).
        scenario: A scenario TOML whose robot to use instead of the one the run records, or a
            :class:`~cdrr_pin.visualisation.run_robot.RobotSpec` (the command's ``--urdf``,
            ``--cables``, ``--hand-frame``, ``--joints``, ``--gravity``).
        rate: Frames per simulated second [Hz].

    Returns:
        The page and the scene data (for the caller's summary).

    Raises:
        InvalidArgument: Unreadable run, a robot that cannot be found or does not fit.
    """
    result = load_run(run)
    if isinstance(scenario, RobotSpec):
        from cdrr_pin.robot_options import load_options_robot

        robot = load_options_robot(scenario)
    elif scenario is not None:
        robot = scenario_robot(scenario, result, str(run))
    else:
        robot = run_robot_spec(result, str(run)).load()
    check_run(robot, result, str(run))
    title = (
        " / ".join(str(result.meta[k]) for k in ("scenario", "case") if result.meta.get(k))
        or Path(run).stem
    )
    scene = scene_data(robot, result, rate, title=title)
    return animation_html(scene), scene


def scenario_robot(
    scenario: str | os.PathLike[str], result: SimResult, source: str = "the run"
) -> CableRobot:
    """The robot of ``scenario`` that made ``result``: the arm of the run's case (its
    patient's, when the scenario has patients), or the scenario's robot.

    Raises:
        InvalidArgument: The scenario has several patients and none of its cases is the run's.
    """
    from cdrr_pin.scenario.config import load_scenario
    from cdrr_pin.scenario.runner import build_robot

    s = load_scenario(scenario)
    name = result.meta.get("case")
    case = next((c for c in s.cases if c.name == name), None)
    if case is None and len(s.patients) > 1:
        raise InvalidArgument(
            f"{source}: its case {name!r} is not one of {s.source}'s, whose {len(s.patients)} "
            "patients have their own arms: give the scenario the run was made with"
        )
    return build_robot(s, case)


def write_animation(
    run: str | os.PathLike[str],
    out: str | os.PathLike[str],
    scenario: str | os.PathLike[str] | RobotSpec | None = None,
    rate: float = DISPLAY_RATE,
) -> tuple[Path, dict[str, Any]]:
    """:func:`page_for_run` written to ``out`` atomically; returns the path and the scene.

    Raises:
        InvalidArgument: See :func:`page_for_run`.
        OutputError: The page cannot be written.
    """
    page, scene = page_for_run(run, scenario, rate)
    return atomic_write_text(Path(out), page), scene
