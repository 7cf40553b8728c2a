"""Shared tension-allocation test problems with known solutions, and independent references.

Every feasible problem is built from its answer (the KKT conditions, not a solver): for
min ½ Σ h_i (F_i − c_i)² s.t. A F = τ, lo ≤ F ≤ hi, a point F* is the optimum if and only if
F* = clip(c − H⁻¹Aᵀν, lo, hi) for some ν and A F* = τ. So we draw A, ν and the bounds, set
F* = clip(c − H⁻¹Aᵀν, lo, hi) and τ = A F*. Tightening bounds that F* still satisfies keeps F*
optimal (it was optimal over a larger set), which gives the ill-conditioned family its feasible
λ-interval only a few mN wide.

Infeasible problems are built from their least-wrench-error answer: every cable at a bound and a
wrench error e with (Aᵀe)_i > 0 on cables at f_min, < 0 on cables at f_max; then F* is the
unique minimiser of ‖A F − τ‖ over the box for τ = A F* − e, with error ‖e‖.

Families (each a list of :class:`Problem`, from a seed):

- :func:`random_feasible`: 3×4, well-conditioned, positive null vector, bounds [1, 150] N.
- :func:`ill_conditioned`: 3×4, cond(A) ~ 1e3, one null-space entry ~ 1e-3, the feasible
  interval of λ a few mN wide (per-cable bounds).
- :func:`multi_redundant`: n×m with m − n ≥ 2 (random).
- :func:`robot_problems`: A(q) of a CableRobot at random q near a configuration, τ built from a
  known answer.
- :func:`infeasible`: 3×4 problems with a known least wrench error.

:func:`brute_force_qp` is an independent exact solver (enumeration of the faces of the box) and
:func:`kkt_residual` an independent optimality check (a bounded least-squares fit of the
multipliers with scipy).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import lsq_linear

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Problem:
    """A tension-allocation problem and its known answer.

    Attributes:
        A: Structure matrix (n, m) [N·m/N].
        tau: Joint torque (n,) [N·m].
        lo: Lower bounds (m,) [N].
        hi: Upper bounds (m,) [N].
        solution: Known optimal (or least-wrench-error) tensions (m,) [N].
        feasible: Whether some bounded tensions give τ.
        wrench_error: Least ‖A F − τ‖ over the bounds [N·m] (0 when feasible).
        width: Width of the feasible λ-interval for one redundant cable [N] (nan otherwise).
        family: Name of the family.
        h: Diagonal of WᵀW (m,).
        c: Reference tensions (m,) [N].
    """

    A: FloatArray
    tau: FloatArray
    lo: FloatArray
    hi: FloatArray
    solution: FloatArray
    feasible: bool = True
    wrench_error: float = 0.0
    width: float = float("nan")
    family: str = ""
    h: FloatArray = field(default_factory=lambda: np.ones(0))
    c: FloatArray = field(default_factory=lambda: np.zeros(0))


def _orthonormal_rows_perp(xi: FloatArray, rng: np.random.Generator) -> FloatArray:
    """(m−1)×m matrix with orthonormal rows, all orthogonal to ξ, randomly rotated."""
    m = xi.size
    Q, _ = np.linalg.qr(np.column_stack([xi, rng.standard_normal((m, m - 1))]))
    return Q[:, 1:].T


def _matrix_with_null(
    xi: FloatArray, singular_values: FloatArray, rng: np.random.Generator
) -> FloatArray:
    n = singular_values.size
    U, _ = np.linalg.qr(rng.standard_normal((n, n)))
    V, _ = np.linalg.qr(rng.standard_normal((n, n)))
    return U @ np.diag(singular_values) @ V @ _orthonormal_rows_perp(xi, rng)


def _known_optimum(
    A: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    rng: np.random.Generator,
    spread: float,
    h: FloatArray | None = None,
    c: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray]:
    """(F*, ν): F* = clip(c − H⁻¹Aᵀν, lo, hi) for a random ν scaled so that F* mixes free
    cables and cables at their bounds."""
    m = A.shape[1]
    h = np.ones(m) if h is None else h
    c = np.zeros(m) if c is None else c
    z_dir = A.T @ rng.standard_normal(A.shape[0])
    nu = rng.standard_normal(A.shape[0]) * spread / max(float(np.abs(z_dir).max()), 1e-12)
    return np.clip(c - (A.T @ nu) / h, lo, hi), nu


def _interval_width(F: FloatArray, xi: FloatArray, lo: FloatArray, hi: FloatArray) -> float:
    """Width of {μ : lo ≤ F + ξ μ ≤ hi} (an independent, direct computation)."""
    with np.errstate(divide="ignore"):
        a = (lo - F) / xi
        b = (hi - F) / xi
    low = np.where(xi > 0, a, b).max()
    high = np.where(xi > 0, b, a).min()
    return float(high - low)


def random_feasible(count: int, seed: int = 0) -> list[Problem]:
    """Well-conditioned 3×4 problems (positive null vector, cond(A) ≤ 10, bounds [1, 150] N)."""
    rng = np.random.default_rng(seed)
    out = []
    lo, hi = np.full(4, 1.0), np.full(4, 150.0)
    while len(out) < count:
        xi = rng.uniform(0.15, 1.0, 4)
        xi /= np.linalg.norm(xi)
        A = _matrix_with_null(xi, np.sort(rng.uniform(0.05, 0.5, 3))[::-1], rng)
        F, _ = _known_optimum(A, lo, hi, rng, spread=rng.uniform(5.0, 200.0))
        width = _interval_width(F, xi, lo, hi)
        if width < 1e-3:  # a one-point feasible set: degenerate, not this family's purpose
            continue
        out.append(
            Problem(A, A @ F, lo, hi, F, width=width, family="random", h=np.ones(4), c=np.zeros(4))
        )
    return out


def ill_conditioned(count: int, seed: int = 1) -> list[Problem]:
    """3×4 problems with cond(A) ~ 1e3, one null-space entry ~ 1e-3 and a λ-interval a few mN
    wide (per-cable bounds tightened around the known optimum)."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        xi = np.concatenate([[rng.uniform(0.5e-3, 2e-3)], rng.uniform(0.2, 1.0, 3)])
        xi = xi[rng.permutation(4)]
        xi /= np.linalg.norm(xi)
        A = _matrix_with_null(xi, np.array([0.3, rng.uniform(0.01, 0.3), 3e-4]), rng)
        lo, hi = np.full(4, 1.0), np.full(4, 150.0)
        F, _ = _known_optimum(A, lo, hi, rng, spread=rng.uniform(5.0, 200.0))
        # shrink the λ interval around F (μ = 0) to a width of 1-5 mN; F stays optimal
        w = rng.uniform(1e-3, 5e-3)
        if _interval_width(F, xi, lo, hi) < w:
            continue
        u = rng.uniform(0.0, 1.0)
        big = np.flatnonzero(xi > 0.1)
        j, k = rng.choice(big, 2, replace=True)
        lo = lo.copy()
        hi = hi.copy()
        hi[j] = min(hi[j], F[j] + xi[j] * w * (1.0 - u))
        lo[k] = max(lo[k], F[k] - xi[k] * w * u)
        out.append(
            Problem(
                A,
                A @ F,
                lo,
                hi,
                F,
                width=_interval_width(F, xi, lo, hi),
                family="ill-conditioned",
                h=np.ones(4),
                c=np.zeros(4),
            )
        )
    return out


def multi_redundant(
    count: int,
    seed: int = 2,
    shapes: tuple[tuple[int, int], ...] = ((3, 5), (3, 6), (5, 7), (2, 6)),
) -> list[Problem]:
    """Random n×m problems with m − n ≥ 2, bounds [1, 150] N, some weighted with a reference."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(count):
        n, m = shapes[i % len(shapes)]
        A = rng.standard_normal((n, m)) * rng.uniform(0.05, 0.4)
        lo, hi = np.full(m, 1.0), np.full(m, 150.0)
        if i % 3 == 2:
            h = rng.uniform(0.5, 2.0, m) ** 2
            c = rng.uniform(1.0, 150.0, m)
        else:
            h, c = np.ones(m), np.zeros(m)
        F, _ = _known_optimum(A, lo, hi, rng, rng.uniform(5.0, 200.0), h, c)
        out.append(Problem(A, A @ F, lo, hi, F, family=f"{n}x{m}", h=h, c=c))
    return out


def robot_problems(
    robot: Any, q0: FloatArray, count: int, seed: int = 3, box: float = np.radians(10.0)
) -> list[Problem]:
    """Problems with A = A(q) of a robot at random q in q0 ± box, τ from a known optimum."""
    rng = np.random.default_rng(seed)
    lo, hi = (np.asarray(b, dtype=np.float64) for b in robot.tension_bounds)
    out = []
    for _ in range(count):
        A = robot.structure_matrix(q0 + rng.uniform(-box, box, q0.size))
        F, _ = _known_optimum(A, lo, hi, rng, spread=rng.uniform(5.0, 100.0))
        m = A.shape[1]
        out.append(Problem(A, A @ F, lo, hi, F, family="robot", h=np.ones(m), c=np.zeros(m)))
    return out


def infeasible(count: int, seed: int = 4) -> list[Problem]:
    """3×4 problems with no admissible tensions and a known least-wrench-error answer."""
    rng = np.random.default_rng(seed)
    out = []
    lo, hi = np.full(4, 1.0), np.full(4, 150.0)
    while len(out) < count:
        xi = rng.uniform(0.15, 1.0, 4)
        xi /= np.linalg.norm(xi)
        A = _matrix_with_null(xi, np.sort(rng.uniform(0.05, 0.5, 3))[::-1], rng)
        e = rng.standard_normal(3)
        e *= rng.uniform(0.1, 5.0) / np.linalg.norm(e)
        s = A.T @ e
        if (np.abs(s) < 1e-3 * np.abs(s).max()).any():
            continue
        F = np.where(s > 0, lo, hi)
        out.append(
            Problem(
                A,
                A @ F - e,
                lo,
                hi,
                F,
                feasible=False,
                wrench_error=float(np.linalg.norm(e)),
                family="infeasible",
                h=np.ones(4),
                c=np.zeros(4),
            )
        )
    return out


def brute_force_qp(
    A: FloatArray,
    tau: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    h: FloatArray | None = None,
    c: FloatArray | None = None,
    tol: float = 1e-9,
) -> FloatArray | None:
    """Exact minimiser of ½ Σ h (F − c)² s.t. A F = τ, lo ≤ F ≤ hi by enumerating faces.

    The optimum of a strictly convex QP over a polytope is the minimiser over the affine hull
    of the face whose relative interior contains it; so over every assignment of each cable to
    {free, at lo, at hi}, solve the equality-constrained QP on the free cables (KKT, lstsq) and
    keep the feasible candidate with the lowest cost. 3^m faces: for m ≤ 6.

    Returns:
        The optimum, or None when no candidate is feasible.
    """
    n, m = A.shape
    h = np.ones(m) if h is None else h
    c = np.zeros(m) if c is None else c
    best, best_cost = None, np.inf
    for pattern in itertools.product((0, 1, 2), repeat=m):
        p = np.array(pattern)
        F = np.where(p == 1, lo, np.where(p == 2, hi, 0.0))
        free = p == 0
        k = int(free.sum())
        rhs = tau - A[:, ~free] @ F[~free]
        if k:
            Af = A[:, free]
            K = np.block([[np.diag(h[free]), Af.T], [Af, np.zeros((n, n))]])
            sol = np.linalg.lstsq(K, np.concatenate([h[free] * c[free], rhs]), rcond=None)[0]
            F[free] = sol[:k]
        if np.linalg.norm(A @ F - tau) > tol * (1 + np.linalg.norm(tau)):
            continue
        if (F < lo - tol).any() or (F > hi + tol).any():
            continue
        cost = 0.5 * float(h @ (F - c) ** 2)
        if cost < best_cost:
            best, best_cost = F, cost
    return best


def kkt_residual(
    A: FloatArray,
    tau: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    F: FloatArray,
    h: FloatArray | None = None,
    c: FloatArray | None = None,
    active_tol: float = 1e-7,
) -> dict[str, float]:
    """Independent KKT check of F: primal residuals and the best multipliers' stationarity.

    Fits ν (free) and μ ≥ 0 for the bounds that F touches (within ``active_tol``) to
    h(F − c) + Aᵀν − μ_lo + μ_hi = 0 by bounded least squares (scipy's BVLS); the remaining
    misfit is the stationarity residual (complementarity holds by construction: only touched
    bounds get a multiplier).

    Returns:
        ``{"equality": ‖AF−τ‖, "bounds": max violation, "stationarity": misfit}``.
    """
    n, m = A.shape
    h = np.ones(m) if h is None else h
    c = np.zeros(m) if c is None else c
    g = h * (F - c)
    at_lo = np.flatnonzero(F - lo <= active_tol)
    at_hi = np.flatnonzero(hi - F <= active_tol)
    cols = [A.T, -np.eye(m)[:, at_lo], np.eye(m)[:, at_hi]]
    M = np.hstack(cols)
    lb = np.concatenate([np.full(n, -np.inf), np.zeros(at_lo.size + at_hi.size)])
    ub = np.full(M.shape[1], np.inf)
    res = lsq_linear(M, -g, bounds=(lb, ub), method="bvls", tol=1e-14)
    scale = 1.0 + float(np.abs(g).max())
    return {
        "equality": float(np.linalg.norm(A @ F - tau)),
        "bounds": float(max((lo - F).max(), (F - hi).max(), 0.0)),
        "stationarity": float(np.linalg.norm(M @ res.x + g)) / scale,
    }
