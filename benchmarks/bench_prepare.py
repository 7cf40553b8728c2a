"""What a worker does for one case: build it from the scenario, or receive it prepared.

For one case of the paper's scenario (6.1.2, Lyapunov, both perturbations), interleaved in one
process so that a slow spell of a shared machine lands on both rows:

- ``rebuilt``: what a worker did before a case was prepared once, with the plan received:
  build the robot, check the size, build the plant, the controller, the allocator and the
  loop (its time-step check), then run (``simulate(..., trajectory=plan)``);
- ``prepared``: what a worker does now: unpickle the prepared case, then run.

It prints the median wall time of each (set-up and run apart), the loop's µs per step and the
ratios, then the parent's side: :func:`~cdrr_pin.scenario.prepare.prepare` and the pickle
of a prepared case (its size, the time to write and to read it).

Run:  python benchmarks/bench_prepare.py                 (1 s simulated, 5 repeats)
      python benchmarks/bench_prepare.py --quick         (smoke run: 5 ms, 1 repeat)
"""

from __future__ import annotations

import argparse
import os
import pickle
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cdrr_pin.paper.scenario import load_paper_scenario  # noqa: E402
from cdrr_pin.scenario.prepare import prepare  # noqa: E402
from cdrr_pin.scenario.runner import simulate  # noqa: E402

CASE = "6.1.2_lyapunov"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=1.0, help="simulated time per run [s]")
    p.add_argument("--repeats", type=int, default=5, help="runs of each row")
    p.add_argument("--quick", action="store_true", help="a smoke run (5 ms, 1 repeat)")
    args = p.parse_args(argv)
    duration, repeats = (0.005, 1) if args.quick else (args.duration, args.repeats)
    if repeats < 1 or not duration > 0:
        p.error("--repeats must be >= 1 and --duration > 0")

    s = load_paper_scenario()
    case = s.case(CASE)
    t0 = time.perf_counter()
    prepared = prepare(s, case, duration=duration)
    t_prepare = time.perf_counter() - t0  # with the plan
    t0 = time.perf_counter()
    blob = pickle.dumps(prepared)
    t_dump = time.perf_counter() - t0
    plan = prepared.plan
    simulate(s, case, duration=duration, trajectory=plan)  # kernels, caches

    rows: dict[str, dict[str, list[float]]] = {
        name: {"setup": [], "total": [], "us": []} for name in ("rebuilt", "prepared")
    }
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = simulate(s, case, duration=duration, trajectory=plan)
        total = time.perf_counter() - t0
        rows["rebuilt"]["total"].append(total)
        rows["rebuilt"]["setup"].append(total - result.meta["wall_time"])
        rows["rebuilt"]["us"].append(result.meta["us_per_step"])

        t0 = time.perf_counter()
        result = pickle.loads(blob).run()
        total = time.perf_counter() - t0
        rows["prepared"]["total"].append(total)
        rows["prepared"]["setup"].append(total - result.meta["wall_time"])
        rows["prepared"]["us"].append(result.meta["us_per_step"])

    load = os.getloadavg()
    print(
        f"one case in a worker ({CASE}, {duration:g} s simulated, {repeats} repeats, "
        f"load {load[0]:.2f})"
    )
    print(f"{'worker':<10} {'set-up [s]':>11} {'total [s]':>10} {'us/step':>8}")
    med = {n: {k: statistics.median(v) for k, v in r.items()} for n, r in rows.items()}
    for name, m in med.items():
        print(f"{name:<10} {m['setup']:>11.3f} {m['total']:>10.3f} {m['us']:>8.1f}")
    ratio_total = med["prepared"]["total"] / med["rebuilt"]["total"]
    ratio_us = med["prepared"]["us"] / med["rebuilt"]["us"]
    print(f"prepared / rebuilt: total {ratio_total:.3f}, us/step {ratio_us:.3f}")
    print(
        f"parent: prepare (with the plan) {t_prepare:.3f} s; pickle {len(blob) / 1e6:.1f} MB, "
        f"written in {1e3 * t_dump:.0f} ms"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
