"""Worst-case cost of every tension allocator: feasible, infeasible and rank-deficient torques.

Two arms: the paper's (3 joints, 4 cables) and the right arm of example-robot-data's
``human.urdf`` (5 joints) with 8 cables. For each arm, allocator and problem family it prints the
median, 99th and 99.9th percentile of the time per ``solve`` call, and the share of answers
within 1e-6 N of an independent reference (quadprog's dense QP on the same bounds; the
least-wrench-error answer of scipy's ``lsq_linear`` then quadprog for infeasible torques):

- feasible: A(q) at random q near a working configuration, τ from a known bounded answer;
- infeasible: the same A(q), τ scaled until no bounded tensions give it (start-up, a saturating
  controller);
- rank-deficient: A(q) with its last row replaced by its first (a singular configuration),
  τ from a known bounded answer.

Every figure is a ratio measured in the same run: infeasible median / feasible median per
allocator; the 99.9th percentile over 10⁴ mixed problems / the feasible median of
OsqpAllocator. It also times ``ActiveSetAllocator.solve_into`` (the loop's call) along a smooth
sequence of the paper's arm, ``solve_batch`` per allocation, and the time against the number of
cables (m = n+1 … 4n, n = 3 and 6, random matrices) for every allocator, drawn as a PNG.

Run:  python benchmarks/bench_allocators.py              (full: 2000 problems per family)
      python benchmarks/bench_allocators.py --quick      (smoke run)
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

import cdrr_pin  # noqa: E402
from cdrr_pin import paper  # noqa: E402
from cdrr_pin.allocation import (  # noqa: E402
    ActiveSetAllocator,
    AllocationRecord,
    Allocator,
    LambdaIntervalAllocator,
    OsqpAllocator,
    PseudoInverseAllocator,
    QpsolversAllocator,
    solve_batch,
)
from cdrr_pin.cables import Cable, CableSet  # noqa: E402
from cdrr_pin.model.resources import example_robot_data_file  # noqa: E402

TOL = 1e-6  # [N]
HUMAN_ARM_JOINTS = (
    "right_shoulder_Z",
    "right_shoulder_X",
    "right_shoulder_Y",
    "right_elbow_Z",
    "right_elbow_Y",
)
FIGURE = ROOT / "docs" / "figures" / "allocation_time_vs_cables.png"

Factory = Callable[[np.ndarray, np.ndarray], Allocator]


def human_arm_8() -> cdrr_pin.CableRobot:
    """The 5-joint right arm of human.urdf with the 7 test cables and an eighth one."""
    base = cdrr_pin.load_robot(
        example_robot_data_file("human_description/robots/human.urdf"),
        ROOT / "tests" / "robots" / "human_right_arm.cables.toml",
        hand_frame="right_hand",
        joints=HUMAN_ARM_JOINTS,
    )
    assert base.cables is not None
    extra = Cable("fa_back", (-0.5, -0.2, 0.2), "right_lowerarm", (-0.03, -0.15, 0.0), 1.0, 150.0)
    return cdrr_pin.load_robot(
        example_robot_data_file("human_description/robots/human.urdf"),
        CableSet((*base.cables.cables, extra), source="human arm, 8 cables"),
        hand_frame="right_hand",
        joints=HUMAN_ARM_JOINTS,
    )


def families(
    robot: cdrr_pin.CableRobot, q0: np.ndarray, size: int, seed: int
) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    """(A, τ) problems of the three families at random q within ±10° of q0."""
    rng = np.random.default_rng(seed)
    lo, hi = (np.asarray(b, dtype=np.float64) for b in robot.tension_bounds)
    out: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {
        "feasible": [],
        "infeasible": [],
        "rank-deficient": [],
    }
    while len(out["feasible"]) < size:
        A = robot.structure_matrix(q0 + rng.uniform(-0.17, 0.17, q0.size))
        F = rng.uniform(lo, np.minimum(hi, lo + 60.0))
        F[rng.random(F.size) < 0.3] = lo[0]
        out["feasible"].append((A, A @ F))
        tau_big = A @ F
        tau_big = tau_big * (3.0 * hi.max() * np.abs(A).sum() / max(np.abs(tau_big).max(), 1e-9))
        out["infeasible"].append((A, tau_big))
        Ar = A.copy()
        Ar[-1] = Ar[0]
        out["rank-deficient"].append((Ar, Ar @ F))
    return out


def reference(A: np.ndarray, tau: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Independent answer: lsq_linear (least wrench error), then quadprog's minimum norm QP
    for the torque it reaches (= τ when feasible)."""
    import quadprog
    from scipy.optimize import lsq_linear

    ls = lsq_linear(A, tau, bounds=(lo, hi), method="bvls", tol=1e-14)
    reached = A @ ls.x
    m = A.shape[1]
    # independent rows only (a rank-deficient A repeats one)
    keep = [i for i in range(A.shape[0]) if not (i == A.shape[0] - 1 and np.allclose(A[i], A[0]))]
    C = np.hstack([A[keep].T, np.eye(m), -np.eye(m)])
    b = np.concatenate([reached[keep], lo - 1e-10, -hi - 1e-10])
    try:
        return np.asarray(quadprog.solve_qp(np.eye(m), np.zeros(m), C, b, meq=len(keep))[0])
    except ValueError:
        return np.asarray(ls.x)


CPU: dict[int, np.ndarray] = {}  # CPU times of time_calls, by id of its wall-time array


def time_calls(alloc: Allocator, problems: list[tuple[np.ndarray, np.ndarray]]) -> np.ndarray:
    """Wall time per call [s]; the thread's CPU time per call is kept in CPU[id(result)].

    On a shared machine the wall-time tail holds the periods the process was not running
    (tens of ms at a high load, whatever the call); the CPU time leaves them out.
    """
    times = np.empty(len(problems))
    cpu = np.empty(len(problems))
    solve = alloc.solve
    wall, thread = time.perf_counter, time.thread_time
    for k, (A, tau) in enumerate(problems):
        c0 = thread()
        t0 = wall()
        solve(A, tau)
        times[k] = wall() - t0
        cpu[k] = thread() - c0
    CPU[id(times)] = cpu
    return times


def accuracy(
    alloc: Allocator, problems: list[tuple[np.ndarray, np.ndarray]], refs: list[np.ndarray]
) -> float:
    good = 0
    for (A, tau), ref in zip(problems, refs, strict=True):
        alloc.reset()
        good += bool(np.abs(alloc.solve(A, tau).tensions - ref).max() <= TOL)
    return good / len(problems)


def allocators(m: int, n: int) -> dict[str, Factory]:
    rows: dict[str, Factory] = {
        "OsqpAllocator": lambda lo, hi: OsqpAllocator(lo, hi),
        "ActiveSetAllocator": lambda lo, hi: ActiveSetAllocator(lo, hi),
        "PseudoInverseAllocator": lambda lo, hi: PseudoInverseAllocator(lo, hi),
        "QpsolversAllocator(clarabel)": lambda lo, hi: QpsolversAllocator(
            lo, hi, solver="clarabel"
        ),
    }
    if m == n + 1:
        rows["LambdaIntervalAllocator"] = lambda lo, hi: LambdaIntervalAllocator(lo, hi)
    return rows


def pct(x: np.ndarray, q: float) -> float:
    return float(np.percentile(x, q)) * 1e6


def arm_table(name: str, robot: cdrr_pin.CableRobot, q0: np.ndarray, size: int) -> dict:
    lo, hi = (np.asarray(b, dtype=np.float64) for b in robot.tension_bounds)
    fam = families(robot, q0, size, seed=1)
    n, m = fam["feasible"][0][0].shape
    checks = min(size, 200)
    refs = {k: [reference(A, t, lo, hi) for A, t in v[:checks]] for k, v in fam.items()}
    print(
        f"\n{name}: {n} joints, {m} cables, bounds [{lo.min():g}, {hi.max():g}] N, "
        f"{size} problems per family (times per solve in µs; ok = within {TOL:g} N of the "
        f"reference on {checks})"
    )
    head = (
        f"{'allocator':30s} {'family':15s} {'median':>8s} {'p99':>8s} {'p99.9':>8s} "
        f"{'cpu p99.9':>9s} {'ok':>7s}"
    )
    print(head)
    print("-" * len(head))
    result: dict[str, dict[str, np.ndarray]] = {}
    for label, make in allocators(m, n).items():
        result[label] = {}
        count = size if "Qpsolvers" not in label else min(size, 300)
        for family, probs in fam.items():
            alloc = make(lo, hi)
            time_calls(alloc, probs[:20])  # warm-up (compilation, OSQP set-up)
            t = time_calls(alloc, probs[:count])
            result[label][family] = t
            ok = accuracy(make(lo, hi), probs[:checks], refs[family])
            print(
                f"{label:30s} {family:15s} {pct(t, 50):8.1f} {pct(t, 99):8.1f} "
                f"{pct(t, 99.9):8.1f} {pct(CPU[id(t)], 99.9):9.1f} {ok:7.1%}"
            )
    # mixed problems: 10^4 (or what --size gives), a random mixture of the three families
    rng = np.random.default_rng(2)
    pool = fam["feasible"] + fam["infeasible"] + fam["rank-deficient"]
    mixed = [
        pool[i] for i in rng.integers(0, len(pool), max(10_000 if size >= 2000 else 5 * size, 100))
    ]
    osqp_feasible = float(np.median(result["OsqpAllocator"]["feasible"]))
    print(
        f"ratios (same run): infeasible median / feasible median; p99.9 of {len(mixed)} mixed "
        f"problems / OsqpAllocator's feasible median ({osqp_feasible * 1e6:.1f} µs)"
    )
    for label, make in allocators(m, n).items():
        if "Qpsolvers" in label:
            continue
        alloc = make(lo, hi)
        t = time_calls(alloc, mixed)
        ratio_inf = np.median(result[label]["infeasible"]) / np.median(result[label]["feasible"])
        cpu = CPU[id(t)]
        print(
            f"  {label:30s} infeasible/feasible {ratio_inf:5.2f}   mixed p99.9 wall "
            f"{pct(t, 99.9):8.1f} µs = {np.percentile(t, 99.9) / osqp_feasible:6.2f} x, "
            f"cpu {pct(cpu, 99.9):8.1f} µs = {np.percentile(cpu, 99.9) / osqp_feasible:6.2f} x"
        )
    return result


def loop_calls(size: int) -> None:
    """ActiveSetAllocator and LambdaIntervalAllocator along a smooth sequence (paper's arm)."""
    robot = cdrr_pin.load_robot()
    t = np.arange(size) * 1e-3
    qs = paper.PHI0 + 0.15 * np.sin(np.outer(t, [0.9, 1.3, 1.7]))
    As = [robot.structure_matrix(q) for q in qs]
    taus = [
        robot.gravity(q) + 0.5 * np.sin(2.0 * ti + np.arange(3))
        for q, ti in zip(qs, t, strict=True)
    ]
    f_min, f_max = robot.tension_bounds
    print(
        f"\nsmooth sequence on the paper's arm ({size} steps at 1 ms, 5 passes; µs per call: "
        "median of the wall times, median and p99 of the thread's CPU times)"
    )
    wall, thread = time.perf_counter, time.thread_time
    for cls in (ActiveSetAllocator, LambdaIntervalAllocator, OsqpAllocator):
        alloc = cls(f_min, f_max)
        rec = AllocationRecord(size, 4)
        into = np.empty((2, 5 * size))
        solve = np.empty((2, 5 * size))
        for p in range(5):
            alloc.reset()
            for k in range(size):
                c0, t0 = thread(), wall()
                alloc.solve_into(As[k], taus[k], rec, k)
                into[:, p * size + k] = wall() - t0, thread() - c0
            alloc.reset()
            for k in range(size):
                c0, t0 = thread(), wall()
                alloc.solve(As[k], taus[k])
                solve[:, p * size + k] = wall() - t0, thread() - c0
        print(
            f"  {cls.__name__:26s} solve_into {np.median(into[0]) * 1e6:6.2f} "
            f"(cpu {np.median(into[1]) * 1e6:6.2f}, p99 {pct(into[1], 99):6.1f})   "
            f"solve {np.median(solve[0]) * 1e6:6.2f} "
            f"(cpu {np.median(solve[1]) * 1e6:6.2f}, p99 {pct(solve[1], 99):6.1f})"
        )


def versus_cables(quick: bool, figure: Path) -> None:
    """Median time per solve against the number of cables, for n = 3 and 6 (random A)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    count = 40 if quick else 400
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    print(
        f"\ntime against the number of cables (random A, {count} feasible and {count // 4} "
        "infeasible problems each; median µs per solve)"
    )
    for ax, n in zip(axes, (3, 6), strict=True):
        ms = list(range(n + 1, 4 * n + 1, 1 if n == 3 else 3))
        lines: dict[str, list[float]] = {}
        for m in ms:
            rng = np.random.default_rng(10 * n + m)
            lo, hi = np.ones(m), np.full(m, 150.0)
            probs = []
            for i in range(count + count // 4):
                A = rng.standard_normal((n, m)) * 0.2
                F = rng.uniform(1.0, 60.0, m)
                tau = A @ F if i < count else A @ F * 100.0
                probs.append((A, tau))
            for label, make in allocators(m, n).items():
                if "Qpsolvers" in label and quick:
                    continue
                alloc = make(lo, hi)
                time_calls(alloc, probs[:5])
                sub = probs if "Qpsolvers" not in label else probs[:: max(1, len(probs) // 50)]
                lines.setdefault(label, []).append(float(np.median(time_calls(alloc, sub))) * 1e6)
        for label, ys in lines.items():
            xs = ms if len(ys) == len(ms) else ms[: len(ys)]
            ax.plot(xs, ys, marker="o", label=label)
            print(
                f"  n={n} {label:30s} "
                + " ".join(f"m={x}:{y:.1f}" for x, y in zip(xs, ys, strict=True))
            )
        ax.set_title(f"n = {n} joints")
        ax.set_xlabel("cables m")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("median time per solve [µs]")
    axes[1].legend(fontsize=8)
    fig.suptitle("Tension allocation: time against the number of cables (80 % feasible)")
    fig.tight_layout()
    figure.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(figure, dpi=110)
    print(f"  figure: {figure}")


def batch(size: int) -> None:
    robot = cdrr_pin.load_robot()
    fam = families(robot, np.asarray(paper.PHI0), size, seed=3)
    probs = fam["feasible"] + fam["infeasible"]
    A = np.stack([p[0] for p in probs])
    tau = np.stack([p[1] for p in probs])
    for method in ("active-set", "interval"):
        solve_batch(A[:10], tau[:10], 1.0, 150.0, method=method)
        t0 = time.perf_counter()
        solve_batch(A, tau, 1.0, 150.0, method=method)
        per = (time.perf_counter() - t0) / len(probs)
        print(
            f"solve_batch({method}): {len(probs)} problems (half infeasible), "
            f"{per * 1e6:.2f} µs per allocation"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--size", type=int, default=2000, help="problems per family")
    parser.add_argument("--quick", action="store_true", help="tiny smoke run (size 30)")
    parser.add_argument("--figure", type=Path, default=FIGURE, help="where to write the PNG")
    args = parser.parse_args(argv)
    size = 30 if args.quick else args.size
    warnings.filterwarnings("ignore")
    import os

    print(f"load average at start: {os.getloadavg()[0]:.2f} (2 cores)")
    arm_table("paper's arm", cdrr_pin.load_robot(), np.asarray(paper.PHI0), size)
    human = human_arm_8()
    arm_table("human.urdf right arm", human, np.zeros(human.nq), size)
    loop_calls(200 if args.quick else 2000)
    batch(size)
    versus_cables(args.quick, args.figure)
    print(f"load average at end: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
