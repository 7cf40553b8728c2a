"""The active-set QP, by semismooth Newton on the dual.

min ½(F − c)ᵀH(F − c) s.t. A F = τ, lo ≤ F ≤ hi.
"""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._jit import kernel
from cdrr_pin.allocation._kernels.layout import STALL_ACCEPT
from cdrr_pin.allocation._kernels.linalg import (
    _cholesky,
    _cholesky_back,
    _cholesky_solve,
    _normal_equations,
    norm,
)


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
    # the breakpoints in increasing order, in place (an insertion sort: at most 2m of them, all
    # > 0 and not NaN, so the sorted values are unique to the bit; numba's np.sort would
    # compile a quicksort, about 1.5 s of a first run)
    for k in range(1, nb):
        x = bps[k]
        i = k - 1
        while i >= 0 and bps[i] > x:
            bps[i + 1] = bps[i]
            i -= 1
        bps[i + 1] = x
    ts = bps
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
    p = np.int64(0)  # not the literal 0: numba would also compile the callees for p = 0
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
    rank = np.int64(0)  # not the literal 0: numba would also compile the callees for rank = 0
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
def active_set_qp(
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


@kernel
def cold_start(
    A: np.ndarray, tau: np.ndarray, h: np.ndarray, c: np.ndarray, nu: np.ndarray
) -> None:
    """ν of the problem without bounds, ν = (A H⁻¹Aᵀ)⁻¹(A c − τ) (every cable free), into
    ``nu``: the cold start of :func:`active_set_qp` (zeros when A is rank-deficient)."""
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
