"""The unconstrained pseudo-inverse allocation F_p = A⁺τ (Eqs. 11-12).

It ignores the bounds on purpose: it is the particular solution of Eq. 10 before the null-space
term is added, and shows the negative tensions the paper warns about (a cable cannot push).
"""

from __future__ import annotations

import numpy as np

from cdrr_pin.allocation._kernels import null_and_particular
from cdrr_pin.allocation.base import Allocation, Allocator, FloatArray, Status, make_allocation


class PseudoInverseAllocator(Allocator):
    """F = A⁺τ = Aᵀ(AAᵀ)⁻¹τ (Eqs. 11-12), bounds ignored; status ``"unconstrained"``.

    The allocation still reports the bound violation and the smallest slack (``margin``,
    negative when a tension is below f_min), so ``ok`` tells whether the pseudo-inverse happens
    to be admissible.

    Args:
        f_min: Lower bounds [N] (reported against, not enforced).
        f_max: Upper bounds [N] (reported against, not enforced).
    """

    name = "pinv"

    def __init__(self, f_min: object = 0.0, f_max: object = np.inf) -> None:
        super().__init__(f_min, f_max)  # type: ignore[arg-type]

    def _solve(self, A: FloatArray, tau: FloatArray, t0: float) -> Allocation:
        F: FloatArray | None = None
        if A.shape == (3, 4):
            xi, fp = np.empty(4), np.empty(4)
            if null_and_particular(A, tau, xi, fp):
                F = fp
        if F is None:
            F = np.asarray(np.linalg.lstsq(A, tau, rcond=None)[0], dtype=np.float64)
        return make_allocation(A, tau, F, self._lo, self._hi, Status.UNCONSTRAINED, "pinv", t0)
