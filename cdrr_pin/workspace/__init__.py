"""Workspace analysis: capacity margins and the standard measures over a grid or a path."""

from cdrr_pin.workspace.capacity import (
    MarginStack,
    capacity_margin,
    capacity_margins,
    margin_stack,
)

__all__ = ["MarginStack", "capacity_margin", "capacity_margins", "margin_stack"]
