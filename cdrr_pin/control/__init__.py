"""Joint-space controllers: state and reference in, joint torque out (Section 6 of the paper).

Every controller implements :class:`Controller`: ``torque(t, q, v, q_d, v_d, a_d)`` [N·m],
``reset()`` and ``params()``. The paper's two controllers and two standard baselines:

- :class:`LyapunovController`: Eqs. 27-30, with the controller's own model.
- :class:`ComputedTorqueLike`: Eqs. 40-42 with M̂ = I, B̂ = 0, Ĝ = 0, optionally with
  :class:`IndependentJointCompensation` (Eqs. 52, 56, 57).
- :class:`ComputedTorque`: full computed torque (gains in acceleration units).
- :class:`PDGravity`: PD + gravity compensation.

:func:`make_controller` builds one by name with the defaults of :mod:`.defaults`.
"""

from cdrr_pin.control import defaults
from cdrr_pin.control.base import Controller
from cdrr_pin.control.compensation import THETA, IndependentJointCompensation
from cdrr_pin.control.computed_torque import ComputedTorque
from cdrr_pin.control.computed_torque_like import ComputedTorqueLike
from cdrr_pin.control.factory import CONTROLLER_NAMES, CONTROLLER_PARAMETERS, make_controller
from cdrr_pin.control.lyapunov import LyapunovController
from cdrr_pin.control.pd_gravity import PDGravity

__all__ = [
    "CONTROLLER_NAMES",
    "CONTROLLER_PARAMETERS",
    "THETA",
    "ComputedTorque",
    "ComputedTorqueLike",
    "Controller",
    "IndependentJointCompensation",
    "LyapunovController",
    "PDGravity",
    "defaults",
    "make_controller",
]
