r"""The required torque set of a configuration: what the cables must be able to give.

.. math:: R(q) = \{ G(q) + \tau_b + J(q)^T f_h :\ |\tau_{b,i}| \le \delta_i,\ |f_{h,j}| \le b_j \}

gravity G(q) [N·m] (optional), a box of joint torques ± δ [N·m] (accelerations, therapy
forces) and a box of hand forces ± b [N] in the world frame, mapped to the joints through the
hand Jacobian (a force f at the hand needs τ = Jᵀ f). R is a zonotope: centre G(q) and
generators diag(δ) and Jᵀ diag(b), which is what the capacity margin takes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import InvalidArgument


def _box(name: str, value: ArrayLike | None, size: int | None, unit: str) -> FloatArray | None:
    if value is None:
        return None
    arr = np.atleast_1d(np.asarray(value, dtype=np.float64))
    if arr.ndim != 1 or (size is not None and arr.size not in (1, size)):
        raise InvalidArgument(
            f"{name} must be {size} half-widths [{unit}] (or one for all), got shape {arr.shape}"
        )
    if not np.isfinite(arr).all() or (arr < 0).any():
        raise InvalidArgument(f"{name} must be finite half-widths >= 0 [{unit}], got {arr}")
    return arr


@dataclass(frozen=True)
class RequiredSet:
    """Gravity plus a torque box and/or a hand-force box (see the module docstring).

    Attributes:
        gravity: Include G(q) (the arm must be held).
        torque_box: Half-widths δ of the joint-torque box, one per joint or one for all [N·m].
        hand_force_box: Half-widths b of the hand-force box along world x, y, z [N].
    """

    gravity: bool = True
    torque_box: tuple[float, ...] | None = None
    hand_force_box: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        t = _box("torque_box", self.torque_box, None, "N·m")
        h = _box("hand_force_box", self.hand_force_box, 3, "N")
        object.__setattr__(self, "torque_box", None if t is None else tuple(map(float, t)))
        object.__setattr__(self, "hand_force_box", None if h is None else tuple(map(float, h)))

    def torque_half_widths(self, n: int) -> FloatArray | None:
        """δ (n,) [N·m], or None."""
        if self.torque_box is None:
            return None
        d = np.asarray(self.torque_box)
        if d.size not in (1, n):
            raise InvalidArgument(
                f"torque_box has {d.size} half-widths for an arm with {n} joints; give {n} or 1"
            )
        return np.broadcast_to(d, (n,)).copy()

    def hand_generators(self, jacobian: FloatArray) -> FloatArray | None:
        """Jᵀ diag(b) (n, 3) [N·m] from the hand Jacobian J (3×n), or None."""
        if self.hand_force_box is None:
            return None
        return np.asarray(jacobian.T * np.asarray(self.hand_force_box)[None, :])

    def describe(self) -> str:
        """One line for figures and reports."""
        parts = ["gravity"] if self.gravity else []
        if self.torque_box is not None:
            parts.append("torque box ±" + "/".join(f"{x:g}" for x in self.torque_box) + " N·m")
        if self.hand_force_box is not None:
            parts.append("hand force ±" + "/".join(f"{x:g}" for x in self.hand_force_box) + " N")
        return " + ".join(parts) if parts else "zero torque"
