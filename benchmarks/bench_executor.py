"""Overheads of the executor layer that run, reproduce and sweep share (local workers).

Measures, in one run: the start-up of a worker process (submit to first result), the
round trip of a trivial task once the worker runs (median, 95th percentile), the cost of
sending a 10 s reference of the paper's arm to a worker (what ``run_tasks`` ships so that
workers need not plan again), one progress report from inside a task, and the loop that drives
the executor (:func:`cdrr_pin.drive.drive`) against a hand-written submit/wait loop on the same
tasks. Compare them with a case's wall time (seconds): the executor's costs are milliseconds.

Run:  python benchmarks/bench_executor.py            (50 round trips, 5 start-ups)
      python benchmarks/bench_executor.py --quick    (smoke run)
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from cdrr_pin.drive import drive  # noqa: E402
from cdrr_pin.executor import Executor, LocalExecutor  # noqa: E402
from cdrr_pin.reporting import report  # noqa: E402


def _echo(x: object) -> object:
    return x


def _size(x: np.ndarray) -> int:
    return int(x.nbytes)


def _reports(n: int) -> float:
    t0 = time.perf_counter()
    for i in range(n):
        report(("bench", i / n))
    return (time.perf_counter() - t0) / n


def _by_hand(ex: Executor, n: int) -> None:
    """The loop run_tasks had before cdrr_pin.drive: submit all, wait, collect."""
    pending = {ex.submit(_echo, i) for i in range(n)}
    while pending:
        finished, pending = ex.wait(pending, timeout=0.2)
        for h in finished:
            ex.result(h)


def _loops(n: int, repeats: int) -> tuple[list[float], list[float]]:
    """Wall times [s] of n trivial tasks on 2 workers, by drive() and by hand, alternated."""
    driven: list[float] = []
    by_hand: list[float] = []
    with LocalExecutor(2) as ex:
        _by_hand(ex, 4)  # both workers started
        for _ in range(repeats):
            t0 = time.perf_counter()
            drive(ex, ((_echo, i, i) for i in range(n)), lambda k, v: None, in_flight=n)
            driven.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            _by_hand(ex, n)
            by_hand.append(time.perf_counter() - t0)
    return driven, by_hand


def percentile(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trips", type=int, default=50, help="round trips of a trivial task")
    p.add_argument("--starts", type=int, default=5, help="worker start-ups")
    p.add_argument("--quick", action="store_true", help="a smoke run (3 trips, 1 start-up)")
    args = p.parse_args(argv)
    trips, starts = (3, 1) if args.quick else (args.trips, args.starts)

    startup: list[float] = []
    for _ in range(starts):
        t0 = time.perf_counter()
        with LocalExecutor(1) as ex:
            ex.result(ex.submit(_echo, 0))
            startup.append(time.perf_counter() - t0)
    trip: list[float] = []
    send: list[float] = []
    plan = np.zeros((100_001, 13))  # t, q, v, a (3 joints), hand_des: a 10 s plan at 0.1 ms
    with LocalExecutor(1) as ex:
        ex.result(ex.submit(_echo, 0))
        for _ in range(trips):
            t0 = time.perf_counter()
            ex.result(ex.submit(_echo, 0))
            trip.append(time.perf_counter() - t0)
        for _ in range(max(3, trips // 10)):
            t0 = time.perf_counter()
            ex.result(ex.submit(_size, plan))
            send.append(time.perf_counter() - t0)
        per_report = ex.result(ex.submit(_reports, 200))
        reported = len(ex.drain())
    n_loop = 10 if args.quick else 200
    driven, by_hand = _loops(n_loop, 2 if args.quick else 7)

    load = os.getloadavg()
    print(f"executor overheads (local worker processes), load {load[0]:.2f} {load[1]:.2f}")
    print(f"{'what':<44} {'median':>10} {'p95':>10} {'n':>5}")
    rows = [
        ("worker start-up (submit -> first result) [s]", startup),
        ("round trip of a trivial task [ms]", [1e3 * x for x in trip]),
        (f"send a 10 s reference ({plan.nbytes / 1e6:.1f} MB) [ms]", [1e3 * x for x in send]),
        (f"{n_loop} tasks on 2 workers, drive() [ms]", [1e3 * x for x in driven]),
        (f"{n_loop} tasks on 2 workers, by hand [ms]", [1e3 * x for x in by_hand]),
    ]
    for name, values in rows:
        print(
            f"{name:<44} {statistics.median(values):>10.3f} "
            f"{percentile(values, 95):>10.3f} {len(values):>5d}"
        )
    name = "one progress report from a task [us]"
    print(f"{name:<44} {1e6 * per_report:>10.2f} {'':>10} {reported:>5d}")
    ratio = statistics.median(driven) / statistics.median(by_hand)
    print(f"drive() / hand-written loop, medians: {ratio:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
