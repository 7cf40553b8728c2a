"""The time-step check: linearised sample-and-hold stability of the closed loop.

(The elastic plant's own modes, which its plant step must resolve, are checked by
:mod:`cdrr_pin.sim.elastic_modes`.)

The loop holds the commanded torque over each step of length dt (see :mod:`cdrr_pin.sim.loop`).
Around a sample of the reference (q_d, q̇_d, q̈_d) the closed loop is linearised as it is:

- the plant, q̈ = f(q, q̇, τ) = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)) (Eq. 31), by Pinocchio's analytic
  ABA derivatives: ẋ = A x + B τ with x = (δq, δq̇),

  .. math::
      A = \\begin{bmatrix} 0 & I \\\\ \\partial f/\\partial q & \\partial f/\\partial \\dot q
      \\end{bmatrix}, \\qquad B = \\begin{bmatrix} 0 \\\\ M^{-1} \\end{bmatrix};

  ∂f/∂q holds the plant's own gravity stiffness −M⁻¹ ∂G/∂q, which a controller's gravity term
  cancels (so a PD + gravity or Lyapunov controller with a small K_P is stable, not "unstable
  at every step");
- the controller, by central finite differences of its torque: δτ = −K δq − D δq̇ with
  stiffness K = −∂τ/∂q and damping D = −∂τ/∂q̇.

With τ held over the step, the exact zero-order-hold discretisation is
Φ = e^{A dt}, Γ = ∫₀^dt e^{A s} ds B (one matrix exponential of [[A, B], [0, 0]] dt), and the
sampled closed loop x_{k+1} = (Φ − Γ [K D]) x_k is stable when its spectral radius ρ < 1.
The continuous-time closed loop A − B [K D] is the limit dt → 0: when one of its eigenvalues
has a real part ≥ 0, no step is stable and the gains, not the step, are at fault.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from scipy.linalg import expm

from cdrr_pin._moved import moved_getattr
from cdrr_pin._types import FloatArray

if TYPE_CHECKING:
    from cdrr_pin.control import Controller
    from cdrr_pin.model.robot import CableRobot
    from cdrr_pin.sim.joint_torque import JointTorque
    from cdrr_pin.sim.reference import Trajectory

DT_SEARCH_MAX = 1.0
"""Upper end of the search for the largest stable step [s] (a loop stable at 1 s reports 1 s)."""
#: [s] A "stable" step shorter than this is a rounding artefact, not a step: with the loop
#: unstable in continuous time, ρ(dt) = 1 + O(dt) rounds below 1 for dt near 1e-17 s (seen on
#: one BLAS and not another), and the bisection would report that as the largest stable step.
DT_RESOLUTION = 1e-9


@dataclass(frozen=True)
class StabilityCheck:
    """Linearised sample-and-hold stability of the closed loop at one time step.

    See the module docstring for the linearisation (plant and controller) and the
    discretisation.

    Attributes:
        dt: The step checked [s].
        spectral_radius: ρ of the sampled closed loop at ``dt`` (worst of the probed times).
        dt_max: Largest stable step found by bisection [s] (worst of the probed times); 0 when
            no step is stable (see ``continuous_abscissa``).
        fast_eigenvalue: Largest eigenvalue modulus of M⁻¹D [1/s] (what limits the step).
        continuous_abscissa: Largest real part of the eigenvalues of the continuous-time
            closed loop [1/s]; ≥ 0 means unstable for every step.
    """

    dt: float
    spectral_radius: float
    dt_max: float
    fast_eigenvalue: float
    continuous_abscissa: float = -math.inf

    @property
    def stable(self) -> bool:
        """True when the sampled closed loop is stable at ``dt`` (ρ < 1)."""
        return self.spectral_radius < 1.0


@dataclass(frozen=True)
class _Linearisation:
    a: FloatArray  # (2n, 2n) plant, state (δq, δq̇)
    b: FloatArray  # (2n, n) plant, input τ
    gain: FloatArray  # (n, 2n) controller, δτ = −gain x
    m_inv: FloatArray  # (n, n)

    def spectral_radius(self, dt: float) -> float:
        n2, n = self.b.shape
        aug = np.zeros((n2 + n, n2 + n))
        aug[:n2, :n2] = self.a * dt
        aug[:n2, n2:] = self.b * dt
        e = expm(aug)
        closed = e[:n2, :n2] - e[:n2, n2:] @ self.gain
        return float(np.abs(np.linalg.eigvals(closed)).max())

    def continuous_abscissa(self) -> float:
        return float(np.linalg.eigvals(self.a - self.b @ self.gain).real.max())


def _linearise(
    controller: Controller,
    robot: CableRobot,
    t: float,
    q_d: FloatArray,
    v_d: FloatArray,
    a_d: FloatArray,
    joint_torques: tuple[JointTorque, ...] = (),
) -> _Linearisation:
    """The closed loop linearised at the reference sample (q_d, q̇_d, q̈_d) at time t; the
    joint torques' own stiffness and damping (the patient's) add to the controller's."""
    n = q_d.size
    h = 1e-7
    q, v = q_d.copy(), v_d.copy()
    stiff = np.zeros((n, n))
    damp = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h
        stiff[:, j] = -(
            controller.torque(t, q + e, v, q_d, v_d, a_d)
            - controller.torque(t, q - e, v, q_d, v_d, a_d)
        ) / (2 * h)
        damp[:, j] = -(
            controller.torque(t, q, v + e, q_d, v_d, a_d)
            - controller.torque(t, q, v - e, q_d, v_d, a_d)
        ) / (2 * h)
        for jt in joint_torques:  # held with the controller's torque: in the same loop gain
            stiff[:, j] -= (jt.torque(t, q + e, v) - jt.torque(t, q - e, v)) / (2 * h)
            damp[:, j] -= (jt.torque(t, q, v + e) - jt.torque(t, q, v - e)) / (2 * h)
    tau = np.asarray(controller.torque(t, q, v, q_d, v_d, a_d), dtype=np.float64)
    model = robot.model
    data = model.createData()
    ddq_dq, ddq_dv, _ = pin.computeABADerivatives(model, data, q, v, tau)
    m_inv: FloatArray = np.asarray(np.linalg.inv(robot.mass_matrix(q)), dtype=np.float64)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = ddq_dq
    a[n:, n:] = ddq_dv
    b = np.vstack([np.zeros((n, n)), m_inv])
    return _Linearisation(a, b, np.hstack([stiff, damp]), m_inv)


def _largest_stable_step(lin: _Linearisation) -> float:
    """Bisection on ρ(dt) < 1 over (0, DT_SEARCH_MAX] [s]; 0 if no step of at least
    :data:`DT_RESOLUTION` is stable."""
    if lin.spectral_radius(DT_SEARCH_MAX) < 1.0:
        return DT_SEARCH_MAX
    lo, hi = 0.0, DT_SEARCH_MAX
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if lin.spectral_radius(mid) < 1.0:
            lo = mid
        else:
            hi = mid
    return lo if lo >= DT_RESOLUTION else 0.0


def check_time_step(
    controller: Controller,
    robot: CableRobot,
    trajectory: Trajectory,
    dt: float,
    joint_torques: tuple[JointTorque, ...] = (),
) -> StabilityCheck:
    """Linearised stability of the sampled closed loop (see :class:`StabilityCheck`).

    Probes the closed loop at the first and the last sample of the reference (the
    controller's gains may change over time, e.g. a shrinking boundary layer) and at the
    sample where the reference is fastest (‖q̇_d‖ + ‖q̈_d‖: gains that depend on the state,
    e.g. the compensation's bound δᵀθ, and the plant's velocity terms), in time order, then
    resets the controller.

    Args:
        controller: The controller (its own model; linearised by finite differences).
        robot: The plant (linearised by Pinocchio's ABA derivatives).
        trajectory: The reference.
        dt: The step to check [s].
        joint_torques: Torques added to the plant (the patient's), linearised by finite
            differences too (a delayed one has no instantaneous gain); reset afterwards.
    """
    worst = 0.0
    dt_max = math.inf
    fast = 0.0
    abscissa = -math.inf
    speed = np.linalg.norm(trajectory.v, axis=1) + np.linalg.norm(trajectory.a, axis=1)
    probes = sorted({0, int(np.argmax(speed)), len(trajectory.t) - 1})
    try:
        for k in probes:
            t = float(trajectory.t[k])
            q_d, v_d, a_d = trajectory.q[k], trajectory.v[k], trajectory.a[k]
            lin = _linearise(controller, robot, t, q_d, v_d, a_d, joint_torques)
            damp = lin.gain[:, q_d.size :]
            fast = max(fast, float(np.abs(np.linalg.eigvals(lin.m_inv @ damp)).max()))
            worst = max(worst, lin.spectral_radius(dt))
            abscissa = max(abscissa, lin.continuous_abscissa())
            dt_max = min(dt_max, _largest_stable_step(lin))
    finally:
        controller.reset()
        for jt in joint_torques:
            jt.reset()
    return StabilityCheck(dt, worst, dt_max, fast, abscissa)


__getattr__ = moved_getattr(__name__)
