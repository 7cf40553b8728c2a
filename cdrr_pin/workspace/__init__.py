"""Workspace analysis: capacity margins and the standard measures over a grid or a path.

- :mod:`~cdrr_pin.workspace.capacity`: the capacity margin by hyperplane shifting, one pose
  (:func:`capacity_margin`) or a compiled stack (:func:`capacity_margins`);
- :mod:`~cdrr_pin.workspace.required`: the required set (gravity, torque box, hand-force box);
- :mod:`~cdrr_pin.workspace.measures`: wrench closure, tension factor, σ_min, cond(A);
- :mod:`~cdrr_pin.workspace.maps`: :func:`workspace_map` over a grid or a trajectory, chunked,
  here or through a sweep executor;
- :mod:`~cdrr_pin.workspace.figures`: 2-D slices and hand positions coloured by margin.
"""

from cdrr_pin.workspace.capacity import (
    MarginStack,
    capacity_margin,
    capacity_margins,
    margin_stack,
)
from cdrr_pin.workspace.maps import WorkspaceMap, joint_grid, workspace_map
from cdrr_pin.workspace.measures import Measures, measures, tension_factor
from cdrr_pin.workspace.required import RequiredSet

__all__ = [
    "MarginStack",
    "Measures",
    "RequiredSet",
    "WorkspaceMap",
    "capacity_margin",
    "capacity_margins",
    "joint_grid",
    "margin_stack",
    "measures",
    "tension_factor",
    "workspace_map",
]
