"""Compile every kernel of a simulation step before the clock starts (:func:`warm_up`), and
the loop's calls of the controller and the allocator (:func:`observer`, ``_solve_into``).

Moved out of :mod:`cdrr_pin.sim.loop` (which re-exports ``warm_up``) to keep the loop's module
to the loop.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.allocation.result import AllocationRecord
from cdrr_pin.allocation.row_kernels import compile_in_background
from cdrr_pin.sim._kernels import applied_into as _applied_into
from cdrr_pin.sim._kernels import finish_into as _finish_into
from cdrr_pin.sim._kernels import stage_into as _stage_into

if TYPE_CHECKING:
    from cdrr_pin.allocation import Allocator
    from cdrr_pin.control import Controller
    from cdrr_pin.model.robot import CableRobot


def warm_up(
    controller: Controller,
    allocator: Allocator,
    robot: CableRobot,
    q0: FloatArray,
    v0: FloatArray | None = None,
) -> None:
    """Run every compiled kernel of a simulation step once, on throw-away arrays.

    numba compiles a kernel on its first call in a process (about 30 s of CPU for a paper run's
    kernels with an empty cache, tens of ms to load them from the cache): this takes that cost
    out of a timed run, and, called in a parent process before a pool is started, lets the
    workers load the kernels from the cache instead of compiling them each. Only the row
    kernels the allocator may call are compiled (``Allocator.row_kernels``); the exact method,
    when it is not cached, compiles in a second process meanwhile
    (:func:`cdrr_pin.allocation.row_kernels.compile_in_background`). The controller and the
    allocator are reset afterwards.
    """
    n, m = robot.nv, robot.ncables
    v0 = np.zeros(n) if v0 is None else v0
    a_mat = np.empty((n, m))
    robot.cable_geometry.structure_into(robot.model, robot.model.createData(), q0, a_mat)
    zeros = np.zeros(n)
    # the reference as a planner gives it (read-only rows): numba compiles per array type
    ref = np.array([q0, zeros, zeros])
    ref.setflags(write=False)
    # the row kernels this allocator may call, fallbacks too: a step may need them, and a
    # pool's workers then load them from the cache (only these: each costs seconds to compile)
    fields = _row_kernels(allocator)
    # not in the cache, the exact method compiles in a second process meanwhile (the
    # allocator's first use of it waits for that process; see allocation.row_kernels)
    background = {"_" + k for k in compile_in_background(tuple(f[1:] for f in fields))}
    for name in fields:
        if name not in background:
            getattr(allocator, name)
    # two rows: the tensions are then a strided view, the loop's array type (numba compiles
    # per type; a one-row view is C-contiguous, a type the loop never passes)
    record = AllocationRecord(2, m)
    states = np.zeros((1, n))
    _applied_into(a_mat, record.tensions, 0, np.zeros((1, m)), 0, True, states)
    b = np.zeros((6, n))
    coef = np.zeros((2, 6))
    _stage_into(coef, b, 2, zeros, np.empty(n), np.empty(n))
    _finish_into(coef, b, zeros, states, np.zeros((1, n)), 0)
    try:
        tau = controller.torque(0.0, q0, v0, ref[0], ref[1], ref[2])
        _solve_into(allocator)(a_mat, np.asarray(tau, dtype=np.float64), record, 0)
    finally:
        controller.reset()
        allocator.reset()
    # bound here if the first solve did not need them (not on the way out of an interrupt:
    # binding waits for the background compile)
    for name in background:
        getattr(allocator, name)


def _row_kernels(allocator: Any) -> tuple[str, ...]:
    """The allocator's row kernels (``Allocator.row_kernels``; none for one without it)."""
    kernels = getattr(allocator, "row_kernels", None)
    return tuple(kernels()) if kernels is not None else ()


def start_compiling(allocator: Allocator) -> None:
    """Start compiling the allocator's largest row kernels in a second process now, when they
    are not in the cache (:func:`~cdrr_pin.allocation.row_kernels.compile_in_background`), so
    that the compile overlaps whatever this process does before its :func:`warm_up` (planning,
    checks): called as soon as a case's allocator is built, and before any case is built by
    :func:`cdrr_pin.scenario.prepare.start_compiling_for`. Nothing when they are cached."""
    compile_in_background(tuple(f[1:] for f in _row_kernels(allocator)))


def observer(controller: Controller) -> Callable[[FloatArray, FloatArray], None] | None:
    """The controller's ``observe``, or None when its class keeps the base class's no-op."""
    from cdrr_pin.control.base import Controller as Base

    if getattr(type(controller), "observe", Base.observe) is Base.observe:
        return None
    return controller.observe  # type: ignore[no-any-return,unused-ignore]


def _solve_into(
    allocator: Any,
) -> Callable[[FloatArray, FloatArray, AllocationRecord, int], None]:
    """The allocator's ``solve_into``, or an adapter for one that only has ``solve``."""
    method = getattr(allocator, "solve_into", None)
    if method is not None:
        return method  # type: ignore[no-any-return,unused-ignore]

    def solve_into(A: FloatArray, tau: FloatArray, record: AllocationRecord, k: int) -> None:
        record.write(k, allocator.solve(A, tau))

    return solve_into
