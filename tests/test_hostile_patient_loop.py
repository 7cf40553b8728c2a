"""Hostile inputs around patients: torques that make the sampled loop unstable, and an
optimal motion asked for a patient's arm.

A patient's passive stiffness typed far too large (1e7 N m/rad for 1) makes the loop unstable at
the control period while the controller alone is stable there. The time-step check must say so:
name the joint torques and tell the user to lower them, not the controller's gains; and it must
not claim a continuous-time pole with a real part >= 0 when a positive spring and damper (which
cannot destabilise the continuous loop) only make it too fast to sample.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

import cdrr_pin
from cdrr_pin import paper
from cdrr_pin.allocation import LambdaIntervalAllocator
from cdrr_pin.cli import main
from cdrr_pin.control import make_controller
from cdrr_pin.errors import ScenarioError, UnstableTimeStep
from cdrr_pin.patient.passive import PassiveJoint
from cdrr_pin.planning import JointTrajectory, paper_hand_path, plan
from cdrr_pin.scenario.config import load_scenario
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


def _patients_scenario(tmp_path: Path, path: str) -> Path:
    """assist_as_needed.toml (two arms, four patients) with ``[trajectory] path`` replaced."""
    shipped = Path(cdrr_pin.__file__).parent / "scenario"
    for cables in shipped.glob("patient_*.cables.toml"):
        shutil.copy(cables, tmp_path / cables.name)
    text = (shipped / "assist_as_needed.toml").read_text()
    assert 'path = "cross_body_reach"' in text
    text = text.replace('path = "cross_body_reach"', f'path = "{path}"', 1)
    if path == "optimal":
        text += '\n[trajectory.optimal]\nreference = "cross_body_reach"\nintervals = 10\n'
    out = tmp_path / "aan.toml"
    out.write_text(text)
    return out


def test_an_optimal_motion_of_a_patients_arm_is_refused_when_read(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The optimiser reads a URDF; a patient's arm is scaled in code. Before, every case was
    refused with 'robot.source = 'patient arm (...)' is not a file; load the robot with
    load_robot(urdf, ...)', which a scenario's author cannot do."""
    load_scenario(_patients_scenario(tmp_path, "cross_body_reach"))  # the shipped study reads
    with pytest.raises(ScenarioError, match=r"key 'trajectory\.path': an optimal motion of a "):
        load_scenario(_patients_scenario(tmp_path, "optimal"))


def test_cdrr_pin_optimise_refuses_a_patients_scenario_by_its_key(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    pytest.importorskip("casadi")
    pytest.importorskip("adam.casadi")
    out = tmp_path / "out"
    code = main(
        ["optimise", str(_patients_scenario(tmp_path, "cross_body_reach")), "--out", str(out)]
    )
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "key 'patients': an optimal motion of a patient's arm is not supported" in err
    assert not out.exists()
