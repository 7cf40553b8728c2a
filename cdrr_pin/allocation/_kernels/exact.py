"""The exact driver: the active-set QP, else the least wrench error and the minimum-norm
tensions among its minimisers, into a record row; and a stack of problems in one loop.

Magnitudes far outside the physical range (entries of A or τ beyond 2^200 ≈ 1.6e60, or below
2^−200 for A) are handled by an exact power-of-two rescaling of the problem before the solve
(multiplying by 2^k is exact in binary floating point), so that no square overflows; problems in
the ordinary range take the unscaled arithmetic.
"""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._jit import kernel
from cdrr_pin.allocation._kernels.active_set import active_set_qp, cold_start
from cdrr_pin.allocation._kernels.interval import interval, interval_into, null_and_particular
from cdrr_pin.allocation._kernels.layout import (
    BIG_EXP,
    FALLBACK,
    FEASIBILITY_TOL,
    INFEASIBLE,
    ITERATIONS,
    M_ACTIVE_SET,
    M_LEAST_ERROR,
    M_LEAST_ERROR_QP,
    M_OVERFLOW,
    NEWTON_TOL,
    OPTIMAL,
    RESIDUAL,
    SLACK,
    STATUS,
    VIOLATION,
    WIDTH,
)
from cdrr_pin.allocation._kernels.least_wrench_error import least_wrench_error
from cdrr_pin.allocation._kernels.linalg import norm, residual_norm, slack_violation


@kernel
def _quick_infeasible(
    A: np.ndarray, tau: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float
) -> bool:
    """True when some τ_i is outside [Σ_j min(a_ij lo_j, a_ij hi_j), Σ_j max(...)] by more
    than ``tol``: no bounded tensions can give τ (a cheap, one-sided test)."""
    n, m = A.shape
    for i in range(n):
        low = 0.0
        high = 0.0
        for j in range(m):
            a = A[i, j]
            if a > 0.0:
                low += a * lo[j]
                high += a * hi[j]
            elif a < 0.0:
                low += a * hi[j]
                high += a * lo[j]
        if tau[i] < low - tol or tau[i] > high + tol:
            return True
    return False


@kernel
def _exponent(x: float) -> int:
    """k with 2^(k−1) ≤ |x| < 2^k (0 for x = 0)."""
    if x == 0.0 or not math.isfinite(x):
        return 0
    return math.frexp(x)[1]


@kernel
def scale_exponents(
    A: np.ndarray, tau: np.ndarray, lo: np.ndarray, hi: np.ndarray, c: np.ndarray
) -> tuple[int, int]:
    """Power-of-two exponents (ea, ef) that bring A (×2^−ea) and the tensions (×2^−ef, τ by
    2^−(ea+ef)) into the range where no square overflows; (0, 0) in the ordinary range."""
    n, m = A.shape
    amax = 0.0
    for i in range(n):
        for j in range(m):
            amax = max(amax, abs(A[i, j]))
    ea = _exponent(amax)
    if -BIG_EXP <= ea <= BIG_EXP:
        ea = 0
    tmax = 0.0
    for i in range(n):
        tmax = max(tmax, abs(tau[i]))
    fmax = 0.0
    fmin = math.inf  # the smallest non-zero bound or reference: it must not underflow
    for j in range(m):
        for v in (abs(lo[j]), abs(c[j]), abs(hi[j])):
            if math.isfinite(v):
                fmax = max(fmax, v)
                if v > 0.0:
                    fmin = min(fmin, v)
    et = _exponent(tmax) - ea if tmax > 0.0 else -100000
    ef = max(et, _exponent(fmax))
    if math.isfinite(fmin):
        ef = min(ef, _exponent(fmin) + 1000)
    if ef <= BIG_EXP:
        ef = 0
    return ea, ef


@kernel
def exact_into(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    nu: np.ndarray,
    warm: bool,
    ok_code: float,
    row: np.ndarray,
) -> int:
    """The exact allocation for any n×m into ``row``; returns the method code.

    The active-set method from ``nu`` (when ``warm``) and from 0; if it does not converge (or a
    row of τ lies outside what the bounds allow), the least-wrench-error tensions, then the
    minimum-norm tensions among the minimisers (the QP for the torque A F they reach). Status
    ``ok_code`` when the tensions give τ (to FEASIBILITY_TOL·(1 + ‖τ‖)), ``infeasible``
    otherwise. ``nu`` receives the final multipliers (the next call's warm start).

    Method codes: 0 active set, 1 least wrench error then the QP, 2 least wrench error alone,
    3 the tensions overflow (row not usable).
    """
    n, m = A.shape
    ea, ef = scale_exponents(A, tau, lo, hi, c)
    scaled = ea != 0 or ef != 0
    unit = 1.0  # 1 N·m in the problem's units: the absolute part of the tolerances
    if scaled:  # a problem out of range: solved as As F' = τs, F = 2^ef F' (cold)
        As = np.empty((n, m))
        ts = np.empty(n)
        los = np.empty(m)
        his = np.empty(m)
        cs = np.empty(m)
        for i in range(n):
            ts[i] = math.ldexp(tau[i], -ea - ef)
            for j in range(m):
                As[i, j] = math.ldexp(A[i, j], -ea)
        for j in range(m):
            los[j] = math.ldexp(lo[j], -ef)
            his[j] = math.ldexp(hi[j], -ef)
            cs[j] = math.ldexp(c[j], -ef)
        for i in range(n):
            nu[i] = 0.0
        unit = math.ldexp(1.0, -ea - ef)
        warm = False
    else:
        As, ts, los, his, cs = A, tau, lo, hi, c
    F = np.empty(m)
    tau_n = norm(ts)
    tol = NEWTON_TOL * (unit + tau_n)
    feas_tol = FEASIBILITY_TOL * (unit + tau_n)
    iterations = 0
    method = M_ACTIVE_SET
    converged = False
    if not _quick_infeasible(As, ts, los, his, feas_tol):
        if warm:
            converged, it = active_set_qp(As, ts, h, cs, los, his, nu, tol, 100, F)
            iterations += it
        if not converged:  # a warm start must not decide feasibility: start again, cold
            cold_start(As, ts, h, cs, nu)
            converged, it = active_set_qp(As, ts, h, cs, los, his, nu, tol, 100, F)
            iterations += it
    feasible = converged
    if not converged:
        Fl = np.empty(m)
        iterations += least_wrench_error(As, ts, los, his, Fl)
        reached = np.empty(n)
        for i in range(n):
            s = As[i, 0] * Fl[0]
            for j in range(1, m):
                s += As[i, j] * Fl[j]
            reached[i] = s
        err = residual_norm(As, ts, Fl)
        feasible = err <= feas_tol
        # the minimum-norm tensions among the minimisers: the QP for the torque they reach
        cold_start(As, reached, h, cs, nu)
        tol2 = NEWTON_TOL * (unit + norm(reached))
        ok2, it2 = active_set_qp(As, reached, h, cs, los, his, nu, tol2, 100, F)
        iterations += it2
        if ok2 and residual_norm(As, ts, F) <= err + NEWTON_TOL * (unit + tau_n):
            method = M_LEAST_ERROR_QP
        else:
            method = M_LEAST_ERROR
            for j in range(m):
                F[j] = Fl[j]
            for i in range(n):
                nu[i] = 0.0
    for j in range(m):
        row[j] = F[j]
    slack, violation = slack_violation(F, los, his)
    if not feasible:
        row[m + STATUS] = INFEASIBLE
    elif method == M_LEAST_ERROR:  # gives τ, but the minimum norm was not reached: say so
        row[m + STATUS] = FALLBACK
    else:
        row[m + STATUS] = ok_code
    row[m + RESIDUAL] = residual_norm(As, ts, F)
    row[m + VIOLATION] = violation
    if m == n + 1:  # the interval of λ of the torque asked for (negative when empty)
        xi = np.empty(m)
        fp = np.empty(m)
        if null_and_particular(As, ts, xi, fp):
            lam_lo, lam_hi = interval(fp, xi, los, his)
            row[m + WIDTH] = lam_hi - lam_lo
        else:
            row[m + WIDTH] = math.nan
    else:
        row[m + WIDTH] = math.nan
    row[m + SLACK] = slack
    row[m + ITERATIONS] = iterations
    if not scaled:
        return method
    for j in range(m):
        v = math.ldexp(row[j], ef)
        row[j] = lo[j] if v < lo[j] else (hi[j] if v > hi[j] else v)  # the box, exactly
        if not math.isfinite(row[j]):
            method = M_OVERFLOW
    # the evidence of the answer itself, in the caller's units (the scaled tolerance
    # 1e-9·(1 + ‖τ'‖) is another one): residual, and feasibility decided on it
    residual = residual_norm(A, tau, row)  # F = the row's first m entries (A has m columns)
    row[m + RESIDUAL] = residual
    if residual <= FEASIBILITY_TOL * (1.0 + norm(tau)):
        if row[m + STATUS] == INFEASIBLE:
            row[m + STATUS] = FALLBACK if method == M_LEAST_ERROR else ok_code
    else:
        row[m + STATUS] = INFEASIBLE
    row[m + VIOLATION] = math.ldexp(row[m + VIOLATION], ef)
    row[m + WIDTH] = math.ldexp(row[m + WIDTH], ef)
    row[m + SLACK] = math.ldexp(row[m + SLACK], ef)
    for i in range(n):
        nu[i] = 0.0  # multipliers of the scaled problem: no warm start from them
    return method


@kernel
def exact_into_packed(
    A: np.ndarray,
    tau: np.ndarray,
    problem: np.ndarray,
    nu: np.ndarray,
    warm: bool,
    ok_code: float,
    row: np.ndarray,
) -> int:
    """:func:`exact_into` with ``problem`` = the rows (h, c, lo, hi) of one (4, m) array.

    The same computation; an allocator whose weights, reference and bounds do not change from
    call to call passes them as one array (four fewer arguments to convert per call).
    """
    return exact_into(
        A, tau, problem[0], problem[1], problem[2], problem[3], nu, warm, ok_code, row
    )


@kernel
def batch_into(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    interval_method: bool,
    weighted: bool,
    warm_start: bool,
    rec: np.ndarray,
    methods: np.ndarray,
) -> None:
    """Solve a stack of problems (K, n, m) into the record rows ``rec`` (K, m + EVIDENCE) with
    the kernels of the single solves: the interval method (then the exact method where its
    interval is empty or A is rank-deficient) or the exact method, cold or warm-started from
    the previous row's multipliers."""
    K, n, _m = A.shape
    nu = np.zeros(n)
    for k in range(K):
        row = rec[k]
        if interval_method:
            code = interval_into(A[k], tau[k], lo[k], hi[k], h, c[k], weighted, row)
            if code == 1:
                methods[k] = -1
                continue
            for i in range(n):
                nu[i] = 0.0
            methods[k] = exact_into(A[k], tau[k], h, c[k], lo[k], hi[k], nu, False, FALLBACK, row)
        else:
            if not warm_start:
                for i in range(n):
                    nu[i] = 0.0
            methods[k] = exact_into(
                A[k], tau[k], h, c[k], lo[k], hi[k], nu, warm_start and k > 0, OPTIMAL, row
            )
