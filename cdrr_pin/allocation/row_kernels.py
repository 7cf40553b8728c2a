"""The row solvers' compiled entry points (:func:`row_kernel`), and compiling the largest of
them in a second process while this one goes on (:func:`compile_in_background`).

With an empty kernel cache (the first run after an installation) the exact method's entry
point costs the most compile time (about 12 s of CPU, against about 15 s for every other
kernel of a paper run together), and numba compiles in one thread. On a machine with two or
more cores a second Python process compiles it into the shared cache while this process
compiles the rest; the first use of the kernel here then waits for that process and loads
the machine code from the cache. The code is the same either way: numba links a kernel
loaded from the cache exactly as one compiled in the process.

The second process starts before the first case of a run is built
(:func:`cdrr_pin.scenario.prepare.start_compiling_for`, called by the checks of
:func:`cdrr_pin.scenario.runner.prepare_checked`), or as soon as the allocator is built for a
case prepared on its own (:func:`cdrr_pin.sim.warmup.start_compiling`, called by
:func:`cdrr_pin.scenario.prepare.prepare`), so that it overlaps loading the robot, the
planning and the checks too. It ends with this process: killed at exit when no one waited for
it, and it stops by itself when this process dies without an exit (a watch on its parent). A
thread reaps it when it ends, so that it leaves no zombie when its kernel is never used here.
"""

from __future__ import annotations

import atexit
import functools
import os
import subprocess
import sys
import threading
from collections.abc import Callable
from typing import Any

import numpy as np

from cdrr_pin import _jit
from cdrr_pin._child import python_command, usable_cpus
from cdrr_pin.allocation._kernels import exact as _exact_k
from cdrr_pin.allocation._kernels import interval as _interval_k
from cdrr_pin.allocation._kernels import least_wrench_error as _lwe
from cdrr_pin.allocation._kernels import linalg as _linalg

BACKGROUND = frozenset({"exact_into", "exact_into_packed"})
"""The entry points worth a process of their own when they are not in the cache."""

_pending: dict[str, subprocess.Popen[bytes]] = {}  # name -> the process compiling it


def _parts(name: str) -> tuple[tuple[Callable[..., Any], tuple[Any, ...]], ...]:
    """Kernels that the exact method calls late in its body, with its argument types: this
    process compiles them while the other is busy with the active-set QP, so that the other
    finds them in the cache. Measured with ``benchmarks/bench_cold_start.py`` (the kernel
    table's totals per process): the least wrench error (about 3 s of CPU) evens the two
    processes' work out when the compile starts as a case is prepared; the active set's cold
    start too made this process the slower one, and both compiled the Newton system it shares
    with the QP."""
    if name not in BACKGROUND:
        return ()
    m2, v = np.empty((1, 1)), np.empty(1)
    return ((_lwe.least_wrench_error, (m2, v, v, v, v)),)


def _example(name: str) -> tuple[Callable[..., Any], tuple[Any, ...]]:
    """The kernel behind entry point ``name`` and example arguments of the row solvers' types."""
    m2, v = np.empty((1, 1)), np.empty(1)
    if name == "exact_into":
        return _exact_k.exact_into, (m2, v, v, v, v, v, v, True, 0, v)
    if name == "interval_into":
        return _interval_k.interval_into, (m2, v, v, v, v, v, True, v)
    if name == "inputs_ok":
        return _linalg.inputs_ok, (m2, v, 1.0)
    if name == "exact_into_packed":
        return _exact_k.exact_into_packed, (m2, v, m2, v, True, 0, v)
    raise KeyError(name)


@functools.cache
def row_kernel(name: str) -> Callable[..., Any]:
    """One of ``exact_into``, ``interval_into``, ``inputs_ok``, ``exact_into_packed``, compiled
    for the row solvers' types (or loaded from numba's cache), on its first use only.

    The row solvers pass only float64 C-contiguous arrays (A and τ checked by
    :func:`~cdrr_pin.allocation.base.checked_problem` or by ``Allocator.solve_into``, the
    bounds, weights and multipliers made by the allocator), so they call the kernels' machine
    code without numba's per-call type dispatch (see :func:`cdrr_pin._jit.compiled_for`):
    about 0.5 µs less per allocation. Each is compiled when an allocator first uses it, not
    all four at once: with a cold cache the exact method costs most of the compile time, and
    an allocator whose answers are all certified (OSQP) or in closed form (the interval
    method) may never need it. When :func:`compile_in_background` started a process for it,
    this waits for that process first (if it failed, the kernel compiles here).
    """
    fn, example = _example(name)
    process = _pending.get(name)
    if process is not None:
        # removed only once it ended: another thread binding the kernel meanwhile (a thread
        # pool of simulations, Dask's threads) waits too instead of compiling it a second time
        process.wait()
        _pending.pop(name, None)
    return _jit.compiled_for(fn, *example)


def compile_in_background(names: tuple[str, ...]) -> tuple[str, ...]:
    """Start a process compiling the :data:`BACKGROUND` entry points among ``names`` that are
    neither compiled here nor in the cache nor already being compiled (at most one process
    per call; none on a single core or without a writable cache).

    Returns the names among ``names`` that a process started by this call or an earlier one
    compiles and that :func:`row_kernel` has not bound yet: it waits for that process.
    """
    if usable_cpus() < 2:
        return ()
    with _starting:  # threads preparing cases at once (Dask's) start one process, not several
        todo = []
        for name in names:
            if name not in BACKGROUND or name in _pending:
                continue
            fn, example = _example(name)
            if _jit.cache_dir(fn) is None or _jit.is_cached(fn, *example):
                continue
            todo.append(name)
        started = bool(todo) and _spawn(tuple(todo))
    if started:
        _compile_parts(tuple(todo))
    return tuple(name for name in names if name in _pending)


_starting = threading.Lock()  # guards the check-and-start of compile_in_background


_CHILD = """import os, threading, time
# given, not read here: the parent may be gone before this line runs (on Windows a venv's
# python.exe is a launcher that starts this interpreter as its own child: watch the launcher)
parent = {parent} if os.name == "posix" else os.getppid()
def watch():  # the parent gone (killed, even by SIGKILL): stop compiling for nobody
    while os.getppid() == parent:
        time.sleep(0.5)
    os._exit(1)
threading.Thread(target=watch, daemon=True).start()
from cdrr_pin.allocation.row_kernels import row_kernel
for name in {names!r}:
    row_kernel(name)
"""
"""The background compile's program: run with this process's ``sys.path`` behind the folder
holding this ``cdrr_pin`` (:func:`cdrr_pin._child.python_command`: the same package, so the
same cache folder, also after a ``chdir`` that moved what a relative entry such as ``''``
finds), and a watch on its parent."""


def _spawn(todo: tuple[str, ...]) -> bool:
    """Start the process compiling ``todo`` and register it in ``_pending`` (False: none could
    be started)."""
    if not sys.executable:  # an embedded interpreter that cannot name itself
        return False
    try:
        process = subprocess.Popen(
            python_command(_CHILD.format(names=todo, parent=os.getpid())),
            env=_jit.cache_environment(_example(todo[0])[0]),  # this process's cache folder
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    except OSError:  # no process to be had: everything compiles here
        return False
    # reaped as soon as it ends, also when no one waits for it (a prepare() that failed in a
    # notebook): no zombie until this process exits; waiting twice is safe (Popen's lock)
    threading.Thread(target=process.wait, name="cdrr-pin compile reaper", daemon=True).start()
    _jit.notice_compiling()
    for name in todo:
        _pending[name] = process
    return True


def _compile_parts(todo: tuple[str, ...]) -> None:
    """Here, while the process compiles ``todo``: the kernels it would compile last."""
    for name in todo:
        for fn, example in _parts(name):
            _jit.compiled_for(fn, *example)


def _stop_pending() -> None:
    """At exit, end the compiles no one waited for (an error or an interruption before the
    first use): numba writes each cache entry whole (a temporary file, then a rename)."""
    for process in set(_pending.values()):
        process.kill()
        process.wait()
    _pending.clear()


atexit.register(_stop_pending)
# a forked child (multiprocessing's fork, os.fork) is not the parent of the parent's compile
# processes: it neither waits for them (a Popen copied while a thread of the parent waited on
# it holds its lock for good) nor kills them at its exit
os.register_at_fork(after_in_child=_pending.clear)
