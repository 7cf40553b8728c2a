"""``cdrr-pin optimise SCENARIO.toml [--case NAME] [--out DIR]``: the optimal motion of a scenario.

Plans the scenario's JLA motion, optimises a motion between the same start and end
(:func:`cdrr_pin.optimal.study.compare`), and writes into ``--out``:

- ``optimal_trajectory.npz``: the optimised motion sampled at the scenario's dt (t, q, v, a,
  hand, the tensions linear between knots) and its knots (knots, q_knots, tensions_knots);
- ``optimal.png``: tensions, hand path, capacity margin and joints, against the JLA plan;
- ``optimal.json``: the comparison table, the solver's evidence and, with ``--case``, the
  tracking metrics of the case run on both motions.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def _cmd_optimise(args: argparse.Namespace) -> int:
    from cdrr_pin.cli import require_extra

    require_extra("casadi", "ocp", "cdrr-pin optimise")
    require_extra("adam.casadi", "ocp", "cdrr-pin optimise")
    import pinocchio as pin

    from cdrr_pin._io import atomic_write_bytes, write_json
    from cdrr_pin.errors import InvalidArgument, OutputError
    from cdrr_pin.optimal.figures import plot_comparison
    from cdrr_pin.optimal.study import compare
    from cdrr_pin.planning import OcpWeights
    from cdrr_pin.scenario.config import load_scenario
    from cdrr_pin.scenario.runner import build_robot

    scenario = load_scenario(args.scenario)
    if scenario.patient is not None or scenario.patients:
        from cdrr_pin.errors import ScenarioError
        from cdrr_pin.schema.scenario import PATIENT_NOT_OPTIMISED

        raise ScenarioError(scenario.source, "patients", PATIENT_NOT_OPTIMISED)
    robot = build_robot(scenario)
    if args.gravity is not None:
        from cdrr_pin.model.world import MAX_GRAVITY

        g = np.array(args.gravity, dtype=np.float64)
        if not (np.isfinite(g).all() and np.linalg.norm(g) <= MAX_GRAVITY):
            raise InvalidArgument(
                f"--gravity must be 3 finite numbers [m/s²] of magnitude <= {MAX_GRAVITY:g} "
                f"(Earth's is 9.81), got {args.gravity}"
            )
        robot.model.gravity = pin.Motion(np.concatenate([g, np.zeros(3)]))
        robot.data = robot.model.createData()
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output directory {out}: {exc}") from None
    weights = OcpWeights(tension=1.0, rate=args.rate_weight, path=args.path_weight)
    print(
        f"optimise {scenario.name}: {robot}, {scenario.duration:g} s, gravity "
        f"{np.array(robot.model.gravity.linear).round(4).tolist()} m/s²"
    )
    cmp = compare(
        scenario,
        robot,
        intervals=args.intervals,
        weights=weights,
        min_margin=args.min_margin,
        case=args.case,
    )
    print(cmp.motion.report())
    print(cmp.text())
    traj, motion = cmp.optimal, cmp.motion
    import io

    buf = io.BytesIO()
    np.savez(
        buf,
        t=traj.t,
        q=traj.q,
        v=traj.v,
        a=traj.a,
        hand=traj.hand,
        tensions=motion.tensions_at(traj.t),
        knots=motion.knots,
        q_knots=motion.q,
        tensions_knots=motion.tensions,
    )
    written = [
        atomic_write_bytes(out / "optimal_trajectory.npz", buf.getvalue()),
        plot_comparison(cmp, out / "optimal.png", list(robot.cables.names)),  # type: ignore[union-attr]
        write_json(
            out / "optimal.json",
            {
                "scenario": scenario.name,
                "status": motion.status,
                "iterations": motion.iterations,
                "solve_time": motion.solve_time,
                "violations": motion.violations,
                "table": cmp.table(),
                "tracking": cmp.tracking,
            },
        ),
    ]
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``optimise`` to the ``cdrr-pin`` parser."""
    p = sub.add_parser(
        "optimise",
        help="optimal therapy motion (tensions as bounded controls) against the JLA plan",
    )
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--case", default=None, help="also track both motions with this case")
    p.add_argument("--out", default="optimal", help="output directory (default: optimal/)")
    p.add_argument("--intervals", type=int, default=None, help="knot intervals (10 per second)")
    p.add_argument("--path-weight", type=float, default=1e6, help="w_X [N²/m²] (default 1e6)")
    p.add_argument("--rate-weight", type=float, default=1e-2, help="w_Ḟ [s²] (default 0.01)")
    p.add_argument("--min-margin", type=float, default=None, help="capacity margin [N·m]")
    p.add_argument(
        "--gravity",
        type=float,
        nargs=3,
        default=None,
        metavar=("GX", "GY", "GZ"),
        help="gravity [m/s²] (default the scenario's [robot] gravity, else -z)",
    )
    p.set_defaults(handler=_cmd_optimise)
