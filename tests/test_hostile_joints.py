"""Joints the pipeline cannot handle (nq ≠ nv) are refused at load time, naming the joint.

Before, a URDF with a continuous joint loaded (nq = 4, nv = 3) and ``run`` then failed with a
raw ValueError from deep inside. The planner, the controllers and the integrators treat q as a
plain vector (q + dt v), so such joints are refused rather than integrated wrongly.
"""

from __future__ import annotations

import pytest
from hostile_inputs import short_data, write_scenario

from cdrr_pin import load_robot
from cdrr_pin.cli import main
from cdrr_pin.errors import UnsupportedJoint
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
