"""One run of :class:`~cdrr_pin.sim.mujoco_plant.MujocoPlant` with elastic cables.

The exported model's tendons are tension-only springs (:mod:`cdrr_pin.model.mjcf`,
``cables="elastic"``: ``stiffness = EA / l₀``, ``damping = c``, ``springlength = "0 l₀"``) and
have no motors: MuJoCo computes the cable forces itself, from its own tendon lengths, at every
RK4 stage. The allocator's tensions are not applied; with locked winches they only set the rest
lengths at the start:

* :meth:`PlantRun.start` (after the first allocation F₀): l₀ = EA l(q₀) / (EA + F₀)
  (:func:`cdrr_pin.cables.spring.rest_lengths`), so that every cable pulls F₀ at the start pose,
  which is then a static equilibrium when A(q₀) F₀ = G(q₀) — the same rule as the Pinocchio
  elastic plant. The rest lengths and k = EA / l₀ are written into every MuJoCo model of the
  schedule and held for the run (locked winches).
* Each step: the state (q_k, v_k) goes into MuJoCo, the disturbance's torque A(q_k) Ω_k and the
  joint torques (a patient's) are held over the step as ``qfrc_applied``, ``mj_forward`` gives
  the tendon lengths and the cables' torque at t_k (recorded), and MuJoCo's RK4 advances the
  state (the same calls as ``mj_step``, split so that the records are those of t_k).

Records: ``cable_tension`` max(0, k (l − l₀) + c l̇), zero when slack (l ≤ l₀), from MuJoCo's
``ten_length`` and ``ten_velocity`` (the law of :mod:`cdrr_pin.sim.elastic`); ``cable_length``
l(q_k); ``rest_length`` l₀. With c > 0 the recorded tension is the project's law, not exactly
the force MuJoCo applies: MuJoCo's tendon damping fades in just past l₀ (docs/mujoco.md); with
c = 0 they are the same.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.cables.spring import rest_lengths
from cdrr_pin.model.mjcf import cable_ea
from cdrr_pin.sim.plant import PlantRun, RunSpec, spring_records, state_records

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot


def bind_elastic(
    robot: CableRobot, mujoco: Any, models: list[Any], datas: list[Any], run: RunSpec
) -> PlantRun:
    """One run on MuJoCo's elastic tendons with locked winches (see the module docstring).

    Args:
        robot: The nominal robot of the plant (its cable geometry and EA).
        mujoco: The ``mujoco`` module.
        models, datas: The compiled models (one per plant of the schedule) and their data.
        run: The loop's run.
    """
    n, m = robot.nv, robot.ncables
    k_all = run.steps + 1
    q_rec, v_rec, app_rec = state_records(run, n)
    tension_rec = np.empty((k_all, m))
    length_rec = np.empty((k_all, m))
    ea = cable_ea(robot)
    damping = np.array([c.damping for c in robot.cable_geometry.cables], dtype=np.float64)
    rest = robot.cable_lengths(run.q0)  # replaced by start()
    k_spring = ea / rest
    omega_all, omega_on, plant_of = run.omega, run.omega_on, run.plant_of
    structure = robot.cable_geometry.structure_writer(robot.model, robot.model.createData())[0]
    joint_torques = run.joint_torques
    patient_rec = np.zeros((k_all, n)) if joint_torques else None
    readings = run.readings
    dt = run.dt
    bad = [
        int(mujoco.mjtWarning.mjWARN_BADQACC),
        int(mujoco.mjtWarning.mjWARN_BADQVEL),
        int(mujoco.mjtWarning.mjWARN_BADQPOS),
    ]
    check_pos, check_vel, check_acc = mujoco.mj_checkPos, mujoco.mj_checkVel, mujoco.mj_checkAcc
    forward, runge_kutta = mujoco.mj_forward, mujoco.mj_RungeKutta
    for model, data in zip(models, datas):
        model.opt.timestep = float(dt)
        data.ctrl[:] = 0.0
        data.qfrc_applied[:] = 0.0

    def start() -> None:
        rest[:] = rest_lengths(ea, robot.cable_lengths(run.q0), run.tensions[0])
        np.divide(ea, rest, out=k_spring)
        for model in models:
            model.tendon_lengthspring[:, 1] = rest
            model.tendon_stiffness[:] = k_spring

    def spring(length: FloatArray, rate: FloatArray, out: FloatArray) -> None:
        """F = max(0, k (l − l₀) + c l̇) [N] into ``out``, zero when slack (l ≤ l₀)."""
        stretch = length - rest
        np.multiply(k_spring, stretch, out=out)
        out += damping * rate
        np.maximum(out, 0.0, out=out)
        out[stretch <= 0.0] = 0.0

    def load(k: int) -> Any:
        """Put sample k's state and held torques into MuJoCo, evaluate it, record row k."""
        model, data = models[plant_of[k]], datas[plant_of[k]]
        q, v = q_rec[k], v_rec[k]
        data.time = 0.0
        data.qpos[:] = q
        data.qvel[:] = v
        app_rec[k] = 0.0
        if omega_on[k]:
            np.dot(structure(q), omega_all[k], out=app_rec[k])  # A(q_k) Ω_k
        if patient_rec is None:
            data.qfrc_applied[:] = app_rec[k]
        else:
            for jt in joint_torques:
                np.add(patient_rec[k], jt.torque(k * dt, q, v), out=patient_rec[k])
            np.add(app_rec[k], patient_rec[k], out=data.qfrc_applied)
        check_pos(model, data)
        check_vel(model, data)
        forward(model, data)
        check_acc(model, data)
        length_rec[k] = data.ten_length
        spring(data.ten_length, data.ten_velocity, tension_rec[k])
        app_rec[k] += data.qfrc_passive  # the tendons' springs and dampers on the joints
        return model, data

    def step(k: int, j: int) -> float:
        model, data = load(k)
        before = [int(data.warning[w].number) for w in bad]
        runge_kutta(model, data, 4)
        if [int(data.warning[w].number) for w in bad] != before:
            q_rec[k + 1] = np.nan  # MuJoCo reset the state: report the step as non-finite
            v_rec[k + 1] = np.nan
            return float("inf")
        q_rec[k + 1] = data.qpos
        v_rec[k + 1] = v_next = data.qvel
        return float(v_next.dot(v_next))

    def finish(k: int, j: int) -> None:
        load(k)

    def measure(k: int, out: FloatArray) -> None:
        # the springs' tensions at the true state of sample k (its row is recorded later, by
        # the step); before start() the rest lengths are l(q₀), so zero at the start pose
        q = q_rec[k]
        spring(robot.cable_lengths(q), -structure(q).T.dot(v_rec[k]), out)
        if readings is not None:
            readings.add_tension_noise(k, out)

    def records(kept: int) -> dict[str, FloatArray]:
        rest_rec = np.broadcast_to(rest, (kept, m)).copy()  # locked winches: l₀ held
        return spring_records(kept, tension_rec, length_rec, rest_rec, patient_rec)

    return PlantRun(
        q_rec,
        v_rec,
        app_rec,
        step,
        finish,
        measure,
        start=start,
        records=records,
        meta={"elastic": {"winches": "locked", "EA": ea.tolist(), "damping": damping.tolist()}},
    )
