"""Modules and names that moved or were renamed: using one raises an error saying where.

The error is :class:`~cdrr_pin.errors.NameMoved`.

While the version is 0.1.x, an old import path fails with an error that says where the name
went, instead of working silently through an alias (two names for one thing) or failing with a
bare ``ModuleNotFoundError``. Each move is written once, in the tables below; a module whose
names moved calls :func:`moved_getattr` for its ``__getattr__``. The tables go at 0.2.0
(``tests/test_moved.py`` fails once the version says so).
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
from collections.abc import Callable, Sequence
from types import ModuleType
from typing import NoReturn

from cdrr_pin.errors import NameMoved

MOVED_MODULES: dict[str, str] = {
    "cdrr_pin.scenario.reproduce": "cdrr_pin.paper.reproduce",
    "cdrr_pin.allocation.record": "cdrr_pin.allocation.result (AllocationRecord)",
    "cdrr_pin.allocation.closed_form": "cdrr_pin.allocation.pott (Pott's closed forms)",
    "cdrr_pin.sim.trajectory": "cdrr_pin.sim.reference (the Trajectory protocol of a reference)",
    "cdrr_pin.planning.trajectory": "cdrr_pin.planning.joint_trajectory (JointTrajectory)",
}
"""Old module → where its contents are now."""

MOVED_NAMES: dict[str, dict[str, str]] = {
    "cdrr_pin.allocation": {
        "BatchAllocation": "cdrr_pin.allocation.solve_batch, which returns an AllocationRecord "
        "(named columns: tensions, status, residual, bound_violation, interval_width, slack, "
        "iterations; record.row(k) is the Allocation of problem k)",
        "dual_newton": "cdrr_pin.allocation.active_set_qp (one name for the active-set method)",
    },
    "cdrr_pin.allocation.exact": {
        "dual_newton": "cdrr_pin.allocation.exact.active_set_qp (one name for the active-set "
        "method)",
    },
    "cdrr_pin.allocation.base": {
        name: f"cdrr_pin.allocation.result.{name}"
        for name in ("CERTIFY_TOL", "FEASIBILITY_TOL", "STATUS_NAMES")
    },
    "cdrr_pin.executor": {
        "report": "cdrr_pin.reporting.report (a task reports without importing the executors)",
        "interruptible": "cdrr_pin._interrupts.interruptible (interrupts are not the "
        "executors' concern)",
    },
    "cdrr_pin.sim.stability": {
        name: f"cdrr_pin.sim.elastic_modes.{name} (the elastic plant's own modes)"
        for name in (
            "STEPS_PER_PERIOD",
            "PlantModes",
            "elastic_modes",
            "tension_loop_radius",
            "check_elastic",
        )
    },
    "cdrr_pin.optimal.study": {
        "optimal_trajectory": "cdrr_pin.scenario.motion.optimal_trajectory",
        "scenario_path": "cdrr_pin.scenario.motion.hand_path",
    },
    **{
        module: {
            "SweepProgress": "cdrr_pin.progress.RunProgress (one display for run, sweep and "
            "workspace; run_sweep's items are the runs, by key)"
        }
        for module in ("cdrr_pin.sweep", "cdrr_pin.sweep.runner")
    },
    "cdrr_pin.workspace.maps": {
        "ProgressBar": "cdrr_pin.progress.RunProgress (one display; the workspace command "
        "counts configurations with lines=10 off a terminal)"
    },
    "cdrr_pin.scenario.config": {
        name: f"cdrr_pin.paper.scenario.{name}"
        for name in ("PAPER_SCENARIO", "load_paper_scenario", "paper_scenario_path")
    },
}
"""Module → {old name: where it is now}."""

MOVED_METHODS: dict[str, str] = {
    "cdrr_pin.model.robot.CableRobot.to_mjcf": "cdrr_pin.model.mjcf.write_mjcf(robot, path, "
    "timestep) (MJCF writing is a function of the robot, not a method that imports it back)",
    "cdrr_pin.cables.cable_set.CableSet.build_geometry": "cdrr_pin.cables.geometry."
    "CableGeometry(cables, model) (the geometry reads the set; the set does not import it back)",
}
"""Old method (module.Class.method) → where it is now."""


MOVED_ATTRIBUTES: dict[str, str] = {
    "cdrr_pin.allocation.result.Allocation.margin": "Allocation.slack (the smallest distance "
    "of the tensions from their bounds [N]) or Allocation.interval_width",
    "cdrr_pin.sim.result.SimResult.margin": "SimResult.slack (the smallest distance of the "
    "tensions from their bounds per step [N])",
    "cdrr_pin.cables.closure.ClosureReport.margin": "ClosureReport.closure_margin",
    "cdrr_pin.cables.closure.ClosureReport.margin_tol": "ClosureReport.closure_margin_tol",
    "cdrr_pin.workspace.maps.WorkspaceMap.margin": "WorkspaceMap.capacity_margin",
    "cdrr_pin.workspace.capacity.MarginStack.margin": "MarginStack.capacity_margin",
}
"""Old attribute (module.Class.attribute) → its name now (``margin`` meant four things)."""


def moved_attribute(qualified: str) -> property:
    """A property that raises ``AttributeError`` saying where the attribute went (see
    :data:`MOVED_ATTRIBUTES`; an ``AttributeError``, so ``hasattr`` is False)."""
    old = ".".join(qualified.rsplit(".", 2)[-2:])
    new = MOVED_ATTRIBUTES[qualified]

    def fget(self: object) -> NoReturn:
        raise AttributeError(f"{old} was renamed: use {new} (this notice goes at version 0.2.0)")

    return property(fget, doc=f"Renamed: use {new}.")


def moved_method(qualified: str) -> Callable[..., NoReturn]:
    """A method that raises :class:`~cdrr_pin.errors.NameMoved` (see :data:`MOVED_METHODS`)."""
    old = qualified.rsplit(".", 2)
    new = MOVED_METHODS[qualified]

    def method(self: object, *args: object, **kwargs: object) -> NoReturn:
        raise NameMoved(f"{old[-2]}.{old[-1]}", new)

    method.__doc__ = f"Moved: use {new}."
    return method


def moved_getattr(module: str) -> Callable[[str], NoReturn]:
    """The ``__getattr__`` of a module some of whose names moved (see :data:`MOVED_NAMES`).

    A moved name raises :class:`~cdrr_pin.errors.NameMoved` (an ``ImportError``, which
    ``from module import name`` passes on with its message); any other unknown name the usual
    ``AttributeError``.
    """
    table = MOVED_NAMES[module]

    def __getattr__(name: str) -> NoReturn:
        if name in table:
            raise NameMoved(f"{module}.{name}", table[name])
        raise AttributeError(f"module {module!r} has no attribute {name!r}")

    return __getattr__


class _MovedModuleFinder(importlib.abc.MetaPathFinder):
    """Raises :class:`~cdrr_pin.errors.NameMoved` on importing a module of :data:`MOVED_MODULES`."""

    def find_spec(
        self,
        fullname: str,
        path: Sequence[str] | None = None,
        target: ModuleType | None = None,
    ) -> importlib.machinery.ModuleSpec | None:
        new = MOVED_MODULES.get(fullname)
        if new is not None:
            raise NameMoved(fullname, new)
        return None


def install() -> None:
    """Put the finder of moved modules on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _MovedModuleFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, _MovedModuleFinder())
