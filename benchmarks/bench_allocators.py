"""Time and accuracy of every tension allocator on the paper's 3×4 problem.

For each allocator (and ``qpsolvers.solve_qp`` with each installed backend, rebuilt every call
as users write it today) this prints the median and the spread (25th-75th percentile) of the
time per solve over

- a smooth sequence like a simulation's: A(q(t)) of the paper's arm along a smooth motion at
  1 ms, τ = G(q) plus a smooth excursion, one allocator kept across the calls;
- a random sequence: independent random well-conditioned 3×4 problems;

and the success rate at 1e-6 N against the known solutions of two problem families (random
well-conditioned, ill-conditioned with cond(A) ~ 1e3 and a feasible interval a few mN wide), with
the ratios to ``qpsolvers.solve_qp(..., solver="osqp")`` at the same OSQP settings, measured in
the same run. ``solve_batch`` is timed per allocation on 10⁴ problems.

Run:  python benchmarks/bench_allocators.py            (full: 2000 problems per set)
      python benchmarks/bench_allocators.py --quick    (smoke run)
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from collections.abc import Callable
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import qpsolvers  # noqa: E402

import cdrr_pin  # noqa: E402
from cdrr_pin import paper  # noqa: E402
from cdrr_pin.allocation import (  # noqa: E402
    LambdaIntervalAllocator,
    OsqpAllocator,
    PseudoInverseAllocator,
    QpsolversAllocator,
    solve_batch,
)
from cdrr_pin.allocation.osqp_ import DEFAULT_SETTINGS  # noqa: E402
from tests.allocation_problems import ill_conditioned, random_feasible  # noqa: E402

F_MIN, F_MAX = 1.0, 150.0  # [N]
TOL = 1e-6  # [N]
OSQP_ACCURATE = {
    k: DEFAULT_SETTINGS[k]
    for k in ("eps_abs", "eps_rel", "polishing", "polish_refine_iter", "max_iter")
}

Solve = Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], np.ndarray]


def smooth_sequence(size: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """A(q(t)) and τ(t) = G(q) + excursion along a smooth motion around phi0, 1 ms steps."""
    robot = cdrr_pin.load_robot()
    t = np.arange(size) * 1e-3
    qs = paper.PHI0 + 0.15 * np.sin(np.outer(t, [0.9, 1.3, 1.7]))
    As = [robot.structure_matrix(q) for q in qs]
    taus = [
        robot.gravity(q) + 0.5 * np.sin(2.0 * ti + np.arange(3))
        for q, ti in zip(qs, t, strict=True)
    ]
    return As, taus


def make_rows(
    quick: bool,
) -> list[tuple[str, Callable[[], Solve]]]:
    """(label, factory) pairs; a factory returns a fresh solve(A, tau, lo, hi) -> F."""

    def allocator(cls: type, **kw: object) -> Callable[[], Solve]:
        def factory() -> Solve:
            holder: dict[str, object] = {}

            def solve(A: np.ndarray, tau: np.ndarray, lo: np.ndarray, hi: np.ndarray):
                key = (lo.tobytes(), hi.tobytes())
                if holder.get("key") != key:  # new bounds: a new allocator (families only)
                    holder["key"] = key
                    holder["alloc"] = cls(lo, hi, **kw)
                return holder["alloc"].solve(A, tau).tensions  # type: ignore[attr-defined]

            return solve

        return factory

    def raw_qp(backend: str, **opts: object) -> Callable[[], Solve]:
        P = np.eye(4)
        q = np.zeros(4)

        def factory() -> Solve:
            def solve(A: np.ndarray, tau: np.ndarray, lo: np.ndarray, hi: np.ndarray):
                x = qpsolvers.solve_qp(P, q, A=A, b=tau, lb=lo, ub=hi, solver=backend, **opts)
                return np.full(4, np.nan) if x is None else x

            return solve

        return factory

    rows: list[tuple[str, Callable[[], Solve]]] = [
        ("OsqpAllocator (default)", allocator(OsqpAllocator)),
        ("OsqpAllocator, no fallback", allocator(OsqpAllocator, fallback=False)),
        ("LambdaIntervalAllocator", allocator(LambdaIntervalAllocator)),
        ("PseudoInverseAllocator (no bounds)", allocator(PseudoInverseAllocator)),
        (
            "QpsolversAllocator(osqp)",
            allocator(QpsolversAllocator, solver="osqp", solver_options=OSQP_ACCURATE),
        ),
    ]
    for backend in sorted(qpsolvers.available_solvers):
        if backend == "osqp":
            rows.append(
                ("qpsolvers.solve_qp(osqp), same settings", raw_qp("osqp", **OSQP_ACCURATE))
            )
            rows.append(("qpsolvers.solve_qp(osqp), defaults", raw_qp("osqp")))
        else:
            rows.append((f"qpsolvers.solve_qp({backend})", raw_qp(backend)))
    return rows


def time_sequence(solve: Solve, As, taus, lo, hi) -> np.ndarray:
    times = np.empty(len(As))
    for k, (A, tau) in enumerate(zip(As, taus, strict=True)):
        t0 = time.perf_counter()
        solve(A, tau, lo, hi)
        times[k] = time.perf_counter() - t0
    return times


def success_rate(solve: Solve, problems) -> float:
    good = 0
    for p in problems:
        F = solve(p.A, p.tau, p.lo, p.hi)
        good += bool(np.all(np.abs(F - p.solution) <= TOL))
    return good / len(problems)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=2000, help="problems per sequence/family")
    parser.add_argument("--quick", action="store_true", help="tiny smoke run (size 20)")
    args = parser.parse_args(argv)
    size = 20 if args.quick else args.size
    warnings.filterwarnings("ignore")

    lo, hi = np.full(4, F_MIN), np.full(4, F_MAX)
    As_s, taus_s = smooth_sequence(size)
    rand = random_feasible(size, seed=100)
    As_r = [p.A for p in rand]
    taus_r = [p.tau for p in rand]
    fam_r = random_feasible(size, seed=101)
    fam_i = ill_conditioned(size, seed=102)

    results = []
    rows = make_rows(args.quick)
    # Warm-up: the first row timed would otherwise pay for cold caches and imports.
    time_sequence(rows[0][1](), As_s, taus_s, lo, hi)
    for label, factory in rows:
        smooth = time_sequence(factory(), As_s, taus_s, lo, hi)
        random_t = time_sequence(factory(), As_r, taus_r, lo, hi)
        ok_r = success_rate(factory(), fam_r)
        ok_i = success_rate(factory(), fam_i)
        results.append((label, smooth, random_t, ok_r, ok_i))

    ref = next(r for r in results if r[0] == "qpsolvers.solve_qp(osqp), same settings")
    ref_s, ref_r = np.median(ref[1]), np.median(ref[2])

    def us(x: float) -> str:
        return f"{x * 1e6:8.1f}"

    print(
        f"Tension allocation, 3x4 problems, bounds [{F_MIN:g}, {F_MAX:g}] N, "
        f"{size} problems per set (times in µs; spread = 25th-75th percentile)"
    )
    head = (
        f"{'allocator':<40} {'smooth med':>10} {'spread':>17} {'random med':>10} "
        f"{'spread':>17} {'x faster':>9} {'ok random':>9} {'ok ill':>7}"
    )
    print(head)
    print("-" * len(head))
    for label, smooth, random_t, ok_r, ok_i in results:
        q_s = np.percentile(smooth, [25, 75])
        q_r = np.percentile(random_t, [25, 75])
        ratio = f"{ref_s / np.median(smooth):5.1f}/{ref_r / np.median(random_t):<5.1f}"
        print(
            f"{label:<40} {us(np.median(smooth)):>10} {us(q_s[0])}-{us(q_s[1])} "
            f"{us(np.median(random_t)):>10} {us(q_r[0])}-{us(q_r[1])} {ratio:>11} "
            f"{ok_r:8.1%} {ok_i:7.1%}"
        )
    print(
        "x faster = median time of qpsolvers.solve_qp(osqp), same settings / this row "
        "(smooth/random); ok = share of tensions within 1e-6 N of the known solution"
    )

    k = 1000 if args.quick else 10_000
    reps = np.random.default_rng(0).integers(0, size, k)
    A_b = np.stack([As_r[i] for i in reps])
    t_b = np.stack([taus_r[i] for i in reps])
    solve_batch(A_b, t_b, F_MIN, F_MAX)
    times = []
    for _ in range(3 if args.quick else 10):
        t0 = time.perf_counter()
        batch = solve_batch(A_b, t_b, F_MIN, F_MAX)
        times.append(time.perf_counter() - t0)
    err = np.abs(batch.tensions - np.stack([rand[i].solution for i in reps])).max()
    print(
        f"solve_batch: {k} problems, {np.median(times) / k * 1e6:.3f} µs per allocation "
        f"(median of {len(times)}), max error {err:.1e} N"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
