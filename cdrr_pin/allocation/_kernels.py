"""The allocation engine: compiled kernels for every n×m problem (numba).

One implementation per computation, for any number of joints n and cables m (tested up to
12×32):

- :func:`certify_into`: the tensions F(ν) = clip(c − H⁻¹Aᵀν, lo, hi) of a candidate multiplier ν,
  accepted when they give τ to a tolerance;
- :func:`dual_newton`: the minimum-norm QP min ½(F − c)ᵀH(F − c) s.t. A F = τ, lo ≤ F ≤ hi by
  semismooth Newton on the dual (an active-set method on the cables, ending with an exact
  linear solve on the final free set);
- :func:`least_wrench_error`: min ‖A F − τ‖ over the box by a primal active-set method for
  bounded least squares (the free columns kept linearly independent; each free set solved
  exactly by the normal equations);
- :func:`exact_into`: the whole exact method (dual Newton, else least wrench error and then the
  minimum-norm tensions among its minimisers), written into a record row;
- :func:`interval_into`: the paper's interval method for one redundant cable (Eqs. 10-15).

The 3×4 problem of the paper keeps an unrolled branch inside :func:`null_and_particular` and
:func:`null_vector` (the signed minors and Cramer's rule): the general Householder branch costs
about twice as much there, and the unrolled one gives the paper's numbers bit for bit.

Every result kernel writes one row of an allocation record (see
:class:`cdrr_pin.allocation.record.AllocationRecord`): the m tensions, then the evidence
columns at the offsets below.

Magnitudes far outside the physical range (entries of A or τ beyond 2^200 ≈ 1.6e60, or below
2^−200 for A) are handled by an exact power-of-two rescaling of the problem before the solve
(multiplying by 2^k is exact in binary floating point), so that no square overflows; problems in
the ordinary range take the unscaled arithmetic.
"""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._jit import kernel

# --- record layout: column offsets after the m tensions (AllocationRecord reads these) ---------
STATUS = 0
RESIDUAL = 1
VIOLATION = 2
WIDTH = 3
SLACK = 4
ITERATIONS = 5
EVIDENCE = 6
"""Number of evidence columns after the m tensions."""

# --- status codes (the order of cdrr_pin.allocation.base.Status; base checks it) --------------
OPTIMAL = 0.0
FALLBACK = 1.0
INFEASIBLE = 2.0
UNCONSTRAINED = 3.0
INACCURATE = 4.0

# --- method codes returned by exact_into --------------------------------------------------------
M_DUAL_NEWTON = 0
M_LEAST_ERROR_QP = 1
M_LEAST_ERROR = 2
M_OVERFLOW = 3
"""The tensions that answer are beyond the float range (an infinite upper bound and a torque
near the largest float): the caller raises."""

RANK_TOL = 1e-12
"""Relative size below which A is taken as rank-deficient (3×4: ‖ξ‖ against ‖A‖_F³;
otherwise the smallest against the largest diagonal entry of R in Aᵀ = QR)."""

POINT_TOL = 1e-10
"""[N] an interval of λ that is empty by less than this is a single point (rounding)."""

NEWTON_TOL = 1e-12
"""Dual Newton stops when ‖A F − τ‖ ≤ NEWTON_TOL·(1 + ‖τ‖) [N·m]."""

STALL_ACCEPT = 1e3
"""When rounding stops the dual Newton iteration (no ascent left) above its tolerance, F(ν) is
still accepted within STALL_ACCEPT times it: F(ν) is exactly optimal for the torque A F(ν) it
gives, so this is a backward error of at most 1e-9·(1 + ‖τ‖)."""

FEASIBILITY_TOL = 1e-9
"""A least-wrench-error answer within FEASIBILITY_TOL·(1 + ‖τ‖) of τ counts as feasible."""

BIG_EXP = 200
"""Rescale the problem when an entry of A or τ (or a bound) is beyond 2^BIG_EXP."""


# --- small helpers ----------------------------------------------------------------------------


@kernel
def inputs_ok(A: np.ndarray, tau: np.ndarray, max_a: float) -> bool:
    """True when every entry of A and τ is finite and every |A_ij| ≤ ``max_a``."""
    n, m = A.shape
    for i in range(n):
        if not math.isfinite(tau[i]):
            return False
        for j in range(m):
            if not abs(A[i, j]) <= max_a:
                return False
    return True


@kernel
def norm(x: np.ndarray) -> float:
    """‖x‖₂ by a chain of hypot (no overflow of the squares) [units of x]."""
    acc = 0.0
    for i in range(x.size):
        acc = math.hypot(acc, x[i])
    return acc


@kernel
def residual_norm(A: np.ndarray, tau: np.ndarray, F: np.ndarray) -> float:
    """‖A F − τ‖₂ [N·m] (rows summed left to right, then a hypot chain)."""
    n, m = A.shape
    acc = 0.0
    for i in range(n):
        s = A[i, 0] * F[0]
        for j in range(1, m):
            s += A[i, j] * F[j]
        acc = math.hypot(acc, s - tau[i])
    return acc


@kernel
def slack_violation(F: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[float, float]:
    """(smallest distance of F from its bounds [N], largest bound violation ≥ 0 [N])."""
    worst = -math.inf
    for j in range(F.size):
        a = lo[j] - F[j]
        b = F[j] - hi[j]
        if a > worst:
            worst = a
        if b > worst:
            worst = b
    return -worst, max(worst, 0.0)


@kernel
def _cholesky_solve(M: np.ndarray, p: int, b: np.ndarray, x: np.ndarray, rel: float) -> bool:
    """Solve M[:p, :p] x = b[:p] for a symmetric positive definite M, in place (L in the lower
    triangle). False when a pivot falls below ``rel`` times its diagonal entry (dependent)."""
    if not _cholesky(M, p, rel):
        return False
    _cholesky_back(M, p, b, x)
    return True


@kernel
def _normal_equations(
    A: np.ndarray, cols: np.ndarray, p: int, rhs: np.ndarray, N: np.ndarray, y: np.ndarray
) -> None:
    """N = A_cᵀA_c and y = A_cᵀ rhs for the first p columns ``cols`` of A (the fit of a bounded
    least-squares step, solved by :func:`_cholesky`)."""
    n = A.shape[0]
    for a in range(p):
        ja = cols[a]
        s = 0.0
        for i in range(n):
            s += A[i, ja] * rhs[i]
        y[a] = s
        for bb in range(a + 1):
            jb = cols[bb]
            t = 0.0
            for i in range(n):
                t += A[i, ja] * A[i, jb]
            N[a, bb] = t
            N[bb, a] = t


@kernel
def _cholesky(M: np.ndarray, p: int, rel: float) -> bool:
    """M[:p, :p] = L Lᵀ in place (L in the lower triangle); False for a small pivot."""
    for j in range(p):
        s = M[j, j]
        for k in range(j):
            s -= M[j, k] * M[j, k]
        if not s > rel * M[j, j] or not s > 0.0:
            return False
        d = math.sqrt(s)
        M[j, j] = d
        for i in range(j + 1, p):
            t = M[i, j]
            for k in range(j):
                t -= M[i, k] * M[j, k]
            M[i, j] = t / d
    return True


@kernel
def _cholesky_back(M: np.ndarray, p: int, b: np.ndarray, x: np.ndarray) -> None:
    """x = (L Lᵀ)⁻¹ b with L from :func:`_cholesky` (lower triangle of M)."""
    for i in range(p):
        t = b[i]
        for k in range(i):
            t -= M[i, k] * x[k]
        x[i] = t / M[i, i]
    for i in range(p - 1, -1, -1):
        t = x[i]
        for k in range(i + 1, p):
            t -= M[k, i] * x[k]
        x[i] = t / M[i, i]


# --- one redundant cable: null vector, particular solution, interval --------------------------


@kernel
def _null_vector_3x4(A: np.ndarray, xi: np.ndarray) -> bool:
    """Unit null vector of a 3×4 A into ``xi`` (Σξ ≥ 0) from the signed 3×3 minors."""
    a0, a1, a2, a3 = A[0, 0], A[0, 1], A[0, 2], A[0, 3]
    b0, b1, b2, b3 = A[1, 0], A[1, 1], A[1, 2], A[1, 3]
    e0, e1, e2, e3 = A[2, 0], A[2, 1], A[2, 2], A[2, 3]
    m01 = b0 * e1 - b1 * e0
    m02 = b0 * e2 - b2 * e0
    m03 = b0 * e3 - b3 * e0
    m12 = b1 * e2 - b2 * e1
    m13 = b1 * e3 - b3 * e1
    m23 = b2 * e3 - b3 * e2
    x0 = a1 * m23 - a2 * m13 + a3 * m12
    x1 = a2 * m03 - a0 * m23 - a3 * m02
    x2 = a0 * m13 - a1 * m03 + a3 * m01
    x3 = a1 * m02 - a0 * m12 - a2 * m01
    nrm = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2 + x3 * x3)
    fro2 = (
        a0 * a0
        + a1 * a1
        + a2 * a2
        + a3 * a3
        + b0 * b0
        + b1 * b1
        + b2 * b2
        + b3 * b3
        + e0 * e0
        + e1 * e1
        + e2 * e2
        + e3 * e3
    )
    if not nrm > RANK_TOL * fro2 * math.sqrt(fro2):
        return False
    s = 1.0 / nrm if x0 + x1 + x2 + x3 >= 0 else -1.0 / nrm
    xi[0] = x0 * s
    xi[1] = x1 * s
    xi[2] = x2 * s
    xi[3] = x3 * s
    return True


@kernel
def _householder(A: np.ndarray, V: np.ndarray, beta: np.ndarray, R: np.ndarray) -> bool:
    """Householder QR of Aᵀ (m×n, m = n + 1): reflectors in the columns of V (m×n) with their
    β, R (n×n) upper triangular. False when min |R_ii| ≤ RANK_TOL·max |R_ii| (rank-deficient)."""
    n, m = A.shape
    B = np.empty((m, n))
    for i in range(m):
        for j in range(n):
            B[i, j] = A[j, i]
    big = 0.0
    small = math.inf
    for k in range(n):
        alpha = 0.0
        for i in range(k, m):
            alpha = math.hypot(alpha, B[i, k])
        if B[k, k] > 0:
            alpha = -alpha
        for i in range(m):
            V[i, k] = 0.0
        for i in range(k, m):
            V[i, k] = B[i, k]
        V[k, k] -= alpha
        vv = 0.0
        for i in range(k, m):
            vv += V[i, k] * V[i, k]
        beta[k] = 0.0 if vv == 0.0 else 2.0 / vv
        for j in range(k, n):
            s = 0.0
            for i in range(k, m):
                s += V[i, k] * B[i, j]
            s *= beta[k]
            for i in range(k, m):
                B[i, j] -= s * V[i, k]
        d = abs(alpha)
        big = max(big, d)
        small = min(small, d)
    for i in range(n):
        for j in range(n):
            R[i, j] = B[i, j] if j >= i else 0.0
    return big > 0.0 and small > RANK_TOL * big


@kernel
def _apply_q(V: np.ndarray, beta: np.ndarray, x: np.ndarray) -> None:
    """x ← Q x with Q = H_0 H_1 ⋯ H_{n−1} (the reflectors of :func:`_householder`)."""
    m, n = V.shape
    for k in range(n - 1, -1, -1):
        s = 0.0
        for i in range(k, m):
            s += V[i, k] * x[i]
        s *= beta[k]
        for i in range(k, m):
            x[i] -= s * V[i, k]


@kernel
def _sign_and_normalise(xi: np.ndarray) -> None:
    nrm = norm(xi)
    total = 0.0
    for j in range(xi.size):
        total += xi[j]
    s = 1.0 / nrm if total >= 0 else -1.0 / nrm
    for j in range(xi.size):
        xi[j] *= s


@kernel
def _qr_null(A: np.ndarray, V: np.ndarray, beta: np.ndarray, R: np.ndarray, xi: np.ndarray) -> bool:
    """Aᵀ = QR (Householder, into V, beta, R) and ξ = Q e_m, signed (Σξ ≥ 0) and of unit norm;
    False when A is rank-deficient (an n×(n+1) A: ξ spans its null space)."""
    m = A.shape[1]
    if not _householder(A, V, beta, R):
        return False
    for j in range(m):
        xi[j] = 0.0
    xi[m - 1] = 1.0
    _apply_q(V, beta, xi)
    _sign_and_normalise(xi)
    return True


@kernel
def null_vector(A: np.ndarray, xi: np.ndarray) -> bool:
    """Unit null vector ξ of an n×(n+1) A (Σξ ≥ 0, Eq. 13) into ``xi``; False when A is
    rank-deficient. 3×4: the signed minors; otherwise the last column of Q in Aᵀ = QR."""
    n, m = A.shape
    if n == 3 and m == 4:
        return _null_vector_3x4(A, xi)
    return _qr_null(A, np.empty((m, n)), np.empty(n), np.empty((n, n)), xi)


@kernel
def null_and_particular(A: np.ndarray, tau: np.ndarray, xi: np.ndarray, fp: np.ndarray) -> bool:
    """Unit null vector ξ (Σξ ≥ 0) and the minimum-norm solution F_p = A⁺τ of an n×(n+1)
    system (Eqs. 11-13). False when A is rank-deficient or τ is not finite.

    3×4: ξ_j = (−1)^j det(A without column j); F_p by Cramer's rule on the three columns with
    the largest minor, projected orthogonally to ξ. Otherwise Aᵀ = QR: ξ = Q e_m and
    F_p = Q [R⁻ᵀτ; 0].
    """
    n, m = A.shape
    for i in range(n):
        if not math.isfinite(tau[i]):
            return False
    if n == 3 and m == 4:
        if not _null_vector_3x4(A, xi):
            return False
        t0, t1, t2 = tau[0], tau[1], tau[2]
        j = 0
        big = abs(xi[0])
        for c in range(1, 4):
            if abs(xi[c]) > big:
                j, big = c, abs(xi[c])
        i = 1 if j == 0 else 0
        kk = 2 if j <= 1 else 1
        ll = 3 if j <= 2 else 2
        p0, p1, p2 = A[0, i], A[1, i], A[2, i]
        q0, q1, q2 = A[0, kk], A[1, kk], A[2, kk]
        r0, r1, r2 = A[0, ll], A[1, ll], A[2, ll]
        c0 = q1 * r2 - q2 * r1
        c1 = q2 * r0 - q0 * r2
        c2 = q0 * r1 - q1 * r0
        inv = 1.0 / (p0 * c0 + p1 * c1 + p2 * c2)
        for c in range(4):
            fp[c] = 0.0
        fp[i] = (t0 * c0 + t1 * c1 + t2 * c2) * inv
        fp[kk] = (
            p0 * (t1 * r2 - t2 * r1) + p1 * (t2 * r0 - t0 * r2) + p2 * (t0 * r1 - t1 * r0)
        ) * inv
        fp[ll] = (
            p0 * (q1 * t2 - q2 * t1) + p1 * (q2 * t0 - q0 * t2) + p2 * (q0 * t1 - q1 * t0)
        ) * inv
        p = fp[0] * xi[0] + fp[1] * xi[1] + fp[2] * xi[2] + fp[3] * xi[3]
        for c in range(4):
            fp[c] -= p * xi[c]
        return True
    V = np.empty((m, n))
    beta = np.empty(n)
    R = np.empty((n, n))
    if not _qr_null(A, V, beta, R, xi):
        return False
    # Rᵀ y = τ (forward substitution), F_p = Q [y; 0]
    for i in range(n):
        s = tau[i]
        for k in range(i):
            s -= R[k, i] * fp[k]
        fp[i] = s / R[i, i]
    fp[m - 1] = 0.0
    _apply_q(V, beta, fp)
    return True


@kernel
def interval(fp: np.ndarray, xi: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[float, float]:
    """[λ_lo, λ_hi] with lo ≤ F_p + ξ λ ≤ hi (Eqs. 14-15); empty when λ_lo > λ_hi."""
    lam_lo = -math.inf
    lam_hi = math.inf
    for j in range(fp.size):
        f, x, lj, uj = fp[j], xi[j], lo[j], hi[j]
        if x > 0.0:
            v = (lj - f) / x
            w = (uj - f) / x
        elif x < 0.0:
            v = (uj - f) / x
            w = (lj - f) / x
        elif lj <= f <= uj:
            continue
        else:
            return math.inf, -math.inf
        if v > lam_lo:
            lam_lo = v
        if w < lam_hi:
            lam_hi = w
    return lam_lo, lam_hi


@kernel
def width_around(A: np.ndarray, F: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """Width of {λ : lo ≤ F + ξ λ ≤ hi} for the unit null vector ξ of an n×(n+1) A [N]
    (−inf for a rank-deficient A; NaN when A does not have one redundant cable)."""
    n, m = A.shape
    if m != n + 1:
        return math.nan
    xi = np.empty(m)
    if not null_vector(A, xi):
        return -math.inf
    lam_lo, lam_hi = interval(F, xi, lo, hi)
    return lam_hi - lam_lo


@kernel
def interval_into(
    A: np.ndarray,
    tau: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    weighted: bool,
    row: np.ndarray,
) -> int:
    """Optimal tensions of an n×(n+1) problem by the interval method (Eqs. 10-15) into ``row``.

    F = F_p + ξ λ* clipped to the bounds, with λ* the vertex of ½ Σ h_j (F_p,j + ξ_j λ − c_j)²
    (λ* = −F_p·ξ ≈ 0 for the minimum-norm tensions, ``weighted`` False) clipped to
    [λ_lo, λ_hi]; the interval width is λ_hi − λ_lo [N].

    Returns:
        1: solved (row written, status optimal); 0: empty interval (only the width written,
        negative, −inf when a cable the null space does not move is out of its bounds);
        −1: rank-deficient A, non-finite τ or F_p, or a residual that rounding puts above
        FEASIBILITY_TOL·(1 + ‖τ‖) (width NaN): the exact method must answer. Shapes are not
        checked.
    """
    _n, m = A.shape
    xi = np.empty(m)
    fp = np.empty(m)
    if not null_and_particular(A, tau, xi, fp) or not math.isfinite(norm(fp)):
        row[m + WIDTH] = math.nan  # rank-deficient, or F_p beyond the float range
        return -1
    lam_lo, lam_hi = interval(fp, xi, lo, hi)
    if lam_lo > lam_hi:
        if lam_lo - lam_hi > POINT_TOL:
            row[m + WIDTH] = lam_hi - lam_lo
            return 0
        lam_lo = lam_hi = 0.5 * (lam_lo + lam_hi)  # a one-point interval, up to rounding
    if weighted:
        num = 0.0
        den = 0.0
        for j in range(m):
            num += h[j] * xi[j] * (fp[j] - c[j])
            den += h[j] * xi[j] * xi[j]
        lam = -num / den
    else:
        lam = -(fp[0] * xi[0])
        for j in range(1, m):
            lam -= fp[j] * xi[j]  # ≈ 0: F_p ⟂ ξ
    lam = lam_lo if lam < lam_lo else (lam_hi if lam > lam_hi else lam)
    for j in range(m):
        v = fp[j] + xi[j] * lam
        row[j] = lo[j] if v < lo[j] else (hi[j] if v > hi[j] else v)
    F = row[:m]
    residual = residual_norm(A, tau, F)
    if not residual <= FEASIBILITY_TOL * (1.0 + norm(tau)):  # rounding beyond the tolerance
        row[m + WIDTH] = math.nan
        return -1
    slack, _ = slack_violation(F, lo, hi)
    row[m + STATUS] = OPTIMAL
    row[m + RESIDUAL] = residual
    row[m + VIOLATION] = 0.0  # F is clipped to the box
    row[m + WIDTH] = lam_hi - lam_lo
    row[m + SLACK] = slack
    row[m + ITERATIONS] = 0.0
    return 1


# --- certificate --------------------------------------------------------------------------------


@kernel
def certify_into(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    nu: np.ndarray,
    tol: float,
    row: np.ndarray,
) -> bool:
    """Certified tensions F(ν) = clip(c − H⁻¹Aᵀν, lo, hi) into ``row`` (status optimal).

    F(ν) is within the bounds and exactly optimal for the torque A F(ν) it gives; it is
    accepted when ‖A F(ν) − τ‖ ≤ ``tol`` (NaN in ν is rejected). ν may be longer than n (OSQP's
    multipliers of all constraints): its first n entries are used. The interval width is taken
    around F(ν). False (nothing written) when the certificate fails.
    """
    n, m = A.shape
    F = np.empty(m)
    for j in range(m):
        s = A[0, j] * nu[0]
        for i in range(1, n):
            s += A[i, j] * nu[i]
        z = c[j] - s / h[j]
        F[j] = lo[j] if z < lo[j] else (hi[j] if z > hi[j] else z)
    residual = residual_norm(A, tau, F)
    if not residual <= tol:
        return False
    for j in range(m):
        row[j] = F[j]
    slack, _ = slack_violation(F, lo, hi)
    row[m + STATUS] = OPTIMAL
    row[m + RESIDUAL] = residual
    row[m + VIOLATION] = 0.0  # F(ν) is clipped to the box
    row[m + WIDTH] = width_around(A, F, lo, hi)
    row[m + SLACK] = slack
    row[m + ITERATIONS] = 0.0
    return True


# --- dual active-set (semismooth Newton) QP -------------------------------------------------------


@kernel
def _dual_state(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    nu: np.ndarray,
    z: np.ndarray,
    F: np.ndarray,
    r: np.ndarray,
) -> float:
    """z = c − H⁻¹Aᵀν, F = clip(z), r = A F − τ; returns the dual value g(ν)."""
    n, m = A.shape
    g = 0.0
    for j in range(m):
        s = A[0, j] * nu[0]
        for i in range(1, n):
            s += A[i, j] * nu[i]
        zj = c[j] - s / h[j]
        z[j] = zj
        fj = lo[j] if zj < lo[j] else (hi[j] if zj > hi[j] else zj)
        F[j] = fj
        g += 0.5 * h[j] * (fj - c[j]) * (fj - c[j])
    for i in range(n):
        s = A[i, 0] * F[0]
        for j in range(1, m):
            s += A[i, j] * F[j]
        r[i] = s - tau[i]
        g += nu[i] * r[i]
    return g


@kernel
def _newton_system(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    z: np.ndarray,
    F: np.ndarray,
    M: np.ndarray,
    b: np.ndarray,
) -> int:
    """M = A_f H_f⁻¹ A_fᵀ over the free cables (lo < z < hi) and b = A_f c_f + A_b F_b − τ,
    so that the full Newton step lands on ν = M⁻¹ b; returns the number of free cables."""
    n, m = A.shape
    for i in range(n):
        b[i] = -tau[i]
        for k in range(n):
            M[i, k] = 0.0
    free = 0
    for j in range(m):
        if lo[j] < z[j] < hi[j]:
            free += 1
            w = 1.0 / h[j]
            for i in range(n):
                aij = A[i, j] * w
                for k in range(i + 1):
                    M[i, k] += aij * A[k, j]
                b[i] += A[i, j] * c[j]
        else:
            for i in range(n):
                b[i] += A[i, j] * F[j]
    for i in range(n):
        for k in range(i + 1, n):
            M[i, k] = M[k, i]
    return free


@kernel
def _line_search(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    z: np.ndarray,
    d: np.ndarray,
    slope0: float,
) -> float:
    """Exact maximiser t ≥ 0 of the dual along ν + t d (a concave piecewise quadratic).

    Along the line z_j(t) = z_j − t s_j / h_j with s = Aᵀd, the derivative
    φ'(t) = Σ_j s_j clip(z_j(t)) − τᵀd is piecewise linear and non-increasing, with breakpoints
    where a cable meets a bound; the pieces are walked in order until φ' reaches 0. Returns
    inf when φ' stays positive (the dual is unbounded: τ is infeasible).
    """
    n, m = A.shape
    sd = np.empty(m)
    tau_d = 0.0
    for i in range(n):
        tau_d += tau[i] * d[i]
    bps = np.empty(2 * m)
    nb = 0
    for j in range(m):
        s = A[0, j] * d[0]
        for i in range(1, n):
            s += A[i, j] * d[i]
        sd[j] = s
        if s != 0.0:
            for bound in (lo[j], hi[j]):
                if math.isfinite(bound):
                    t = (z[j] - bound) * h[j] / s
                    if t > 0.0:
                        bps[nb] = t
                        nb += 1
    ts = np.sort(bps[:nb])
    prev = 0.0
    dprev = slope0
    if not dprev > 0.0:
        return 0.0
    for k in range(nb + 1):
        last = k == nb
        tk = math.inf if last else ts[k]
        if not last and tk <= prev:
            continue
        mid = prev + 1.0 if last else 0.5 * (prev + tk)
        kappa = 0.0
        for j in range(m):
            zj = z[j] - mid * sd[j] / h[j]
            if lo[j] < zj < hi[j]:
                kappa += sd[j] * sd[j] / h[j]
        if kappa > 0.0:
            t_star = prev + dprev / kappa
            if t_star <= tk:
                return t_star
        if last:
            return math.inf
        phi = -tau_d
        size = abs(tau_d)
        for j in range(m):
            zj = z[j] - tk * sd[j] / h[j]
            fj = lo[j] if zj < lo[j] else (hi[j] if zj > hi[j] else zj)
            phi += sd[j] * fj
            size += abs(sd[j] * fj)
        prev = tk
        dprev = phi
        if not dprev > 1e-13 * size:  # φ' = 0 to rounding: the maximiser is this breakpoint
            return tk
    return prev


@kernel
def _complete(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    nu: np.ndarray,
    z: np.ndarray,
    F: np.ndarray,
    tol: float,
    nu_out: np.ndarray,
    F_out: np.ndarray,
) -> bool:
    """The exact answer of a free set S with fewer than n cables (M singular), if it is one.

    F_S = argmin ‖A_S F_S − (τ − A_b F_b)‖ (unique when A_S has full column rank), then the
    multipliers closest to ν that make stationarity on S exact, ν* = ν + A_S w with
    (A_SᵀA_S) w = −H_S(F_S − c_S) − A_Sᵀν. F(ν*) is certified when it gives τ to ``tol``.
    """
    n, m = A.shape
    idx = np.empty(m, dtype=np.int64)
    p = 0
    for j in range(m):
        if lo[j] < z[j] < hi[j]:
            idx[p] = j
            p += 1
    if p == 0 or p >= n:
        return False
    rhs = np.empty(n)
    for i in range(n):
        s = tau[i]
        for j in range(m):
            if not lo[j] < z[j] < hi[j]:
                s -= A[i, j] * F[j]
        rhs[i] = s
    N = np.empty((p, p))
    y = np.empty(p)
    _normal_equations(A, idx, p, rhs, N, y)
    if not _cholesky(N, p, 1e-14):
        return False
    fs = np.empty(p)
    _cholesky_back(N, p, y, fs)
    g = np.empty(p)
    for a in range(p):
        ja = idx[a]
        s = -h[ja] * (fs[a] - c[ja])
        for i in range(n):
            s -= A[i, ja] * nu[i]
        g[a] = s
    w = np.empty(p)
    _cholesky_back(N, p, g, w)
    for i in range(n):
        s = nu[i]
        for a in range(p):
            s += A[i, idx[a]] * w[a]
        nu_out[i] = s
    zz = np.empty(m)
    r = np.empty(n)
    _dual_state(A, tau, h, c, lo, hi, nu_out, zz, F_out, r)
    return norm(r) <= tol


@kernel
def _degenerate_direction(
    A: np.ndarray,
    h: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    z: np.ndarray,
    M: np.ndarray,
    r: np.ndarray,
    d: np.ndarray,
) -> None:
    """Ascent direction of the dual when the free columns A_f do not span the rows of A.

    With Q an orthonormal basis of range(A_f) (Gram-Schmidt, dependent columns dropped): when
    r has a part q = r − QQᵀr outside that range, d = q (along it the dual is linear until a
    cable becomes free: the line search adds one); otherwise the Newton step within the range,
    d = Q y with (QᵀMQ) y = Qᵀr.
    """
    n, m = A.shape
    Q = np.empty((n, n))
    rank = 0
    for j in range(m):
        if rank == n:
            break
        if not lo[j] < z[j] < hi[j]:
            continue
        v = np.empty(n)
        nrm0 = 0.0
        for i in range(n):
            v[i] = A[i, j]
            nrm0 = math.hypot(nrm0, v[i])
        for _twice in range(2):
            for k in range(rank):
                s = 0.0
                for i in range(n):
                    s += Q[i, k] * v[i]
                for i in range(n):
                    v[i] -= s * Q[i, k]
        nrm = norm(v)
        if nrm > 1e-10 * nrm0 and nrm > 0.0:
            for i in range(n):
                Q[i, rank] = v[i] / nrm
            rank += 1
    qr = np.empty(n)
    for k in range(rank):
        s = 0.0
        for i in range(n):
            s += Q[i, k] * r[i]
        qr[k] = s
    for i in range(n):
        s = r[i]
        for k in range(rank):
            s -= Q[i, k] * qr[k]
        d[i] = s
    if rank == 0 or norm(d) > 1e-9 * norm(r):
        return
    # r lies in range(A_f): the Newton step there
    G = np.empty((rank, rank))
    MQ = np.empty((n, rank))
    for k in range(rank):
        for i in range(n):
            s = 0.0
            for l in range(n):
                s += M[i, l] * Q[l, k]
            MQ[i, k] = s
    for a in range(rank):
        for b in range(rank):
            s = 0.0
            for i in range(n):
                s += Q[i, a] * MQ[i, b]
            G[a, b] = s
    y = np.empty(rank)
    if not _cholesky_solve(G, rank, qr, y, 0.0):
        for i in range(n):
            d[i] = r[i]
        return
    for i in range(n):
        s = 0.0
        for k in range(rank):
            s += Q[i, k] * y[k]
        d[i] = s


@kernel
def dual_newton(
    A: np.ndarray,
    tau: np.ndarray,
    h: np.ndarray,
    c: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    nu: np.ndarray,
    tol: float,
    max_iter: int,
    F: np.ndarray,
) -> tuple[bool, int]:
    """min ½(F−c)ᵀH(F−c) s.t. A F = τ, lo ≤ F ≤ hi by semismooth Newton on the dual.

    The dual g(ν) = min over the box of ½(F−c)ᵀH(F−c) + νᵀ(A F − τ) is concave and piecewise
    quadratic, with gradient r = A F(ν) − τ and generalised Hessian −M, M = A_f H_f⁻¹ A_fᵀ over
    the free cables (lo < c − H⁻¹Aᵀν < hi). Each iteration takes the Newton direction
    d = M⁻¹r (when the free cables do not span the rows of A: see
    :func:`_degenerate_direction`, and first :func:`_complete`, the exact answer of a free set
    of fewer than n cables) and the exact maximiser of g along it (:func:`_line_search`).
    When the full step is the maximiser (no cable changes side before it), ν is set to M⁻¹b of
    the free set, computed directly (not as ν + d), so the answer depends only on the final
    free set, not on the warm start. ``nu`` is the start (n,) and is overwritten with the
    final multipliers; ``F`` receives the tensions (within the bounds, optimal for the torque
    A F they give).

    Returns:
        (converged, iterations): converged when ‖A F − τ‖ ≤ ``tol`` (or ≤ STALL_ACCEPT·tol when
        rounding stops the ascent). An infeasible τ does not converge: the iteration stops when
        the dual is found unbounded or the residual stalls.
    """
    n, m = A.shape
    z = np.empty(m)
    r = np.empty(n)
    zn = np.empty(m)
    Fn = np.empty(m)
    rn_vec = np.empty(n)
    nu_full = np.empty(n)
    d = np.empty(n)
    b = np.empty(n)
    M = np.empty((n, n))
    K = np.empty((n, n))
    _dual_state(A, tau, h, c, lo, hi, nu, z, F, r)
    rn = norm(r)
    full_last = False
    best = rn
    stall = 0
    for it in range(max_iter):
        if rn <= tol:
            if not full_last:  # polish: ν from the final free set alone
                free = _newton_system(A, tau, h, c, lo, hi, z, F, M, b)
                if free >= n:
                    for i in range(n):
                        for k in range(n):
                            K[i, k] = M[i, k]
                    if _cholesky_solve(K, n, b, nu_full, 1e-13):
                        _dual_state(A, tau, h, c, lo, hi, nu_full, zn, Fn, rn_vec)
                        if norm(rn_vec) <= tol:
                            for i in range(n):
                                nu[i] = nu_full[i]
                            for j in range(m):
                                F[j] = Fn[j]
            return True, it
        if rn < 0.999 * best:
            best = rn
            stall = 0
        else:
            stall += 1
            if stall >= 8:
                return rn <= STALL_ACCEPT * tol, it
        free = _newton_system(A, tau, h, c, lo, hi, z, F, M, b)
        for i in range(n):
            for k in range(n):
                K[i, k] = M[i, k]
        full = free >= n and _cholesky_solve(K, n, b, nu_full, 1e-13)
        if not full and _complete(A, tau, h, c, lo, hi, nu, z, F, tol, nu_full, Fn):
            for i in range(n):
                nu[i] = nu_full[i]
            for j in range(m):
                F[j] = Fn[j]
            return True, it + 1
        if full:
            for i in range(n):
                d[i] = nu_full[i] - nu[i]
        else:
            _degenerate_direction(A, h, lo, hi, z, M, r, d)
        ok = True
        for i in range(n):
            if not math.isfinite(d[i]):
                ok = False
        if not ok:
            return False, it
        if full:  # the common case: no cable changes side, the full step is the maximiser
            _dual_state(A, tau, h, c, lo, hi, nu_full, zn, Fn, rn_vec)
            same = True
            for j in range(m):  # the same side of each bound at both ends: along the segment
                if (z[j] <= lo[j]) != (zn[j] <= lo[j]) or (z[j] >= hi[j]) != (zn[j] >= hi[j]):
                    same = False
                    break
            if same:
                for i in range(n):
                    nu[i] = nu_full[i]
                    r[i] = rn_vec[i]
                for j in range(m):
                    z[j] = zn[j]
                    F[j] = Fn[j]
                full_last = True
                rn = norm(r)
                continue
        slope = 0.0
        for i in range(n):
            slope += r[i] * d[i]
        t = _line_search(A, tau, h, lo, hi, z, d, slope)
        if t == math.inf:
            return False, it  # the dual is unbounded along d: τ is infeasible
        if not t > 0.0:  # no ascent left: rounding has the last word
            return rn <= STALL_ACCEPT * tol, it
        if full and t >= 1.0:
            # no cable changed side before the full step: ν = M⁻¹b of this free set
            for i in range(n):
                nu[i] = nu_full[i]
            full_last = True
        else:
            for i in range(n):
                nu[i] = nu[i] + t * d[i]
            full_last = False
        _dual_state(A, tau, h, c, lo, hi, nu, z, F, r)
        rn = norm(r)
    return rn <= tol, max_iter


# --- least wrench error: bounded least squares by a primal active-set method --------------------


@kernel
def least_wrench_error(
    A: np.ndarray, tau: np.ndarray, lo: np.ndarray, hi: np.ndarray, F: np.ndarray
) -> int:
    """argmin ‖A F − τ‖₂ s.t. lo ≤ F ≤ hi into ``F`` (m,) [N]; returns the iterations.

    A primal active-set method for bounded least squares (in the manner of Lawson-Hanson and
    Stark-Parker's BVLS): every cable starts at its lower bound; the bound cable whose
    gradient most improves the fit is freed, the fit over the free cables is solved exactly
    (normal equations, Cholesky), and a step that would leave the box stops at the first bound
    met, which fixes that cable. The free columns are kept linearly independent (a cable whose
    column depends on them is not freed), so each fit is unique. It ends when no bound cable
    can improve the fit (the KKT conditions of the box-constrained least squares).
    """
    n, m = A.shape
    state = np.empty(m, dtype=np.int64)  # −1 at lo, +1 at hi, 0 free
    rejected = np.zeros(m, dtype=np.bool_)
    free = np.empty(n, dtype=np.int64)
    r = np.empty(n)
    w = np.empty(m)
    rhs = np.empty(n)
    N = np.empty((n, n))
    y = np.empty(n)
    zf = np.empty(n)
    amax = 0.0
    for j in range(m):
        F[j] = lo[j]
        state[j] = -1
        for i in range(n):
            amax = max(amax, abs(A[i, j]))
    p = 0
    iterations = 0
    for _outer in range(4 * m + 10):
        for i in range(n):
            s = tau[i]
            for j in range(m):
                s -= A[i, j] * F[j]
            r[i] = s
        rmax = 0.0
        for i in range(n):
            rmax = max(rmax, abs(r[i]))
        if rmax == 0.0 or p >= n:
            break
        tolw = 1e-12 * amax * rmax * m
        best = -1
        bw = tolw
        for j in range(m):
            if state[j] == 0 or rejected[j] or not lo[j] < hi[j]:
                continue
            s = 0.0
            for i in range(n):
                s += A[i, j] * r[i]
            w[j] = s
            if state[j] == -1 and s > bw:
                best, bw = j, s
            elif state[j] == 1 and -s > bw:
                best, bw = j, -s
        if best < 0:
            break
        iterations += 1
        old = state[best]
        state[best] = 0
        free[p] = best
        p += 1
        just_added = True
        for _inner in range(m + 2):
            # the fit over the free cables: min ‖A_f x − (τ − A_b F_b)‖
            for i in range(n):
                s = tau[i]
                for j in range(m):
                    if state[j] != 0:
                        s -= A[i, j] * F[j]
                rhs[i] = s
            _normal_equations(A, free, p, rhs, N, y)
            solved = _cholesky_solve(N, p, y, zf, 1e-14)
            wrong_side = False
            if solved and just_added:
                zb = zf[p - 1]
                if (old == -1 and zb <= lo[best]) or (old == 1 and zb >= hi[best]):
                    wrong_side = True
            if not solved or (just_added and wrong_side):
                if just_added:  # a dependent column or a useless one: put it back
                    p -= 1
                    state[best] = old
                    rejected[best] = True
                break
            inside = True
            for a in range(p):
                ja = free[a]
                if zf[a] < lo[ja] or zf[a] > hi[ja]:
                    inside = False
            if inside:
                for a in range(p):
                    F[free[a]] = zf[a]
                for j in range(m):
                    rejected[j] = False
                break
            alpha = 1.0
            for a in range(p):
                ja = free[a]
                dz = zf[a] - F[ja]
                if zf[a] < lo[ja] and dz < 0.0:
                    alpha = min(alpha, (lo[ja] - F[ja]) / dz)
                elif zf[a] > hi[ja] and dz > 0.0:
                    alpha = min(alpha, (hi[ja] - F[ja]) / dz)
            alpha = max(alpha, 0.0)
            q = 0
            for a in range(p):
                ja = free[a]
                v = F[ja] + alpha * (zf[a] - F[ja])
                # a cable that meets its bound to rounding (relative to the bounds' size) is
                # fixed there
                span = abs(lo[ja]) + (abs(hi[ja]) if math.isfinite(hi[ja]) else 0.0)
                if v <= lo[ja] or (zf[a] < lo[ja] and v - lo[ja] <= 1e-14 * span):
                    F[ja] = lo[ja]
                    state[ja] = -1
                elif v >= hi[ja] or (zf[a] > hi[ja] and hi[ja] - v <= 1e-14 * span):
                    F[ja] = hi[ja]
                    state[ja] = 1
                else:
                    F[ja] = v
                    free[q] = ja
                    q += 1
            p = q
            just_added = False
            if p == 0:
                break
    return iterations


# --- the exact method, into a record row -------------------------------------------------------


@kernel
def cold_start(
    A: np.ndarray, tau: np.ndarray, h: np.ndarray, c: np.ndarray, nu: np.ndarray
) -> None:
    """ν of the problem without bounds, ν = (A H⁻¹Aᵀ)⁻¹(A c − τ) (every cable free), into
    ``nu``: the cold start of :func:`dual_newton` (zeros when A is rank-deficient)."""
    n, m = A.shape
    M = np.empty((n, n))
    b = np.empty(n)
    z = np.full(m, 0.5)
    lo = np.zeros(m)
    hi = np.ones(m)
    _newton_system(A, tau, h, c, lo, hi, z, c, M, b)
    if not _cholesky_solve(M, n, b, nu, 1e-15):
        for i in range(n):
            nu[i] = 0.0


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
def _exact_unscaled(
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
    unit: float,
) -> int:
    """:func:`exact_into` on a problem in range; ``unit`` is 1 N·m in its units (the absolute
    part of the tolerances, 2^−(ea+ef) for a rescaled problem)."""
    n, m = A.shape
    F = np.empty(m)
    tau_n = norm(tau)
    tol = NEWTON_TOL * (unit + tau_n)
    feas_tol = FEASIBILITY_TOL * (unit + tau_n)
    iterations = 0
    method = M_DUAL_NEWTON
    converged = False
    if not _quick_infeasible(A, tau, lo, hi, feas_tol):
        if warm:
            converged, it = dual_newton(A, tau, h, c, lo, hi, nu, tol, 100, F)
            iterations += it
        if not converged:  # a warm start must not decide feasibility: start again, cold
            cold_start(A, tau, h, c, nu)
            converged, it = dual_newton(A, tau, h, c, lo, hi, nu, tol, 100, F)
            iterations += it
    feasible = converged
    if not converged:
        Fl = np.empty(m)
        iterations += least_wrench_error(A, tau, lo, hi, Fl)
        reached = np.empty(n)
        for i in range(n):
            s = A[i, 0] * Fl[0]
            for j in range(1, m):
                s += A[i, j] * Fl[j]
            reached[i] = s
        err = residual_norm(A, tau, Fl)
        feasible = err <= feas_tol
        # the minimum-norm tensions among the minimisers: the QP for the torque they reach
        cold_start(A, reached, h, c, nu)
        tol2 = NEWTON_TOL * (unit + norm(reached))
        ok2, it2 = dual_newton(A, reached, h, c, lo, hi, nu, tol2, 100, F)
        iterations += it2
        if ok2 and residual_norm(A, tau, F) <= err + NEWTON_TOL * (unit + tau_n):
            method = M_LEAST_ERROR_QP
        else:
            method = M_LEAST_ERROR
            for j in range(m):
                F[j] = Fl[j]
            for i in range(n):
                nu[i] = 0.0
    for j in range(m):
        row[j] = F[j]
    slack, violation = slack_violation(F, lo, hi)
    if not feasible:
        row[m + STATUS] = INFEASIBLE
    elif method == M_LEAST_ERROR:  # gives τ, but the minimum norm was not reached: say so
        row[m + STATUS] = FALLBACK
    else:
        row[m + STATUS] = ok_code
    row[m + RESIDUAL] = residual_norm(A, tau, F)
    row[m + VIOLATION] = violation
    if m == n + 1:  # the interval of λ of the torque asked for (negative when empty)
        xi = np.empty(m)
        fp = np.empty(m)
        if null_and_particular(A, tau, xi, fp):
            lam_lo, lam_hi = interval(fp, xi, lo, hi)
            row[m + WIDTH] = lam_hi - lam_lo
        else:
            row[m + WIDTH] = math.nan
    else:
        row[m + WIDTH] = math.nan
    row[m + SLACK] = slack
    row[m + ITERATIONS] = iterations
    return method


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

    Dual Newton from ``nu`` (when ``warm``) and from 0; if it does not converge (or a row of τ
    lies outside what the bounds allow), the least-wrench-error tensions, then the minimum-norm
    tensions among the minimisers (the QP for the torque A F they reach). Status ``ok_code``
    when the tensions give τ (to FEASIBILITY_TOL·(1 + ‖τ‖)), ``infeasible`` otherwise. ``nu``
    receives the final multipliers (the next call's warm start).

    Method codes: 0 dual Newton, 1 least wrench error then the QP, 2 least wrench error alone,
    3 the tensions overflow (row not usable).
    """
    n, m = A.shape
    ea, ef = scale_exponents(A, tau, lo, hi, c)
    if ea == 0 and ef == 0:
        return _exact_unscaled(A, tau, h, c, lo, hi, nu, warm, ok_code, row, 1.0)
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
    method = _exact_unscaled(As, ts, h, cs, los, his, nu, False, ok_code, row, unit)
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
def evidence_into(
    A: np.ndarray,
    tau: np.ndarray,
    F: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    status: float,
    iterations: int,
    row: np.ndarray,
) -> None:
    """Write F and its evidence (residual, violation, interval width, slack) into ``row``."""
    _n, m = A.shape
    for j in range(m):
        row[j] = F[j]
    slack, violation = slack_violation(F, lo, hi)
    row[m + STATUS] = status
    row[m + RESIDUAL] = residual_norm(A, tau, F)
    row[m + VIOLATION] = violation
    row[m + WIDTH] = width_around(A, F, lo, hi)
    row[m + SLACK] = slack
    row[m + ITERATIONS] = iterations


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
