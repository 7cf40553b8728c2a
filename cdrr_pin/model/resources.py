"""Where the shipped robot descriptions are, in a checkout and after ``pip install .``."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

PAPER_URDF_NAME = "upper_limb_3dof.urdf"
PAPER_CABLES_NAME = "upper_limb_3dof.cables.toml"


def shipped_file(name: str) -> Path:
    """Path of a file shipped in the package's ``robots`` data (the top-level ``urdf/``)."""
    return Path(str(resources.files("cdrr_pin.robots").joinpath(name)))


def paper_urdf() -> Path:
    """Path of the paper's 3-DOF arm URDF."""
    return shipped_file(PAPER_URDF_NAME)


def paper_cables() -> Path:
    """Path of the paper's 4-cable set (TOML)."""
    return shipped_file(PAPER_CABLES_NAME)
