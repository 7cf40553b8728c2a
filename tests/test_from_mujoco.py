"""from_mujoco: A = −ten_Jᵀ against finite differences of MuJoCo's tendon lengths, the tension
bounds against the actuators' ranges, and τ = A F against MuJoCo's own actuator forces."""

from __future__ import annotations

import numpy as np
import pytest

from cdrr_pin.allocation import OsqpAllocator, from_mujoco
from cdrr_pin.errors import InvalidArgument

mujoco = pytest.importorskip("mujoco", reason="pip install 'cdrr-pin[mujoco]'")

# A two-link planar arm (hinges about y) with four spatial cables from fixed anchors; the
# actuators cover the ways a tension range is written: ctrlrange, forcerange, both, a gain.
MJCF = """
<mujoco model="two-link cable arm">
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <site name="anchor1" pos="0.4 0 0.3"/>
    <site name="anchor2" pos="-0.4 0 0.3"/>
    <site name="anchor3" pos="0.5 0.1 -0.6"/>
    <site name="anchor4" pos="-0.5 -0.1 -0.5"/>
    <body name="upper" pos="0 0 0">
      <joint name="shoulder" type="hinge" axis="0 1 0"/>
      <geom type="capsule" fromto="0 0 0 0 0 -0.3" size="0.03" mass="1.5"/>
      <site name="s1" pos="0.03 0 -0.12"/>
      <site name="s2" pos="-0.03 0 -0.2"/>
      <body name="fore" pos="0 0 -0.3">
        <joint name="elbow" type="hinge" axis="0 1 0"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.25" size="0.025" mass="0.8"/>
        <site name="s3" pos="0.02 0 -0.15"/>
        <site name="s4" pos="-0.02 0.01 -0.24"/>
      </body>
    </body>
  </worldbody>
  <tendon>
    <spatial name="cable1"><site site="anchor1"/><site site="s1"/></spatial>
    <spatial name="cable2"><site site="anchor2"/><site site="s2"/></spatial>
    <spatial name="cable3"><site site="anchor3"/><site site="s3"/></spatial>
    <spatial name="cable4"><site site="anchor4"/><site site="s4"/></spatial>
  </tendon>
  <actuator>
    <motor name="m1" tendon="cable1" gear="-1" ctrllimited="true" ctrlrange="1 50"/>
    <motor name="m2" tendon="cable2" gear="-1" forcelimited="true" forcerange="2 40"/>
    <motor name="m3" tendon="cable3" gear="-2" ctrllimited="true" ctrlrange="0 30"
           forcelimited="true" forcerange="-100 100"/>
    <general name="m4" tendon="cable4" gear="1" gainprm="-0.5" ctrllimited="true"
             ctrlrange="4 80"/>
    <motor name="shoulder_motor" joint="shoulder"/>
  </actuator>
</mujoco>
"""


@pytest.fixture()
def arm():
    model = mujoco.MjModel.from_xml_string(MJCF)
    data = mujoco.MjData(model)
    data.qpos[:] = [0.4, -0.7]
    return model, data


def test_structure_matrix_is_minus_the_tendon_length_gradient(arm):
    model, data = arm
    p = from_mujoco(model, data)
    assert p.A.shape == (model.nv, 4)
    assert p.tendons == ("cable1", "cable2", "cable3", "cable4")
    assert p.actuators == ("m1", "m2", "m3", "m4")  # the joint motor is not a cable
    q0 = data.qpos.copy()
    h = 1e-6
    fd = np.zeros((4, model.nv))
    for j in range(model.nv):
        for sign in (1.0, -1.0):
            data.qpos[:] = q0
            data.qpos[j] += sign * h
            mujoco.mj_fwdPosition(model, data)
            fd[:, j] += sign * data.ten_length / (2 * h)
    np.testing.assert_allclose(p.A, -fd.T, atol=1e-8)
    # a real check: upper-arm cables move the shoulder only, forearm cables both joints
    assert np.abs(p.A[0]).min() > 1e-2 and np.abs(p.A[1, 2:]).min() > 1e-2
    assert (p.A[1, :2] == 0.0).all()


def test_tension_bounds_from_the_actuator_ranges(arm):
    model, data = arm
    p = from_mujoco(model, data)
    # F = −gear·(actuator force): m1: F = ctrl ∈ [1, 50]; m2: F = force ∈ [2, 40];
    # m3: F = 2 ctrl ∈ [0, 60],
    # force range ±100 wider; m4: F = −1·(−0.5)·ctrl = ctrl/2 ∈ [2, 40]
    np.testing.assert_allclose(p.f_min, [1.0, 2.0, 0.0, 2.0])
    np.testing.assert_allclose(p.f_max, [50.0, 40.0, 60.0, 40.0])
    # ctrl = F · (−1/(gear·gain)): 1, 1, 1/2 and 2 per newton
    np.testing.assert_allclose(p.ctrl(np.ones(4)), [1.0, 1.0, 0.5, 2.0])


def test_allocated_tensions_give_the_torque_in_mujoco(arm):
    """τ = A F checked by MuJoCo itself: ctrl = F·ctrl_per_tension, mj_forward, qfrc_actuator."""
    model, data = arm
    p = from_mujoco(model, data)
    mujoco.mj_forward(model, data)
    tau = data.qfrc_bias.copy()  # hold the arm against gravity
    alloc = OsqpAllocator(p.f_min, p.f_max).solve(p.A, tau)
    assert alloc.ok
    data.ctrl[:] = 0.0
    data.ctrl[p.actuator_ids] = p.ctrl(alloc.tensions)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.qfrc_actuator, p.A @ alloc.tensions, atol=1e-9)
    np.testing.assert_allclose(data.qfrc_actuator, tau, atol=1e-8)


def test_forward_false_uses_the_stored_jacobian(arm):
    model, data = arm
    mujoco.mj_fwdPosition(model, data)
    fresh = from_mujoco(model, data).A
    data.qpos[:] = [1.0, 0.2]  # not propagated: ten_J still belongs to the old qpos
    np.testing.assert_allclose(from_mujoco(model, data, forward=False).A, fresh)
    assert np.abs(from_mujoco(model, data).A - fresh).max() > 1e-3


def test_errors_name_the_problem():
    no_tendon = mujoco.MjModel.from_xml_string(
        "<mujoco><worldbody><body><joint name='j' type='hinge'/><geom size='0.1'/></body>"
        "</worldbody><actuator><motor name='jm' joint='j'/></actuator></mujoco>"
    )
    with pytest.raises(InvalidArgument, match=r"no actuator on a tendon \(actuators: jm\)"):
        from_mujoco(no_tendon, mujoco.MjData(no_tendon))
    pushing = mujoco.MjModel.from_xml_string(
        MJCF.replace(
            'gear="-1" ctrllimited="true" ctrlrange="1 50"',
            'gear="1" ctrllimited="true" ctrlrange="1 50"',
        )
    )
    with pytest.raises(InvalidArgument, match="'m1' can only push"):
        from_mujoco(pushing, mujoco.MjData(pushing))
    model = mujoco.MjModel.from_xml_string(MJCF)
    with pytest.raises(InvalidArgument, match="data does not belong to model"):
        from_mujoco(model, mujoco.MjData(no_tendon))
    with pytest.raises(InvalidArgument, match=r"mujoco\.MjModel"):
        from_mujoco("model.xml", None)
