"""The paper's study as a scenario file: ``cdrr_pin/paper/paper.toml``."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from cdrr_pin.scenario.config import Scenario, load_scenario

PAPER_SCENARIO = "paper.toml"
"""File name of the paper's scenario, shipped in this package."""


def paper_scenario_path() -> Path:
    """The shipped scenario of the paper's study."""
    return Path(str(resources.files("cdrr_pin.paper").joinpath(PAPER_SCENARIO)))


def load_paper_scenario() -> Scenario:
    """The paper's study (``cdrr_pin/paper/paper.toml``)."""
    return load_scenario(paper_scenario_path())
