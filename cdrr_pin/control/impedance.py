"""`HandImpedance`: a spring-damper between the hand and its reference, gravity compensated."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from cdrr_pin._types import FloatArray
from cdrr_pin.control._params import positive_array
from cdrr_pin.control.base import Controller
from cdrr_pin.errors import ControlError

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot

#: Defaults: a soft hand spring (a 10 N push moves the hand 33 mm) with a damping ratio near
#: one for a 2 kg arm, and a weak joint spring in the redundant directions.
STIFFNESS = 300.0  # [N/m]
DAMPING = 40.0  # [N s/m]
NULL_STIFFNESS = 2.0  # [N m/rad]
NULL_DAMPING = 0.3  # [N m s/rad]
#: Damping λ of the pseudo-inverse J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ of the null-space projector [m].
PINV_DAMPING = 1e-3


class HandImpedance(Controller):
    """Impedance control in hand space, with gravity compensation.

    .. math::
        \\tau = J(q)^T \\left[K (x_d - x) + D (\\dot x_d - J(q)\\,\\dot q)\\right]
              + N(q) \\left[K_n (q_d - q) + D_n (\\dot q_d - \\dot q)\\right] + \\hat G(q)

    with x the hand position, J its translational Jacobian (world axes), x_d = x(q_d),
    ẋ_d = J(q_d) q̇_d, and N = I − J⁺J the projector on the joint motions that do not move the
    hand (J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹): a weak joint spring K_n keeps a redundant arm near its
    reference posture without acting on the hand. A constant force F held at the hand then
    moves it, at rest, by K⁻¹F: JᵀK(x_d − x) + JᵀF ∈ range(Jᵀ) and N(...) ∈ null(J) are
    orthogonal, so both vanish (exactly for λ = 0, to O(λ²/σ_min(J)²) otherwise).

    Args:
        robot: The controller's model (own Pinocchio data); its hand frame is the task point.
        stiffness: K, one value for every axis or one per world axis [N/m] (> 0).
        damping: D, likewise [N·s/m] (> 0).
        null_stiffness: K_n per joint (or one for all) [N·m/rad] (> 0: without it a redundant
            arm has a free direction and no time step is stable).
        null_damping: D_n per joint (or one for all) [N·m·s/rad] (> 0).

    Raises:
        ControlError: A gain that is not finite and positive, or of the wrong length.
    """

    name = "impedance"

    def __init__(
        self,
        robot: CableRobot,
        stiffness: ArrayLike = STIFFNESS,
        damping: ArrayLike = DAMPING,
        null_stiffness: ArrayLike = NULL_STIFFNESS,
        null_damping: ArrayLike = NULL_DAMPING,
    ) -> None:
        n = int(robot.model.nv)
        self.stiffness = positive_array("stiffness", stiffness, 3, units="N/m")
        self.damping = positive_array("damping", damping, 3, units="N·s/m")
        self.null_stiffness = positive_array("null_stiffness", null_stiffness, n, units="N·m/rad")
        self.null_damping = positive_array("null_damping", null_damping, n, units="N·m·s/rad")
        self._model, self._data = robot.model, robot.model.createData()
        if not self._model.existFrame(robot.hand_frame):
            raise ControlError(f"impedance: hand frame {robot.hand_frame!r} not in the model")
        self._hand = self._model.getFrameId(robot.hand_frame)
        self._eye = np.eye(n)

    def _hand_and_jacobian(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        """x(q) [m] and J(q) (3, n) [m/rad], world-aligned axes."""
        model, data = self._model, self._data
        jac = pin.computeFrameJacobian(model, data, q, self._hand, pin.LOCAL_WORLD_ALIGNED)[:3]
        return data.oMf[self._hand].translation.copy(), jac

    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """τ of the class docstring [N·m] (inputs not validated)."""
        x_d, jac_d = self._hand_and_jacobian(q_d)
        x, jac = self._hand_and_jacobian(q)
        force = self.stiffness * (x_d - x) + self.damping * (jac_d @ v_d - jac @ v)
        jjt = jac @ jac.T + PINV_DAMPING**2 * np.eye(3)
        pinv = np.linalg.solve(jjt, jac).T  # J⁺ (n, 3)
        posture = self.null_stiffness * (q_d - q) + self.null_damping * (v_d - v)
        null = posture - pinv @ (jac @ posture)  # (I − J⁺J) posture
        tau: FloatArray = pin.computeGeneralizedGravity(self._model, self._data, q)
        return tau + jac.T @ force + null

    def params(self) -> dict[str, object]:
        """``name``, ``stiffness`` [N/m], ``damping`` [N·s/m], ``null_stiffness`` [N·m/rad],
        ``null_damping`` [N·m·s/rad]."""
        return self._named(
            stiffness=self.stiffness,
            damping=self.damping,
            null_stiffness=self.null_stiffness,
            null_damping=self.null_damping,
        )
