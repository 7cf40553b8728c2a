"""Benchmark: the structure matrix A(q) of all cables in one pass, against per-cable calls.

Prints the median time per call and the spread (25th-75th percentile) over repeated batches,
for the paper's arm (3 joints, 4 cables) and the UR5 test fixture (6 joints, 8 cables), and the
ratio to a per-cable implementation with Pinocchio frame Jacobians measured in the same run.

    python benchmarks/bench_cables.py            # full run
    python benchmarks/bench_cables.py --quick    # smoke run (tiny sizes)
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin

import cdrr_pin
from cdrr_pin import paper
from cdrr_pin.model.resources import example_robot_data_file

ROBOTS = Path(__file__).resolve().parent.parent / "tests" / "robots"


def per_cable_structure_matrix(
    robot: cdrr_pin.CableRobot, data: pin.Data, q: np.ndarray
) -> np.ndarray:
    """The textbook way: one frame Jacobian per cable (the baseline)."""
    model = robot.model
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    cols = []
    for cable in robot.cables or ():
        fid = model.getFrameId(cable.frame)
        placement = data.oMf[fid]
        offset = np.asarray(cable.offset)
        point = placement.act(offset)
        jac = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        r = placement.rotation @ offset
        jac_p = jac[:3] - pin.skew(r) @ jac[3:]
        d = np.asarray(cable.anchor) - point
        cols.append(jac_p.T @ (d / np.linalg.norm(d)))
    return np.column_stack(cols)


def time_call(fn: Callable[[], object], number: int, repeat: int) -> tuple[float, float, float]:
    """Median and quartiles of the time per call [µs] over ``repeat`` batches of ``number``."""
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - start) / number * 1e6)
    q1, med, q3 = statistics.quantiles(samples, n=4) if len(samples) > 1 else samples * 3
    return med, q1, q3


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=2000, help="calls per batch")
    parser.add_argument("--repeat", type=int, default=15, help="batches")
    parser.add_argument("--quick", action="store_true", help="tiny run (smoke test)")
    args = parser.parse_args(argv)
    number, repeat = (20, 3) if args.quick else (args.number, args.repeat)

    robots = {
        "paper arm (3 joints, 4 cables)": (cdrr_pin.load_robot(), paper.PHI0),
        "UR5 fixture (6 joints, 8 cables)": (
            cdrr_pin.load_robot(
                example_robot_data_file("ur_description/urdf/ur5_robot.urdf"),
                ROBOTS / "ur5.cables.toml",
                hand_frame="tool0",
            ),
            np.array([0.3, -1.0, 1.2, -0.5, 0.7, 0.2]),
        ),
    }
    print(
        f"structure matrix A(q): median [25th-75th percentile] µs per call, "
        f"{repeat} batches of {number}"
    )
    header = f"{'robot':<34} {'method':<41} {'median':>8} {'spread':>17} {'ratio':>7}"
    print(header)
    print("-" * len(header))
    for label, (robot, q) in robots.items():
        data = robot.model.createData()
        geo = robot.cable_geometry
        out = np.empty((robot.nv, robot.ncables))
        np.testing.assert_allclose(
            geo.structure_into(robot.model, data, q, out), robot.structure_matrix(q), atol=1e-12
        )
        np.testing.assert_allclose(
            robot.structure_matrix(q), per_cable_structure_matrix(robot, data, q), atol=1e-12
        )
        rows = [
            ("CableRobot.structure_matrix(q)", lambda r=robot, q=q: r.structure_matrix(q)),
            (
                "  (unchecked: CableGeometry)",
                lambda g=geo, r=robot, q=q: g.structure_matrix(r.model, r.data, q),
            ),
            (
                "  (compiled: structure_into, the loop's)",
                lambda g=geo, r=robot, q=q, out=out: g.structure_into(r.model, r.data, q, out),
            ),
            (
                "per-cable frame Jacobians (baseline)",
                lambda r=robot, d=data, q=q: per_cable_structure_matrix(r, d, q),
            ),
        ]
        timings = [(name, time_call(fn, number, repeat)) for name, fn in rows]
        base = timings[-1][1][0]
        for name, (med, q1, q3) in timings:
            print(f"{label:<34} {name:<41} {med:>8.2f} {q1:>8.2f}-{q3:<8.2f} {base / med:>6.2f}x")
    print("ratio = baseline median / this median, measured in the same run")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
