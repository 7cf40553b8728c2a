"""Shared fixtures: the paper's arm and robots from example-robot-data with test cable sets."""

from __future__ import annotations

from pathlib import Path

import pytest

import cdrr_pin
from cdrr_pin.model.resources import example_robot_data_file

ROBOTS = Path(__file__).parent / "robots"
HUMAN_ARM_JOINTS = (
    "right_shoulder_Z",
    "right_shoulder_X",
    "right_shoulder_Y",
    "right_elbow_Z",
    "right_elbow_Y",
)


@pytest.fixture(scope="session")
def paper_robot() -> cdrr_pin.CableRobot:
    return cdrr_pin.load_robot()


def load_human_arm() -> cdrr_pin.CableRobot:
    return cdrr_pin.load_robot(
        example_robot_data_file("human_description/robots/human.urdf"),
        ROBOTS / "human_right_arm.cables.toml",
        hand_frame="right_hand",
        joints=HUMAN_ARM_JOINTS,
    )


def load_ur5() -> cdrr_pin.CableRobot:
    return cdrr_pin.load_robot(
        example_robot_data_file("ur_description/urdf/ur5_robot.urdf"),
        ROBOTS / "ur5.cables.toml",
        hand_frame="tool0",
    )


@pytest.fixture(scope="session")
def human_arm() -> cdrr_pin.CableRobot:
    return load_human_arm()


@pytest.fixture(scope="session")
def ur5() -> cdrr_pin.CableRobot:
    return load_ur5()


@pytest.fixture(scope="session")
def five_cable_arm() -> cdrr_pin.CableRobot:
    """The paper's arm with five cables (two redundant)."""
    from cdrr_pin.model import resources

    return cdrr_pin.load_robot(resources.paper_urdf(), ROBOTS / "upper_limb_5cables.toml")
