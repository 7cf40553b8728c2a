"""Joints the pipeline cannot handle are refused at load time, naming them.

- nq ≠ nv: before, a URDF with a continuous joint loaded (nq = 4, nv = 3) and ``run`` then
  failed with a raw ValueError from deep inside. The planner, the controllers and the
  integrators treat q as a plain vector (q + dt v), so such joints are refused rather than
  integrated wrongly.
- ``robot.joints`` in another order than the URDF's (issue 27 §12): Pinocchio keeps the tree's
  order whatever the list says, so ``q0_deg`` and the per-joint gains were applied to the wrong
  joints, silently. Such a list is refused, with the order to write.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hostile_inputs import short_data, write_scenario

import cdrr_pin
from cdrr_pin import load_robot
from cdrr_pin.cli import main
from cdrr_pin.errors import CdrrError, InvalidArgument, MalformedUrdf, UnsupportedJoint
from cdrr_pin.model import resources


def continuous_urdf(tmp_path, joint: str = "phi2"):
    text = resources.paper_urdf().read_text()
    old = f'<joint name="{joint}" type="revolute">'
    assert old in text
    path = tmp_path / f"continuous_{joint}.urdf"
    path.write_text(text.replace(old, f'<joint name="{joint}" type="continuous">'))
    return path


@pytest.mark.parametrize("joint", ["phi1", "phi2", "phi3"])
def test_a_continuous_joint_is_refused_naming_it(tmp_path, joint):
    path = continuous_urdf(tmp_path, joint)
    with pytest.raises(UnsupportedJoint) as info:
        load_robot(path, resources.paper_cables())
    err = info.value
    assert (err.joint, err.nq, err.nv) == (joint, 2, 1)
    assert f"joint {joint!r}" in str(err) and str(path) in str(err)
    assert "revolute" in str(err) and "joints=" in str(err)  # what to change


def test_locking_the_continuous_joint_makes_it_loadable(tmp_path):
    path = continuous_urdf(tmp_path, "phi1")
    robot = load_robot(path, joints=["phi2", "phi3"])
    assert robot.nq == robot.nv == 2


def test_run_reports_the_joint_not_a_traceback(tmp_path, capsys):
    data = short_data()
    data["robot"] = {
        "urdf": str(continuous_urdf(tmp_path, "phi3")),
        "cables": str(resources.paper_cables()),
    }
    path = write_scenario(tmp_path, data)
    code = main(["run", str(path), "--out", str(tmp_path / "out"), "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2
    assert "joint 'phi3'" in err and "Traceback" not in err


@pytest.mark.parametrize(
    "joints", [["phi3", "phi1", "phi2"], ["phi2", "phi1"], ["phi1", "phi3", "phi2"]]
)
def test_joints_in_another_order_than_the_urdfs_are_refused_with_the_order(joints):
    urdf = resources.paper_urdf()
    # the URDF's own order, read from the file (not from the library): its revolute joints
    names = [line.split('"')[1] for line in urdf.read_text().splitlines() if "<joint " in line]
    expected = [n for n in names if n in joints]
    assert expected != joints
    with pytest.raises(InvalidArgument, match=r"not listed in the order") as info:
        load_robot(urdf, resources.paper_cables(), joints=joints)
    assert f"list them as {expected}" in str(info.value) and str(urdf) in str(info.value)


def test_joints_listed_twice_are_refused():
    with pytest.raises(InvalidArgument, match=r"\['phi2'\] listed more than once"):
        load_robot(resources.paper_urdf(), joints=["phi1", "phi2", "phi2"])


def test_joints_in_the_urdfs_order_keep_that_order():
    robot = load_robot(resources.paper_urdf(), joints=["phi1", "phi3"])
    assert robot.joint_names == ["phi1", "phi3"]


def test_run_refuses_a_reordered_joint_list_before_simulating(tmp_path, capsys):
    data = short_data()
    data["robot"] = {
        "cables": str(resources.paper_cables()),
        "joints": ["phi1", "phi3", "phi2"],
    }
    path = write_scenario(tmp_path, data)
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "list them as ['phi1', 'phi2', 'phi3']" in err
    assert not list(out.glob("*.npz"))


def test_an_empty_joint_list_is_refused_naming_the_joints():
    """joints = [] would lock every joint: a robot with nq = 0, which failed later inside the
    cable geometry with numpy's 'cannot reshape array of size 0'."""
    with pytest.raises(InvalidArgument, match=r"joints is empty") as info:
        load_robot(resources.paper_urdf(), joints=[])
    assert "['phi1', 'phi2', 'phi3']" in str(info.value)  # the paper's URDF has these three


def test_run_refuses_an_empty_joint_list_by_its_key(tmp_path, capsys):
    data = short_data()
    data["robot"] = {"cables": str(resources.paper_cables()), "joints": []}
    path = write_scenario(tmp_path, data)
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "key 'robot.joints': expected a non-empty list of joint names, got []" in err
    assert not list(out.glob("*.npz"))


def test_a_design_file_refuses_an_empty_joint_list_by_its_key(tmp_path):
    from cdrr_pin.design.config import load_design

    shipped = Path(cdrr_pin.__file__).parent / "scenario" / "human_arm.design.toml"
    text = shipped.read_text()
    line = next(x for x in text.splitlines() if x.startswith("joints = ["))
    path = tmp_path / "d.toml"
    path.write_text(text.replace(line, "joints = []"))
    with pytest.raises(CdrrError, match=r"key 'robot\.joints': expected a non-empty list"):
        load_design(path)


FIXED_ONLY = """<?xml version="1.0"?>
<robot name="rigid">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0 0 -0.1"/><mass value="1.0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="hand"/>
  <joint name="j1" type="fixed"><parent link="base"/><child link="arm"/></joint>
  <joint name="j2" type="fixed"><parent link="arm"/><child link="hand"/>
    <origin xyz="0 0 -0.3"/></joint>
</robot>
"""


@pytest.mark.parametrize("with_cables", [False, True])
def test_a_urdf_without_a_moving_joint_is_refused_naming_it(tmp_path, with_cables):
    """Every joint fixed: nq = 0. Before, numpy's 'cannot reshape array of size 0' from the
    cable geometry, or without cables a robot of no joints."""
    urdf = tmp_path / "rigid.urdf"
    urdf.write_text(FIXED_ONLY)
    cables = tmp_path / "rigid.cables.toml"
    cables.write_text(
        '[defaults]\nf_min = 1.0\nf_max = 100.0\n[[cable]]\nname = "c1"\n'
        'anchor = [0.5, 0.0, 0.0]\nframe = "hand"\n'
    )
    with pytest.raises(MalformedUrdf, match=r"rigid\.urdf: has no moving joint"):
        load_robot(urdf, cables if with_cables else None)
