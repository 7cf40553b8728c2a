"""The ``[workspace]`` table of a scenario file: what ``cdrr-pin workspace`` maps.

::

    [workspace]
    grid = 9                     # samples per joint over the joint limits (--grid overrides)
    gravity = true               # the arm's weight is part of the required set
    torque_box = [1.0, 1.0, 0.5] # [N m] half-widths of a joint-torque box (one, or one per joint)
    hand_force_box = [5, 5, 5]   # [N] half-widths of a hand-force box along world x, y, z
    slices = [[0, 1], [1, 2]]    # joint pairs of the 2-D slices (default: consecutive pairs)
    path_step = 0.01             # [s] sampling of the planned path for the map along it

Every key is optional; a scenario without the table maps gravity alone on a 9-point grid.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cdrr_pin._toml import read_toml
from cdrr_pin.errors import ScenarioError
from cdrr_pin.workspace.required import RequiredSet

_KEYS = {"grid", "gravity", "torque_box", "hand_force_box", "slices", "path_step"}
DEFAULT_GRID = 9


@dataclass(frozen=True)
class WorkspaceSpec:
    """The validated ``[workspace]`` table."""

    grid: int = DEFAULT_GRID
    required: RequiredSet = field(default_factory=RequiredSet)
    slices: tuple[tuple[int, int], ...] | None = None
    path_step: float = 0.01


def _numbers(source: str, key: str, value: Any) -> tuple[float, ...]:
    vals = value if isinstance(value, list) else [value]
    if not vals or not all(isinstance(x, int | float) and not isinstance(x, bool) for x in vals):
        raise ScenarioError(source, key, f"expected a number or a list of numbers, got {value!r}")
    out = tuple(float(x) for x in vals)
    if not all(math.isfinite(x) and x >= 0 for x in out):
        raise ScenarioError(source, key, f"expected finite half-widths >= 0, got {value!r}")
    return out


def parse_workspace(table: Mapping[str, Any], source: str, nq: int | None = None) -> WorkspaceSpec:
    """Validate a ``[workspace]`` table (``nq``: the robot's joints, to check indices).

    Raises:
        ScenarioError: An unknown key, or a value of the wrong type or range (named).
    """
    if not isinstance(table, Mapping):
        raise ScenarioError(source, "workspace", "expected a table [workspace]")
    unknown = sorted(set(table) - _KEYS)
    if unknown:
        raise ScenarioError(
            source, f"workspace.{unknown[0]}", f"unknown key; expected one of {sorted(_KEYS)}"
        )
    grid = table.get("grid", DEFAULT_GRID)
    if isinstance(grid, bool) or not isinstance(grid, int) or grid < 1:
        raise ScenarioError(source, "workspace.grid", f"expected an integer >= 1, got {grid!r}")
    gravity = table.get("gravity", True)
    if not isinstance(gravity, bool):
        raise ScenarioError(source, "workspace.gravity", f"expected true or false, got {gravity!r}")
    torque = table.get("torque_box")
    hand = table.get("hand_force_box")
    torque_box = None if torque is None else _numbers(source, "workspace.torque_box", torque)
    hand_box = None if hand is None else _numbers(source, "workspace.hand_force_box", hand)
    if hand_box is not None and len(hand_box) not in (1, 3):
        raise ScenarioError(
            source, "workspace.hand_force_box", f"expected 1 or 3 numbers [N], got {hand!r}"
        )
    if hand_box is not None and len(hand_box) == 1:
        hand_box = hand_box * 3
    if torque_box is not None and nq is not None and len(torque_box) not in (1, nq):
        raise ScenarioError(
            source, "workspace.torque_box", f"expected 1 or {nq} numbers [N m], got {torque!r}"
        )
    slices = None
    if "slices" in table:
        raw = table["slices"]
        ok = (
            isinstance(raw, list)
            and raw
            and all(
                isinstance(p, list)
                and len(p) == 2
                and all(isinstance(i, int) and not isinstance(i, bool) for i in p)
                and p[0] != p[1]
                and (nq is None or all(0 <= i < nq for i in p))
                for p in raw
            )
        )
        if not ok:
            limit = f" in 0..{nq - 1}" if nq is not None else ""
            raise ScenarioError(
                source,
                "workspace.slices",
                f"expected a list of pairs of different joint indices{limit}, got {raw!r}",
            )
        slices = tuple((int(p[0]), int(p[1])) for p in raw)
    step = table.get("path_step", 0.01)
    if isinstance(step, bool) or not isinstance(step, int | float) or not step > 0:
        raise ScenarioError(source, "workspace.path_step", f"expected a time > 0 [s], got {step!r}")
    return WorkspaceSpec(grid, RequiredSet(gravity, torque_box, hand_box), slices, float(step))


def load_workspace_spec(path: str | os.PathLike[str], nq: int | None = None) -> WorkspaceSpec:
    """The ``[workspace]`` table of a scenario file (defaults when it has none)."""
    p = Path(path)
    data = read_toml(p, "scenario file", lambda f, msg: ScenarioError(f, "(file)", msg))
    return parse_workspace(data.get("workspace", {}), str(p), nq)
