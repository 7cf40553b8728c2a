"""`ComputedTorqueLike`: the paper's model-free computed-torque-like control, Eqs. 40-42."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control._kernels import pd_feedback as _pd_feedback
from cdrr_pin.control._params import check_joint_count, common_size, positive_array
from cdrr_pin.control.base import Controller
from cdrr_pin.control.compensation import IndependentJointCompensation
from cdrr_pin.errors import ControlError


class ComputedTorqueLike(Controller):
    """Computed-torque-like control with the paper's nominal model M̂ = I, B̂ = 0, Ĝ = 0.

    Eq. 40, T = M̂ μ + B̂ q̇ + Ĝ, with these nominal choices is T = u, and Eq. 42 gives

    .. math:: u = -K_D \\dot e - K_P e + \\Delta\\mu

    with Δμ = 0 without compensation, or the independent-joint compensation of Eq. 56. No model
    is used: without compensation, gravity leaves a steady error of about −G/K_P (37 mrad on
    joint 2 of the paper's arm at φ0 with K_P = 90).

    Args:
        kp: K_P, a scalar or one value per joint [N·m/rad]; the paper uses 90.
        kd: K_D, a scalar or one value per joint [N·m·s/rad]; the paper uses 90.
        compensation: The independent-joint compensation, or None for Δμ = 0. The controller
            owns its state: :meth:`reset` resets it.

    Raises:
        ControlError: A gain is not finite and positive, or the per-joint lengths of the gains
            and the compensation's parameters differ.
    """

    def __init__(
        self,
        kp: ArrayLike,
        kd: ArrayLike,
        compensation: IndependentJointCompensation | None = None,
    ) -> None:
        self.kp = positive_array("kp", kp, None, units="N·m/rad")
        self.kd = positive_array("kd", kd, None, units="N·m·s/rad")
        common_size(kp=self.kp, kd=self.kd)
        if compensation is not None and not isinstance(compensation, IndependentJointCompensation):
            raise ControlError(
                "compensation must be an IndependentJointCompensation or None, got "
                f"{type(compensation).__name__}"
            )
        if compensation is not None and compensation.size is not None:
            size = common_size(kp=self.kp, kd=self.kd)
            if size is not None and size != compensation.size:
                raise ControlError(
                    f"the gains have {size} entries but the compensation's per-joint "
                    f"parameters have {compensation.size}: use one entry per joint"
                )
        self.compensation = compensation
        self._kp1 = np.atleast_1d(self.kp)  # the kernels take 1-D per-joint arrays
        self._kd1 = np.atleast_1d(self.kd)
        self._n = -1  # the number of joints the sizes were checked for

    @property
    def name(self) -> str:  # type: ignore[override]
        """``computed_torque_like`` or ``computed_torque_like_compensated``."""
        if self.compensation is None:
            return "computed_torque_like"
        return "computed_torque_like_compensated"

    def reset(self) -> None:
        """Reset the compensation's boundary layer to β(0) (nothing else has state)."""
        if self.compensation is not None:
            self.compensation.reset()

    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """u = −K_D ė − K_P e + Δμ, Eq. 42 [N·m].

        Inputs are not validated, except that the per-joint parameters must fit q's size
        (checked when the size changes).

        Raises:
            ControlError: A per-joint parameter has neither one entry nor one per joint.
        """
        if q.size != self._n:
            check_joint_count(q.size, type(self).__name__, kp=self._kp1, kd=self._kd1)
            self._n = q.size
        comp = self.compensation
        if comp is None:
            return _pd_feedback(np.zeros(q.size), self._kp1, self._kd1, q, q_d, v, v_d)
        u: FloatArray = comp.with_pd(t, self._kp1, self._kd1, q, q_d, v, v_d, a_d)
        return u

    def params(self) -> dict[str, object]:
        """``name``, ``kp`` [N·m/rad], ``kd`` [N·m·s/rad], ``compensation`` (dict or None)."""
        return self._named(
            kp=self.kp,
            kd=self.kd,
            compensation=None if self.compensation is None else self.compensation.params(),
        )
