"""MuJoCo export and plant: MuJoCo's own dynamics and tendons against Pinocchio and the cable model.

MuJoCo computes M (CRB), the bias forces (RNE), the tendon lengths and Jacobians (spatial
tendons through sites) and the actuator forces with its own code from the exported MJCF, so
agreement is an independent check of the export's conventions (joint order and axes, inertias,
sign of the tendon force, gear) and of the project's cable model.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import cdrr_pin
from cdrr_pin.cli import main
from cdrr_pin.errors import InvalidArgument, OutputError, UnsupportedJoint
from cdrr_pin.model.mjcf import TINY_INERTIA, export_inertia, mjcf_document

mujoco = pytest.importorskip("mujoco", reason="mujoco is not installed: pip install '.[mujoco]'")

ROBOTS = ["paper_robot", "human_arm"]
TOL = 1e-8  # the target; the exported tiny inertias change M by ~3e-11


def _compile(robot: cdrr_pin.CableRobot):  # type: ignore[no-untyped-def]
    m = mujoco.MjModel.from_xml_string(mjcf_document(robot))
    return m, mujoco.MjData(m)


def _mujoco_quantities(m, d, q, v, f):  # type: ignore[no-untyped-def]
    d.qpos[:] = q
    d.qvel[:] = v
    d.ctrl[:] = f
    mujoco.mj_forward(m, d)
    mass = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, mass)
    ten_j = np.zeros((m.ntendon, m.nv))
    mujoco.mju_sparse2dense(ten_j, d.ten_J, m.ten_J_rownnz, m.ten_J_rowadr, m.ten_J_colind)
    return mass, d.qfrc_bias.copy(), d.ten_length.copy(), ten_j, d.qfrc_actuator.copy()


def _random_states(robot, rng, count=25):  # type: ignore[no-untyped-def]
    for _ in range(count):
        q = rng.uniform(-np.pi, np.pi, robot.nq)
        v = rng.normal(0.0, 2.0, robot.nv)  # [rad/s]
        lo, hi = robot.tension_bounds
        yield q, v, rng.uniform(lo, hi)


@pytest.mark.parametrize("name", ROBOTS)
def test_mujoco_dynamics_and_tendons_equal_pinocchio_and_cables(name, request):
    robot = request.getfixturevalue(name)
    m, d = _compile(robot)
    rng = np.random.default_rng(14)
    for q, v, f in _random_states(robot, rng):
        mass, bias, lengths, ten_j, qfrc = _mujoco_quantities(m, d, q, v, f)
        a = robot.structure_matrix(q)
        np.testing.assert_allclose(mass, robot.mass_matrix(q), rtol=0, atol=TOL)
        np.testing.assert_allclose(
            bias, robot.inverse_dynamics(q, v, np.zeros(robot.nv)), rtol=0, atol=TOL
        )
        np.testing.assert_allclose(lengths, robot.cable_lengths(q), rtol=0, atol=TOL)
        np.testing.assert_allclose(-ten_j.T, a, rtol=0, atol=TOL)
        np.testing.assert_allclose(qfrc, a @ f, rtol=0, atol=TOL)


@pytest.mark.parametrize("name", ROBOTS)
def test_mujoco_equals_the_exported_inertias_to_rounding(name, request):
    # A stronger check than 1e-8: against a Pinocchio model carrying exactly the exported
    # inertias (tiny principal inertias raised), the only difference left is rounding.
    robot = request.getfixturevalue(name)
    model = robot.model.copy()
    for j in range(1, model.njoints):
        mass, com, rot = export_inertia(model.inertias[j])
        model.inertias[j] = pin.Inertia(mass, com, rot)
    data = model.createData()
    m, d = _compile(robot)
    rng = np.random.default_rng(41)
    for q, v, f in _random_states(robot, rng, 10):
        mass, bias, _, _, _ = _mujoco_quantities(m, d, q, v, f)
        ref = pin.crba(model, data, q)
        ref = np.triu(ref) + np.triu(ref, 1).T
        np.testing.assert_allclose(mass, ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(bias, pin.rnea(model, data, q, v, 0 * v), rtol=0, atol=1e-11)


@pytest.mark.parametrize("name", ROBOTS)
def test_export_names_order_bounds_and_gear(name, request):
    robot = request.getfixturevalue(name)
    m, _ = _compile(robot)
    joints = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(m.njnt)]
    assert joints == robot.joint_names
    assert list(m.jnt_qposadr) == list(range(robot.nq))
    names = list(robot.cables.names)
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_TENDON, i) for i in range(m.ntendon)] == names
    assert [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i) for i in range(m.nu)] == names
    lo, hi = robot.tension_bounds
    np.testing.assert_array_equal(m.actuator_ctrlrange, np.column_stack([lo, hi]))
    assert np.all(m.actuator_ctrllimited == 1)
    np.testing.assert_array_equal(m.actuator_gear[:, 0], -1.0)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    np.testing.assert_array_equal(m.opt.gravity, robot.model.gravity.linear)


def test_tiny_inertia_only_on_the_rods_axis(paper_robot):
    # the paper's rods: transverse inertias kept exactly, the axis raised to TINY_INERTIA
    mass, com, rot = export_inertia(paper_robot.model.inertias[2])
    ref = paper_robot.model.inertias[2]
    assert mass == ref.mass
    np.testing.assert_array_equal(com, ref.lever)
    np.testing.assert_allclose(np.diag(rot), [ref.inertia[0, 0], ref.inertia[1, 1], TINY_INERTIA])


def test_write_mjcf_writes_the_file_atomically(paper_robot, tmp_path):
    from cdrr_pin.model.mjcf import write_mjcf

    out = write_mjcf(paper_robot, tmp_path / "arm.xml", timestep=2e-4)
    assert out == tmp_path / "arm.xml"
    assert [p.name for p in tmp_path.iterdir()] == ["arm.xml"]  # no temporary file left
    m = mujoco.MjModel.from_xml_path(str(out))
    assert m.opt.timestep == 2e-4
    assert ET.parse(out).getroot().tag == "mujoco"
    with pytest.raises(OutputError, match="missing"):
        write_mjcf(paper_robot, tmp_path / "missing" / "arm.xml")


def test_export_refuses_bad_input(paper_robot):
    with pytest.raises(InvalidArgument, match="timestep"):
        mjcf_document(paper_robot, timestep=float("nan"))
    bare = cdrr_pin.CableRobot(paper_robot.model.copy(), None)
    with pytest.raises(InvalidArgument, match="no cables"):
        mjcf_document(bare)
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelSpherical(), pin.SE3.Identity(), "ball")
    model.appendBodyToJoint(joint, pin.Inertia.FromSphere(1.0, 0.1), pin.SE3.Identity())
    model.addFrame(pin.Frame("hand", joint, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    from cdrr_pin.cables import Cable, CableSet

    cables = CableSet((Cable("c", (1.0, 0.0, 0.0), "hand", (0.0, 0.0, 0.1)),))
    # a joint with nq != nv is refused when the robot is built, before any export
    with pytest.raises(UnsupportedJoint, match="joint 'ball' \\(JointModelSpherical\\)"):
        mjcf_document(cdrr_pin.CableRobot(model, cables))


def test_export_mjcf_command(tmp_path, capsys):
    out = tmp_path / "paper.xml"
    assert main(["export-mjcf", "--out", str(out)]) == 0
    assert "3 joints (phi1, phi2, phi3), 4 tendons" in capsys.readouterr().out
    m = mujoco.MjModel.from_xml_path(str(out))
    assert (m.nq, m.ntendon, m.nu) == (3, 4, 4)
    assert main(["export-mjcf", str(tmp_path / "nope.toml"), "--out", str(out)]) == 2
    assert "nope.toml" in capsys.readouterr().err


# --- MujocoPlant ---------------------------------------------------------------------------


@pytest.fixture(scope="module")
def short_paper_study():  # type: ignore[no-untyped-def]
    """The paper's scenario cut to 2 s, its mass window and disturbance moved inside the run so
    that both the plant switch and the unclamped disturbance are exercised."""
    from cdrr_pin.paper.scenario import load_paper_scenario
    from cdrr_pin.scenario.config import DisturbanceSpec
    from cdrr_pin.scenario.runner import build_robot, build_trajectory
    from cdrr_pin.schema.simulation import Uncertainty, Window

    s = load_paper_scenario().with_changes(
        duration=2.0,
        uncertainty=Uncertainty((Window(0.5, 1.0, 1.1),)),
        disturbance=DisturbanceSpec("cosine", 6.0, 0.5, 1.0, 1.5),
    )
    robot = build_robot(s)
    return s, robot, build_trajectory(s, robot)


@pytest.mark.parametrize("cable_update", ["hold", "stage"])
def test_lyapunov_run_on_mujoco_equals_the_pinocchio_plant(short_paper_study, cable_update):
    from cdrr_pin.scenario.runner import simulate

    s, robot, traj = short_paper_study
    s = s.changed("simulation", cable_update=cable_update)
    case = s.case("6.1.2_lyapunov")  # Lyapunov controller, uncertainty and disturbance on
    ref = simulate(s, case, robot=robot, trajectory=traj)
    got = simulate(s.changed("simulation", plant="mujoco"), case, robot=robot, trajectory=traj)
    assert got.meta["plant"].startswith("MuJoCo")
    assert not ref.meta["plant"].startswith("MuJoCo")
    assert got.q.shape == ref.q.shape == (20001, 3)
    assert set(np.unique(got.plant_index)) == {0, 1}  # the 1.1x plant was used
    assert np.abs(got.disturbance).max() > 5.0
    gap = np.abs(got.q - ref.q).max()
    assert gap < 1e-6, f"MuJoCo and Pinocchio plants differ by {gap:.3g} rad"
    # the runs moved: a gap of zero would mean the same integrator ran twice
    assert np.abs(ref.q[-1] - ref.q[0]).max() > 0.05
    assert gap > 0.0


def test_mujoco_plant_refuses_euler_and_reports_divergence(
    short_paper_study, paper_robot, tmp_path, monkeypatch
):
    monkeypatch.chdir(tmp_path)  # MuJoCo appends its warning to ./MUJOCO_LOG.TXT
    from cdrr_pin.errors import ScenarioError, SimulationDiverged
    from cdrr_pin.scenario.config import parse_scenario
    from cdrr_pin.sim import MujocoPlant

    with pytest.raises(ScenarioError, match=r"simulation.plant.*RK4"):
        parse_scenario(
            {
                "duration": 1.0,
                "simulation": {"plant": "mujoco", "integrator": "euler"},
                "controllers": {"pd": {"kind": "pd_gravity"}},
            }
        )
    with pytest.raises(ScenarioError, match=r"simulation.plant.*'pinocchio', 'mujoco'"):
        parse_scenario(
            {
                "duration": 1.0,
                "simulation": {"plant": "bullet"},
                "controllers": {"pd": {"kind": "pd_gravity"}},
            }
        )
    plant = MujocoPlant(paper_robot)
    with pytest.raises(InvalidArgument, match="RK4"):
        plant.prepare(1e-4, "euler", "hold")
    # a huge torque: MuJoCo would reset the state silently; the plant reports a bad step
    plant.prepare(1e-4, "rk4", "hold")
    q_out, v_out = np.empty(3), np.empty(3)
    q0 = np.array([0.1, 2.0, 5.0])
    vv = plant.advance(0, q0, np.zeros(3), np.ones(4), np.full(3, 1e30), q_out, v_out)
    assert vv == float("inf") and np.isnan(v_out).all()
    # and the loop turns it into SimulationDiverged: gains far beyond the step's stability
    from cdrr_pin.allocation import PseudoInverseAllocator
    from cdrr_pin.control import make_controller
    from cdrr_pin.sim import Simulation

    _, _, traj = short_paper_study
    sim = Simulation(
        make_controller("pd_gravity", paper_robot, kp=1e7, kd=1e5),
        PseudoInverseAllocator(),
        traj,
        MujocoPlant(paper_robot),
        check_dt="off",
    )
    with pytest.raises(SimulationDiverged, match=r"non-finite state|joint rate above"):
        sim.run(duration=0.5)
    assert "unstable" in (tmp_path / "MUJOCO_LOG.TXT").read_text()  # MuJoCo saw it too


def test_a_mujoco_case_runs_in_a_worker_process_as_in_this_one(short_paper_study):
    """The prepared case a worker receives holds the MuJoCo plant: it pickled the mujoco module
    and ``run --workers 2`` of a MuJoCo scenario failed with "cannot pickle 'module' object".
    Run in a worker process, the case gives the bits of the same case simulated here."""
    from cdrr_pin.executor import LocalExecutor
    from cdrr_pin.scenario.runner import run_cases, simulate

    s = short_paper_study[0].changed("simulation", plant="mujoco")
    name = "6.1.2_lyapunov"
    here = simulate(s, s.case(name), duration=0.05)
    with LocalExecutor(1) as ex:
        done = run_cases(
            s, [name], duration=0.05, executor=ex, keep_results=True, log=lambda line: None
        )
    there = done[name].result
    assert there is not None and there.meta["plant"].startswith("MuJoCo")
    assert there.q.shape == here.q.shape == (501, 3)
    for field in ("q", "v", "tensions", "tau_cmd"):
        np.testing.assert_array_equal(getattr(there, field), getattr(here, field))
