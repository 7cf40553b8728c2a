"""The time-step check: linearised sample-and-hold stability of the closed loop."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cdrr_pin._types import FloatArray

if TYPE_CHECKING:
    from cdrr_pin.control import Controller
    from cdrr_pin.model.robot import CableRobot
    from cdrr_pin.sim.trajectory import Trajectory


@dataclass(frozen=True)
class StabilityCheck:
    """Linearised sample-and-hold stability of the closed loop at one time step.

    The controller's torque is linearised by finite differences (stiffness K = −∂τ/∂q,
    damping D = −∂τ/∂q̇) at the start (and end) of the reference, the plant is the double
    integrator M q̈ = τ held over the step (exact zero-order-hold discretisation), and the
    spectral radius of the sampled closed loop decides: ρ < 1 is stable.

    Attributes:
        dt: The step checked [s].
        spectral_radius: ρ of the sampled closed loop (worst of the probed times).
        dt_max: Largest stable step found by bisection [s].
        fast_eigenvalue: Largest eigenvalue of M⁻¹D [1/s].
    """

    dt: float
    spectral_radius: float
    dt_max: float
    fast_eigenvalue: float


def _linearise(
    controller: Controller,
    robot: CableRobot,
    t: float,
    q: FloatArray,
    v: FloatArray,
    q_d: FloatArray,
    v_d: FloatArray,
    a_d: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    n = q.size
    h = 1e-7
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
    return robot.mass_matrix(q), stiff, damp


def _spectral_radius(m_inv: FloatArray, stiff: FloatArray, damp: FloatArray, dt: float) -> float:
    n = m_inv.shape[0]
    eye = np.eye(n)
    phi = np.block([[eye, dt * eye], [np.zeros((n, n)), eye]])
    gamma = np.vstack([0.5 * dt**2 * m_inv, dt * m_inv])
    closed = phi - gamma @ np.hstack([stiff, damp])
    return float(np.abs(np.linalg.eigvals(closed)).max())


def check_time_step(
    controller: Controller, robot: CableRobot, trajectory: Trajectory, dt: float
) -> StabilityCheck:
    """Linearised stability of the sampled closed loop (see :class:`StabilityCheck`).

    Probes the controller at the first and the last sample of the reference (its gains may
    change over time, e.g. a shrinking boundary layer) and at the sample where the reference
    is fastest (‖q̇_d‖ + ‖q̈_d‖: gains that depend on the state, e.g. the compensation's
    bound δᵀθ), in time order, then resets it.
    """
    worst = 0.0
    dt_max = math.inf
    fast = 0.0
    speed = np.linalg.norm(trajectory.v, axis=1) + np.linalg.norm(trajectory.a, axis=1)
    probes = sorted({0, int(np.argmax(speed)), len(trajectory.t) - 1})
    try:
        for k in probes:
            t = float(trajectory.t[k])
            q_d, v_d, a_d = trajectory.q[k], trajectory.v[k], trajectory.a[k]
            mass, stiff, damp = _linearise(
                controller, robot, t, q_d.copy(), v_d.copy(), q_d, v_d, a_d
            )
            m_inv: FloatArray = np.asarray(np.linalg.inv(mass), dtype=np.float64)
            fast = max(fast, float(np.abs(np.linalg.eigvals(m_inv @ damp)).max()))
            worst = max(worst, _spectral_radius(m_inv, stiff, damp, dt))
            lo, hi = 0.0, 1.0
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                if _spectral_radius(m_inv, stiff, damp, mid) < 1.0:
                    lo = mid
                else:
                    hi = mid
            dt_max = min(dt_max, lo)
    finally:
        controller.reset()
    return StabilityCheck(dt, worst, dt_max, fast)
