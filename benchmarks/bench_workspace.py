"""Benchmark: capacity margins of many configurations, compiled kernel against pycapacity.

For each arm it draws ``--size`` configurations (seeded, uniform within the joint limits),
builds their structure matrices A(q) and gravity torques G(q) (not timed), then measures in the
same run:

- ``capacity_margins(As, f_min, f_max, G)``: the whole stack in one call (median and 90th
  percentile over ``--repeats`` calls, and the time per pose);
- pycapacity's ``hyper_plane_shift_method`` + the margin min((d − Hτ)/‖H‖), one pose at a time,
  on the first ``--peer`` poses (its cost is linear in the poses; the table gives its time per
  pose, extrapolated to ``--size`` poses), and the largest difference of the two margins.

The ratio is per pose, pycapacity / capacity_margins, both measured in this run. The load of the
machine (``os.getloadavg``) is printed before and after.

    python benchmarks/bench_workspace.py            # 1e5 paper-arm poses, 2000 for pycapacity
    python benchmarks/bench_workspace.py --quick    # smoke run (tiny sizes)
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np

import cdrr_pin
from cdrr_pin.workspace import capacity_margins

ROBOTS = Path(__file__).resolve().parent.parent / "tests" / "robots"
HUMAN_JOINTS = (
    "right_shoulder_Z",
    "right_shoulder_X",
    "right_shoulder_Y",
    "right_elbow_Z",
    "right_elbow_Y",
)


def _arms() -> list[tuple[str, cdrr_pin.CableRobot]]:
    from cdrr_pin.scenario.config import load_scenario
    from cdrr_pin.scenario.runner import build_robot
    from cdrr_pin.scenario.shipped import human_arm_scenario_path

    human = build_robot(load_scenario(human_arm_scenario_path()))
    return [("paper arm (3x4)", cdrr_pin.load_robot()), (f"human arm (5x{human.ncables})", human)]


def _stack(robot: cdrr_pin.CableRobot, size: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    lo, hi = robot.lower_limits, robot.upper_limits
    qs = rng.uniform(lo, hi, (size, robot.nq))
    a = np.empty((size, robot.nq, robot.ncables))
    g = np.empty((size, robot.nq))
    geo, model, data = robot.cable_geometry, robot.model, robot.model.createData()
    for i, q in enumerate(qs):
        geo.structure_into(model, data, q, a[i])
        g[i] = robot.gravity(q)
    return a, g


def _pycapacity_margins(a: np.ndarray, f_min, f_max, g: np.ndarray) -> np.ndarray:
    from pycapacity.algorithms import hyper_plane_shift_method

    out = np.empty(len(a))
    for i, (ai, ti) in enumerate(zip(a, g)):
        h, d = hyper_plane_shift_method(ai, f_min, f_max)
        h = np.asarray(h, dtype=float)
        out[i] = np.min((np.asarray(d, dtype=float).ravel() - h @ ti) / np.linalg.norm(h, axis=1))
    return out


def main(argv: list[str] | None = None) -> None:
    """Parse the arguments, time both methods per arm, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=100_000, help="poses per arm")
    parser.add_argument("--peer", type=int, default=2000, help="poses timed with pycapacity")
    parser.add_argument("--repeats", type=int, default=7, help="calls of capacity_margins")
    parser.add_argument("--quick", action="store_true", help="smoke run: 200 poses, 20 peer")
    args = parser.parse_args(argv)
    if args.quick:
        args.size, args.peer, args.repeats = 200, 20, 2
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    head = (
        f"{'arm':<20} {'poses':>7} {'ours: median [ms]':>18} {'p90 [ms]':>9} "
        f"{'us/pose':>8} | {'pycapacity us/pose':>18} {'extrap. [s]':>11} "
        f"{'ratio':>7} {'max |diff|':>10}"
    )
    print(head)
    print("-" * len(head))
    for label, robot in _arms():
        f_min, f_max = robot.tension_bounds
        a, g = _stack(robot, args.size, seed=1)
        capacity_margins(a[:2], f_min, f_max, g[:2])  # compile (cached by numba)
        times = []
        for _ in range(args.repeats):
            start = time.perf_counter()
            ours = capacity_margins(a, f_min, f_max, g)
            times.append(time.perf_counter() - start)
        med = statistics.median(times)
        p90 = float(np.percentile(times, 90))
        k = min(args.peer, args.size)
        _pycapacity_margins(a[:3], f_min, f_max, g[:3])  # warm up (imports, caches)
        start = time.perf_counter()
        peer = _pycapacity_margins(a[:k], f_min, f_max, g[:k])
        peer_per_pose = (time.perf_counter() - start) / k
        ours_per_pose = med / args.size
        diff = float(np.max(np.abs(peer - ours[:k])))
        print(
            f"{label:<20} {args.size:>7} {1e3 * med:>18.1f} {1e3 * p90:>9.1f} "
            f"{1e6 * ours_per_pose:>8.3f} | {1e6 * peer_per_pose:>18.1f} "
            f"{peer_per_pose * args.size:>11.1f} {peer_per_pose / ours_per_pose:>7.0f} "
            f"{diff:>10.1e}"
        )
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
