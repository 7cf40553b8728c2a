"""The feasible polygon of two redundant cables (Gouttefarde et al., T-RO 2015).

Reference: M. Gouttefarde, J. Lamaury, C. Reichert, T. Bruckmann, "A versatile tension
distribution algorithm for n-DOF parallel robots driven by n+2 cables", IEEE Transactions on
Robotics 31(6), 2015, pp. 1444-1457.

With m = n + 2 cables and A of full rank, every solution of A F = τ is

.. math::

    F = F_p + N \\lambda, \\qquad F_p = A^+ \\tau, \\quad N \\in \\mathbb{R}^{m \\times 2},
    \\; N^T N = I, \\; A N = 0,

and the bounds f_min ≤ F ≤ f_max cut the plane of λ into a convex polygon: the intersection of
m strips lo_i − F_p,i ≤ N_i λ ≤ hi_i − F_p,i. The paper walks around its boundary from vertex
to vertex; here the same polygon is obtained by clipping a square that contains it by the 2m
half-planes one after the other (Sutherland-Hodgman), which is simpler to make robust and
gives the same vertices. The tensions are then

- ``"centroid"``: the polygon's centre of area (the paper's choice for continuous tensions:
  the centroid moves continuously while the polygon does, it stays as far from the edges as
  the shape allows);
- ``"min_norm"``: the point of the polygon closest to λ = 0, i.e. the minimum-norm admissible
  tensions (‖F‖² = ‖F_p‖² + ‖λ‖² since F_p ⊥ N): λ = 0 when F_p is admissible, else a point
  on an edge or a vertex. This is the exact optimum of the minimum-norm QP.

An empty polygon means no admissible tensions exist (status ``"infeasible"``). A rank-deficient
A whose null space is not two-dimensional is outside the method: it reports ``"infeasible"``
(the method cannot decide), with the clipped pseudo-inverse tensions.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.allocation.box import TensionBox
from cdrr_pin.allocation.pott import MidRangeAllocator, clip_and_judge
from cdrr_pin.allocation.result import Allocation
from cdrr_pin.errors import InvalidArgument, UnsupportedRedundancy

OBJECTIVES = ("centroid", "min_norm")
"""The two ways to pick tensions from the polygon."""

RANK_TOL = 1e-10
"""Singular values below this times the largest are taken as zero (rank of A)."""

CLIP_TOL = 1e-12
"""[N] a polygon vertex this far outside a half-plane is taken as on its boundary."""


def null_space_frame(A: FloatArray, tau: FloatArray) -> tuple[FloatArray, FloatArray, int]:
    """F_p = A⁺τ [N], an orthonormal basis N of the null space of A (m, m − rank), and the rank.

    From one SVD of A; the rank counts singular values above ``RANK_TOL`` times the largest.
    """
    U, sv, Vt = np.linalg.svd(A)
    rank = int((sv > RANK_TOL * (sv[0] if sv.size else 0.0)).sum()) if sv.size else 0
    Fp = Vt[:rank].T @ ((U[:, :rank].T @ tau) / sv[:rank])
    return Fp, Vt[rank:].T.copy(), rank


def clip_polygon(P: FloatArray, g: FloatArray, b: float) -> FloatArray:
    """The part of the convex polygon P (k, 2), vertices in order, with g·λ ≤ b (Sutherland-
    Hodgman, one half-plane). Returns the clipped vertices (possibly none), in the same order."""
    k = P.shape[0]
    if k == 0:
        return P
    s = P @ g - b
    inside = s <= CLIP_TOL
    if inside.all():
        return P
    if not inside.any():
        return P[:0]
    out: list[FloatArray] = []
    for i in range(k):
        j = (i + 1) % k
        if inside[i]:
            out.append(P[i])
        if inside[i] != inside[j]:
            t = s[i] / (s[i] - s[j])
            out.append(P[i] + t * (P[j] - P[i]))
    return np.array(out).reshape(-1, 2)


def feasible_polygon(Fp: FloatArray, N: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """Vertices (k, 2), counter-clockwise, of {λ : lo ≤ F_p + N λ ≤ hi}; empty (0, 2) if none.

    Args:
        Fp: Particular solution (m,) [N].
        N: Orthonormal null-space basis (m, 2).
        lo: Lower bounds (m,) [N], finite.
        hi: Upper bounds (m,) [N], finite.
    """
    # any admissible λ has ‖λ‖ = ‖N λ‖ = ‖F − F_p‖ ≤ R: a square of half-side R contains them
    R = float(np.linalg.norm(np.maximum(np.abs(lo - Fp), np.abs(hi - Fp)))) + 1.0
    P = np.array([[-R, -R], [R, -R], [R, R], [-R, R]])
    for i in range(N.shape[0]):
        P = clip_polygon(P, N[i], hi[i] - Fp[i])
        P = clip_polygon(P, -N[i], Fp[i] - lo[i])
        if P.shape[0] == 0:
            break
    return P


def polygon_centroid(P: FloatArray) -> FloatArray:
    """Centre of area of the convex polygon P (k, 2); the vertex mean if its area is ~0."""
    x, y = P[:, 0], P[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cross = x * yn - xn * y
    area2 = float(cross.sum())
    scale = float(np.abs(P).max()) ** 2 if P.size else 0.0
    if abs(area2) <= 1e-14 * max(scale, 1e-300):
        return P.mean(axis=0)
    cx = float(((x + xn) * cross).sum()) / (3.0 * area2)
    cy = float(((y + yn) * cross).sum()) / (3.0 * area2)
    return np.array([cx, cy])


def closest_point(P: FloatArray, target: FloatArray) -> FloatArray:
    """Point of the convex polygon P (k, 2) closest to ``target`` (2,): the target itself when
    inside, else the nearest point of the nearest edge (a vertex or an edge point)."""
    k = P.shape[0]
    if k == 1:
        return P[0].copy()
    Q = np.roll(P, -1, axis=0)
    E = Q - P
    # inside a counter-clockwise polygon: left of (or on) every edge
    cross = E[:, 0] * (target[1] - P[:, 1]) - E[:, 1] * (target[0] - P[:, 0])
    if k >= 3 and (cross >= 0.0).all():
        return target.copy()
    len2 = (E * E).sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(len2 > 0, ((target - P) * E).sum(axis=1) / len2, 0.0)
    t = np.clip(t, 0.0, 1.0)
    C = P + t[:, None] * E
    d2 = ((C - target) ** 2).sum(axis=1)
    return C[int(np.argmin(d2))].copy()


class FeasiblePolygonAllocator(MidRangeAllocator):
    """Two redundant cables: the feasible polygon in the null space, its centroid or its
    minimum-norm point.

    Reference: M. Gouttefarde, J. Lamaury, C. Reichert, T. Bruckmann, "A versatile tension
    distribution algorithm for n-DOF parallel robots driven by n+2 cables", IEEE T-RO 31(6),
    2015, pp. 1444-1457.

    The polygon is exact (no iteration): an empty polygon is a proof that no admissible
    tensions exist, so ``"infeasible"`` here is a statement about the problem, not the method,
    whenever A has full rank. ``iterations`` is the number of polygon vertices.

    Continuity (as the paper states): the centroid is continuous along a smooth motion while
    the polygon stays non-empty; the minimum-norm point is the exact QP optimum and is
    continuous too, but it rides on the polygon's boundary (a cable at its bound) and its
    derivative jumps when the active edge changes.

    Args:
        f_min: Lower tension bounds [N], scalar or per cable.
        f_max: Upper tension bounds [N], scalar or per cable; finite (the polygon must be
            bounded for its centroid to exist).
        objective: ``"centroid"`` (default) or ``"min_norm"``.
        strict: Raise :class:`~cdrr_pin.errors.InfeasibleTorque` when no tensions are found.

    Raises:
        InvalidArgument: Bad bounds, an infinite f_max or an unknown objective.
        UnsupportedRedundancy: (at solve) A does not have m = n + 2 columns.
    """

    name = "polygon"

    def __init__(
        self,
        f_min: ArrayLike | TensionBox,
        f_max: ArrayLike | None = None,
        *,
        objective: str = "centroid",
        strict: bool = False,
    ) -> None:
        super().__init__(f_min, f_max, strict=strict)
        if objective not in OBJECTIVES:
            raise InvalidArgument(
                f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}"
            )
        self.objective = objective
        self.name = f"polygon:{objective}"

    def _options(self) -> dict[str, object]:
        return {"objective": self.objective}

    def _solve(self, A: FloatArray, tau: FloatArray, t0: float) -> Allocation:
        n, m = A.shape
        if m != n + 2:
            raise UnsupportedRedundancy(
                f"the feasible-polygon method needs exactly two redundant cables (m = n + 2), "
                f"got A of shape {A.shape} (m − n = {m - n}); use an exact allocator "
                "(e.g. OsqpAllocator) or DykstraAllocator for other redundancies"
            )
        lo, hi = self._box()
        Fp, N, rank = null_space_frame(A, tau)
        with np.errstate(over="ignore"):  # |F_p|² beyond float range is what this detects
            huge = not math.isfinite(float(Fp @ Fp))
        if rank != n or huge:
            return clip_and_judge(A, tau, Fp, lo, hi, self.name, t0, 0, failed=True)
        P = feasible_polygon(Fp, N, lo, hi)
        if P.shape[0] == 0:
            return clip_and_judge(A, tau, Fp, lo, hi, self.name, t0, 0, failed=True)
        lam = polygon_centroid(P) if self.objective == "centroid" else closest_point(P, np.zeros(2))
        return clip_and_judge(A, tau, Fp + N @ lam, lo, hi, self.name, t0, P.shape[0])
