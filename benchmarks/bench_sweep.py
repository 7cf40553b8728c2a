"""Throughput of the sweep runner with 1 and 2 local worker processes.

Runs the same sweep (the paper's scenario shortened to ``--duration`` seconds, the Lyapunov and
CTL+compensation controllers, mass scale, disturbance amplitude and start, and gains sampled)
on a local pool of 1 and then 2 processes, and prints the simulated seconds per wall second of
each and their ratio, measured in the same run. Each pool is warmed up first (process start,
imports, one tiny run per worker), so the numbers are the steady state of a long sweep; the
sweep's motion is not in the warm-up, so each worker plans it once inside the measured time.

It also prints what one task costs to send: its pickled size and its round trip through a warm
worker process, alternated with the same task sent with its plan beside it (what every task
carried before), and the time to plan the motion, which each worker process now does once.

Run:  python benchmarks/bench_sweep.py                  (8 samples x 2 controllers of 1 s)
      python benchmarks/bench_sweep.py --duration 10 --samples 2   (the paper's 10 s plan)
      python benchmarks/bench_sweep.py --quick          (smoke run)
      python benchmarks/bench_sweep.py --samples 20 --duration 2
"""

from __future__ import annotations

import argparse
import os
import pickle
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cdrr_pin.scenario.build import build_robot  # noqa: E402
from cdrr_pin.scenario.motion import build_trajectory  # noqa: E402
from cdrr_pin.sweep import LocalExecutor, ResultStore, Sweep, parse_sweep, run_sweep  # noqa: E402
from cdrr_pin.sweep.runner import pending_tasks  # noqa: E402
from cdrr_pin.sweep.task import vary  # noqa: E402


def bench_sweep(samples: int, duration: float, seed: int = 1) -> Sweep:
    """The benchmark's sweep: ``samples`` x 2 controllers of ``duration`` [s] each."""
    return parse_sweep(
        {
            "name": "bench",
            "base": "paper",
            "controllers": ["lyapunov", "computed_torque_like_compensated"],
            "samples": samples,
            "seed": seed,
            "duration": duration,
            "parameters": {
                "mass_scale": {"distribution": "uniform", "low": 0.8, "high": 1.3},
                "disturbance_amplitude": {"distribution": "uniform", "low": 0.0, "high": 12.0},
                "disturbance_start": {"distribution": "uniform", "low": 0.0, "high": duration},
                "kp_scale": {"distribution": "uniform", "low": 0.7, "high": 1.3},
                "kd_scale": {"distribution": "uniform", "low": 0.7, "high": 1.3},
            },
        },
        source="bench_sweep.py",
    )


def measure(sweep: Sweep, workers: int) -> tuple[int, float, float, float]:
    """(runs, simulated [s], wall [s], busy [-]) of ``sweep`` on ``workers`` processes.

    busy = Σ run wall times / (wall × workers): 1 when every worker always had a run.
    """
    warm = bench_sweep(workers, 0.01, seed=99)  # one tiny run per controller and worker
    with LocalExecutor(workers) as ex, tempfile.TemporaryDirectory() as tmp:
        run_sweep(warm, Path(tmp) / "warm", ex, progress=False)
        t0 = time.perf_counter()
        outcome = run_sweep(sweep, Path(tmp) / "run", ex, progress=False)
        wall = time.perf_counter() - t0
        busy = sum(r["timing"]["wall"] for r in ResultStore(Path(tmp) / "run", sweep).records())
    if outcome.failed:
        raise SystemExit(f"{len(outcome.failed)} runs failed: {outcome.failed[:3]}")
    return len(outcome.executed), outcome.simulated, wall, busy / (wall * workers)


def _nothing(arg: object) -> None:
    return None


def task_cost(sweep: Sweep, repeat: int = 10) -> dict[str, float]:
    """What one task of ``sweep`` costs to send: ``bytes`` pickled, ``trip`` the median round
    trip of a task through a warm worker process and ``trip_with_plan`` that of the task with
    its plan beside it (what a task carried before its worker planned the motion itself),
    alternated [s], and ``plan`` the median time to plan the sweep's motion, of 3 [s]."""
    task = next(pending_tasks(sweep, set()))
    base = vary(sweep, {})
    robot = build_robot(base)
    plans, plan = [], None
    for _ in range(3):
        t0 = time.perf_counter()
        plan = build_trajectory(base, robot)
        plans.append(time.perf_counter() - t0)
    trips: dict[str, list[float]] = {"trip": [], "trip_with_plan": []}
    with LocalExecutor(1) as ex:
        ex.result(ex.submit(_nothing, None))  # the worker started
        for _ in range(repeat):
            for name, arg in (("trip", task), ("trip_with_plan", (task, plan))):
                t0 = time.perf_counter()
                ex.result(ex.submit(_nothing, arg))
                trips[name].append(time.perf_counter() - t0)
    return {
        "bytes": float(len(pickle.dumps(task, protocol=pickle.HIGHEST_PROTOCOL))),
        "plan_bytes": float(len(pickle.dumps(plan, protocol=pickle.HIGHEST_PROTOCOL))),
        "plan": statistics.median(plans),
        **{name: statistics.median(ts) for name, ts in trips.items()},
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=8, help="samples (x 2 controllers)")
    parser.add_argument("--duration", type=float, default=1.0, help="simulated time per run [s]")
    parser.add_argument(
        "--repeat",
        type=int,
        default=2,
        help="measure 1, 2, 1, 2, ... workers this many times; keep the best",
    )
    parser.add_argument("--quick", action="store_true", help="smoke run: 2 samples of 0.05 s")
    args = parser.parse_args()
    repeat = 1 if args.quick else max(1, args.repeat)
    samples, duration = (2, 0.05) if args.quick else (args.samples, args.duration)
    sweep = bench_sweep(samples, duration)
    print(
        f"sweep: {sweep.total} runs ({samples} samples x {len(sweep.controllers)} "
        f"controllers) of {duration:g} s simulated at dt = {sweep.base.simulation.dt:g} s; "
        f"{os.cpu_count()} cores; {time.strftime('%Y-%m-%d %H:%M:%S')}"
    )
    head = (
        f"{'workers':>7} {'runs':>5} {'simulated [s]':>13} {'wall [s]':>9} "
        f"{'sim s / wall s':>14} {'runs/s':>7} {'busy':>5}"
    )
    print(head)
    print("-" * len(head))
    best: dict[int, tuple[int, float, float, float]] = {}
    for _ in range(repeat):  # alternate, so slow drifts of the machine's load hit both
        for workers in (1, 2):
            m = measure(sweep, workers)
            if workers not in best or m[2] < best[workers][2]:
                best[workers] = m
    rates = {}
    for workers, (runs, simulated, wall, busy) in best.items():
        rates[workers] = simulated / wall
        print(
            f"{workers:>7} {runs:>5} {simulated:>13.2f} {wall:>9.2f} {rates[workers]:>14.3f} "
            f"{runs / wall:>7.2f} {busy:>5.2f}"
        )
    print(
        f"\nspeed-up, 2 workers vs 1: {rates[2] / rates[1]:.2f}x (best of {repeat}; other "
        "load on the machine lowers it)"
    )
    c = task_cost(sweep)
    print(
        f"one task: {c['bytes'] / 1e3:.1f} kB pickled, {c['trip'] * 1e3:.2f} ms through a "
        f"worker; with its plan ({c['plan_bytes'] / 1e6:.2f} MB) beside it, as before: "
        f"{c['trip_with_plan'] * 1e3:.2f} ms (medians of 10, alternated); the motion, planned "
        f"once per worker process instead: {c['plan']:.3f} s (median of 3)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
