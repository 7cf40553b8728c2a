"""Compiled hyperplane-shifting kernel (see :mod:`cdrr_pin.workspace.capacity`).

One kernel for every n×m: the facet normals of W = {A F : f_min ≤ F ≤ f_max} are the
generalised cross products (signed (n−1)×(n−1) minors) of n−1 columns of A, so that
cᵀx = det([A_c | x]) for any x. The tests compare it with pycapacity (SVD normals, numpy) and
with a linear programme (scipy), both independent of this code.
"""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._jit import kernel


@kernel
def _det(mat: np.ndarray) -> float:
    """Determinant of a small square matrix by Gaussian elimination with partial pivoting
    (``mat`` is overwritten)."""
    n = mat.shape[0]
    det = 1.0
    for j in range(n):
        p = j
        big = abs(mat[j, j])
        for i in range(j + 1, n):
            if abs(mat[i, j]) > big:
                big = abs(mat[i, j])
                p = i
        if big == 0.0:
            return 0.0
        if p != j:
            for c in range(n):
                tmp = mat[j, c]
                mat[j, c] = mat[p, c]
                mat[p, c] = tmp
            det = -det
        d = mat[j, j]
        det *= d
        for i in range(j + 1, n):
            f = mat[i, j] / d
            for c in range(j + 1, n):
                mat[i, c] -= f * mat[j, c]
    return det


@kernel
def _normal(
    a: np.ndarray, cols: np.ndarray, col_norm: np.ndarray, c: np.ndarray, work: np.ndarray
) -> None:
    """c_i = (−1)^i det(Â[rows ≠ i, cols]): the normal to the n−1 columns ``cols`` of ``a``,
    from the unit columns Â = a_j/‖a_j‖ (same span; no overflow or underflow of the minors)."""
    n = a.shape[0]
    if n == 1:
        c[0] = 1.0
        return
    for i in range(n):
        r = 0
        for row in range(n):
            if row == i:
                continue
            for j in range(n - 1):
                work[r, j] = a[row, cols[j]] / col_norm[cols[j]]
            r += 1
        d = _det(work)
        c[i] = -d if i % 2 else d


@kernel
def facet_margins(
    a_stack: np.ndarray,
    f_c: np.ndarray,
    half_df: np.ndarray,
    taus: np.ndarray,
    gens: np.ndarray,
    combos: np.ndarray,
    rank_tol: float,
    out: np.ndarray,
    full_rank: np.ndarray,
    critical: np.ndarray,
    normal: np.ndarray,
) -> None:
    r"""Capacity margins of a stack by hyperplane shifting.

    For configuration k and each facet normal c (from ``combos``, n−1 column indices per row),

    .. math:: s_c = \frac{\sum_l |c^T a_l| \Delta f_l / 2 - |c^T (A f_c - \tau)|
                          - \sum_j |c^T d_j|}{\|c\|}

    (both signs ±c at once), and ``out[k]`` = min over c. A combination whose unit columns are
    dependent (‖c‖ ≤ ``rank_tol``), or holds a zero column, has no normal and is skipped.
    ``full_rank[k]`` is set when some column leaves some normal's hyperplane
    (|cᵀa_l| > ``rank_tol`` ‖c‖ ‖a_l‖), i.e. when A has rank n; otherwise ``out[k]`` is not
    the margin and the caller projects the problem on the range of A.

    Args:
        a_stack: Structure matrices A (k, n, m) [N·m/N].
        f_c: Mid-range tensions (f_min + f_max)/2 (m,) [N].
        half_df: Half-ranges (f_max − f_min)/2 (m,) [N].
        taus: Centres of the required sets (k, n) [N·m].
        gens: Generators of the required zonotopes (k or 1, n, p) [N·m] (p may be 0).
        combos: Column combinations (ncomb, n−1), int64.
        rank_tol: Relative tolerance of the rank tests.
        out: Margins (k,) [N·m], written.
        full_rank: Flags (k,), written.
        critical: Row of ``combos`` of the critical facet (k,), written (−1: none).
        normal: Unit normal of the critical facet (k, n), signed so that h(u) − uᵀτ is the
            smaller of ±u, written (zero when there is none).
    """
    k, n, m = a_stack.shape
    p = gens.shape[2]
    ncomb = combos.shape[0]
    c = np.empty(n)
    work = np.empty((max(n - 1, 1), max(n - 1, 1)))
    e = np.empty(n)
    col_norm = np.empty(m)
    proj = np.empty(m)
    for i in range(k):
        a = a_stack[i]
        g = gens[i if gens.shape[0] > 1 else 0]
        for r in range(n):
            s = 0.0
            for l in range(m):
                s += a[r, l] * f_c[l]
            e[r] = s - taus[i, r]
        for l in range(m):  # ‖a_l‖, scaled so that tiny or huge entries do not under/overflow
            big = 0.0
            for r in range(n):
                big = max(big, abs(a[r, l]))
            s = 0.0
            if big > 0.0:
                for r in range(n):
                    s += (a[r, l] / big) * (a[r, l] / big)
            col_norm[l] = big * math.sqrt(s)
        best = math.inf
        full = False
        arg = -1
        for r in range(n):
            normal[i, r] = 0.0
        for ci in range(ncomb):
            cols = combos[ci]
            zero = False
            for j in range(n - 1):
                if not col_norm[cols[j]] > 0.0:
                    zero = True
            if zero:
                continue
            _normal(a, cols, col_norm, c, work)
            cn = 0.0
            for r in range(n):
                cn += c[r] * c[r]
            cn = math.sqrt(cn)
            if not cn > rank_tol:
                continue
            support = 0.0
            for l in range(m):
                s = 0.0
                for r in range(n):
                    s += c[r] * a[r, l]
                proj[l] = s
                support += abs(s) * half_df[l]
                if abs(s) > rank_tol * cn * col_norm[l]:
                    full = True
            ce = 0.0
            for r in range(n):
                ce += c[r] * e[r]
            value = support - abs(ce)
            for j in range(p):
                s = 0.0
                for r in range(n):
                    s += c[r] * g[r, j]
                value -= abs(s)
            value /= cn
            if value < best:
                best = value
                arg = ci
                sign = -1.0 if ce > 0.0 else 1.0
                for r in range(n):
                    normal[i, r] = sign * c[r] / cn
        out[i] = best
        full_rank[i] = full
        critical[i] = arg
