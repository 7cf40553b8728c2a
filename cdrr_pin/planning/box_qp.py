"""An exact solver for small strictly convex QPs with box constraints (one planning step).

.. math:: \\min_x\\ \\tfrac12 x^T H x - g^T x \\quad \\text{s.t.}\\quad lo \\le x \\le hi

with H symmetric positive definite. This is the primal active-set method of Nocedal & Wright
(2006), Algorithm 16.3, specialised to bounds: each iteration fixes the variables of the working
set at their bound and solves the free ones exactly, so the answer is exact to round-off (no
ADMM tolerance) and it terminates in a finite number of iterations. It is meant for the
n ≤ ~10 joints of an arm, where it costs a few small linear solves.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from cdrr_pin._types import FloatArray


def solve_box_qp(
    h: FloatArray, g: FloatArray, lo: FloatArray, hi: FloatArray, max_iter: int = 50
) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Minimise ½ xᵀHx − gᵀx subject to lo ≤ x ≤ hi.

    Args:
        h: Symmetric positive-definite matrix H (n×n).
        g: Linear term g (n,).
        lo: Lower bounds (n,), with lo ≤ 0 ≤ hi so that x = 0 is feasible (a planning step
            from inside the guarded range always satisfies this).
        hi: Upper bounds (n,).
        max_iter: Iteration cap (the method needs at most a few times n).

    Returns:
        The minimiser x (n,) and the mask of bounds active at the solution.
    """
    n = g.shape[0]
    x: FloatArray = np.asarray(np.linalg.solve(h, g), dtype=np.float64)
    if np.all(x >= lo) and np.all(x <= hi):
        return x, np.zeros(n, dtype=bool)
    x = np.asarray(np.clip(np.zeros(n), lo, hi), dtype=np.float64)  # feasible start
    active: NDArray[np.bool_] = np.zeros(n, dtype=bool)
    for _ in range(max_iter):
        free = ~active
        target = x.copy()
        if free.any():
            rhs = g[free] - h[np.ix_(free, active)] @ x[active]
            target[free] = np.linalg.solve(h[np.ix_(free, free)], rhs)
        step = target - x
        # Longest feasible fraction of the step along the free variables (ratio test).
        alpha, block = 1.0, -1
        for i in np.flatnonzero(free):
            if step[i] > 0.0 and x[i] + step[i] > hi[i]:
                a = (hi[i] - x[i]) / step[i]
            elif step[i] < 0.0 and x[i] + step[i] < lo[i]:
                a = (lo[i] - x[i]) / step[i]
            else:
                continue
            if a < alpha:
                alpha, block = a, int(i)
        x = x + alpha * step
        if block >= 0:
            x[block] = hi[block] if step[block] > 0.0 else lo[block]
            active[block] = True
            continue
        # Full step taken: check the multipliers of the active bounds.
        grad = h @ x - g  # = λ_lo − λ_hi at a KKT point
        lam = np.where(x >= hi, -grad, grad)  # ≥ 0 for a bound that should stay active
        lam = np.where(active, lam, np.inf)
        worst = int(np.argmin(lam))
        if lam[worst] >= -1e-14 * (1.0 + float(np.abs(g).max())):
            return x, active
        active[worst] = False
    return x, active
