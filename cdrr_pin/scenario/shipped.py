"""Scenario files shipped with the package (found after a non-editable install too)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

HUMAN_ARM_SCENARIO = "human_arm.toml"
HUMAN_ARM_DESIGN = "human_arm.design.toml"


def shipped_scenario(name: str) -> Path:
    """Path of a file shipped in ``cdrr_pin/scenario`` (e.g. ``"human_arm.toml"``)."""
    return Path(str(resources.files("cdrr_pin.scenario").joinpath(name)))


def human_arm_scenario_path() -> Path:
    """The second arm's study: human.urdf's right arm with 8 designed cables."""
    return shipped_scenario(HUMAN_ARM_SCENARIO)
