"""Compiled structure matrix from Pinocchio's joint placements and Jacobians (see
:class:`cdrr_pin.cables.cable_set.CableGeometry`, whose numpy code is the reference)."""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin._jit import kernel


@kernel
def structure_into(
    qmat: np.ndarray,
    placements: tuple[np.ndarray, ...],
    jac: np.ndarray,
    support: np.ndarray,
    out: np.ndarray,
) -> float:
    """A = (Jᵀ W̃) ∘ (S / L) written into ``out`` (nv, m); returns the shortest length [m].

    W̃ = Q h with h the stacked 4×4 placements (row-major), L_i = ‖W̃[:3, i]‖: the same
    quantities as ``CableGeometry._wrenches`` and ``_structure`` (numpy, BLAS), equal to
    rounding.
    When the shortest length is below ``MIN_LENGTH`` the caller raises (``out`` then holds
    meaningless values).

    Args:
        qmat: Q (6m, 16g).
        placements: The g parent joints' homogeneous placements H_j (4, 4).
        jac: Joint Jacobians J (6, nv), world frame.
        support: Support mask S (nv, m).
        out: A (nv, m) [N·m/N], overwritten.
    """
    nv, m = out.shape
    wt = np.empty((6, m))
    for r in range(6 * m):
        s = 0.0
        for gi in range(len(placements)):
            h = placements[gi]
            base = 16 * gi
            for a in range(4):
                for b in range(4):
                    s += qmat[r, base + 4 * a + b] * h[a, b]
        wt[r // m, r % m] = s
    shortest = math.inf
    for i in range(m):
        length = math.sqrt(wt[0, i] * wt[0, i] + wt[1, i] * wt[1, i] + wt[2, i] * wt[2, i])
        shortest = min(shortest, length)
        for v in range(nv):
            s = 0.0
            for r in range(6):
                s += jac[r, v] * wt[r, i]
            out[v, i] = s * (support[v, i] / length)
    return shortest
