"""Hostile inputs: a patient's torques that make the sampled loop unstable.

A patient's passive stiffness typed far too large (1e7 N m/rad for 1) makes the loop unstable at
the control period while the controller alone is stable there. The time-step check must say so:
name the joint torques and tell the user to lower them, not the controller's gains; and it must
not claim a continuous-time pole with a real part >= 0 when a positive spring and damper (which
cannot destabilise the continuous loop) only make it too fast to sample.
"""

from __future__ import annotations

import numpy as np
import pytest

import cdrr_pin
from cdrr_pin import paper
from cdrr_pin.allocation import LambdaIntervalAllocator
from cdrr_pin.control import make_controller
from cdrr_pin.errors import UnstableTimeStep
from cdrr_pin.patient.passive import PassiveJoint
from cdrr_pin.planning import JointTrajectory, paper_hand_path, plan
from cdrr_pin.sim import Simulation

DT = 1e-4  # [s] the paper's step: PD + gravity (kp = kd = 90) alone is stable up to 0.32 ms
KP = KD = 90.0  # [N m/rad], [N m s/rad]: make_controller("pd_gravity")'s defaults, the paper's


@pytest.fixture(scope="module")
def robot() -> cdrr_pin.CableRobot:
    return cdrr_pin.load_robot()


@pytest.fixture(scope="module")
def traj(robot: cdrr_pin.CableRobot) -> JointTrajectory:
    return plan(robot, paper_hand_path(robot, paper.PHI0), paper.PHI0, 0.02, DT)


def _sim(robot, traj, stiffness: float) -> Simulation:  # type: ignore[no-untyped-def]
    f_min, f_max = robot.tension_bounds
    spring = PassiveJoint(stiffness, 0.2, np.array(paper.PHI0))
    return Simulation(
        make_controller("pd_gravity", robot, kp=KP, kd=KD),
        LambdaIntervalAllocator(f_min, f_max),
        traj,
        robot,
        dt=DT,
        joint_torques=[spring],
    )


def test_a_stiff_patient_is_named_as_the_cause_not_the_controller(robot, traj) -> None:  # type: ignore[no-untyped-def]
    _sim(robot, traj, 1.0)  # the controller with a relaxed patient: stable, no error
    with pytest.raises(UnstableTimeStep) as info:
        _sim(robot, traj, 1e7)
    err, text = info.value, str(info.value)
    assert "lower the controller's gains" not in text
    assert "lower the joint torques' stiffness or damping" in text and "PassiveJoint" in text
    assert "PassiveJoint(stiffness=[10000000.0" in err.joint_torques
    # by hand: a stiff mode x'' = -(K/m) x - (c/m) x' with the force held over h is stable for
    # (K/m) h^2 / 2 < (c/m) h (the one-step map's determinant below 1): h < 2 c / K, whatever m
    assert err.dt_max == pytest.approx(2.0 * (KD + 0.2) / 1e7, rel=1e-3)


def test_too_fast_to_sample_is_not_called_a_continuous_time_instability(robot, traj) -> None:  # type: ignore[no-untyped-def]
    """Independent reference: PD + gravity cancels gravity, so about a still pose the loop is
    M δq̈ = −(K_P + K) δq − (K_D + B) δq̇, whose eigenvalues (computed here from M alone) have
    negative real parts for any K, B ≥ 0."""
    q = np.array(paper.PHI0)
    m_inv = np.linalg.inv(robot.mass_matrix(q))
    n = q.size
    k, b = (KP + 1e13) * np.eye(n), (KD + 0.2) * np.eye(n)
    closed = np.block([[np.zeros((n, n)), np.eye(n)], [-m_inv @ k, -m_inv @ b]])
    assert np.linalg.eigvals(closed).real.max() < 0.0
    with pytest.raises(UnstableTimeStep) as info:
        _sim(robot, traj, 1e13)  # h < 2 c / K = 1.8e-11 s: below 1e-9 s
    err, text = info.value, str(info.value)
    assert "a pole with a real part >= 0" not in text
    assert "the continuous-time loop is stable" in text and "PassiveJoint" in text
    assert err.continuous_abscissa is not None and err.continuous_abscissa < 0.0
