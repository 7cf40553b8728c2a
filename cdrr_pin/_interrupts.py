"""Ctrl-C and SIGTERM as one KeyboardInterrupt, never lost inside the kernels' compilation.

Python raises a signal's KeyboardInterrupt at the next bytecode of the main thread, wherever
that is. While numba compiles a kernel, that can be a Python callback called from C through
ctypes (llvmlite's object-cache notification): ctypes prints "Exception ignored" and swallows
it. The interrupt is lost, and numba then fails with "no compiled object yet" because the
callback did not finish. Inside :func:`interruptible` a signal that arrives while the main
thread holds numba's compiler lock is therefore not raised there: it is noted, and raised as
soon as the outermost compilation releases the lock (at most one kernel's compilation later,
with numba's cache complete). Everywhere else it is raised at once, as before. If it is raised
inside another callback whose exceptions Python ignores (a weakref callback of the import
system's module locks, a ``__del__``, a garbage-collector callback: Python reports them to
``sys.unraisablehook`` and goes on), the block's hook takes it back without a word and sends
the signal again a moment later (:data:`AGAIN_AFTER`), so that it acts outside that callback.

:func:`signals_held` holds SIGINT and SIGTERM back for a few file renames that must finish
together, and delivers them after. It works at the level of Python's handlers, not of the
thread's signal mask: a signal sent to the process is taken by any thread that does not block
it (numpy's BLAS threads, Dask's, tqdm's), so blocking it in the main thread alone does not
hold it.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
from collections.abc import Iterator
from types import FrameType
from typing import Any

from numba.core import event
from numba.core.compiler_lock import global_compiler_lock

_LOCK_EVENT = "numba:compiler_lock"

AGAIN_AFTER = 0.01
"""How long after an ignored interrupt its signal is sent again [s] (the callback that
ignored it has ended by then)."""


class _Deferred:
    """The signal handler and the numba listener of one :func:`interruptible` block."""

    def __init__(self) -> None:
        self.pending = False
        # the id of the last interrupt raised (not the exception: its traceback would keep
        # the frames it went through alive) and its signal
        self.raised: list[tuple[int, int]] = []

    def handler(self, signum: int, frame: FrameType | None) -> None:
        if global_compiler_lock.is_locked():  # the main thread is compiling (signals run there)
            self.pending = True
            return
        exc = KeyboardInterrupt()
        self.raised[:] = [(id(exc), signum)]
        raise exc

    def unraisable(self, unraisable: Any, previous: Any) -> None:
        """``sys.unraisablehook``: an interrupt of ours raised where Python ignores exceptions
        is sent again (its signal), silently; anything else goes to the previous hook."""
        for ident, signum in self.raised:
            if (
                isinstance(unraisable.exc_value, KeyboardInterrupt)
                and id(unraisable.exc_value) == ident
            ):
                self.raised.clear()
                # from another thread, a moment later: raised here, the handler would run
                # inside this hook, whose exceptions Python ignores too
                again = threading.Timer(AGAIN_AFTER, os.kill, (os.getpid(), signum))
                again.daemon = True
                again.start()
                return
        previous(unraisable)

    def released(self) -> None:
        """numba released its compiler lock: deliver a noted signal after the outermost one."""
        if (
            self.pending
            and threading.current_thread() is threading.main_thread()
            and not global_compiler_lock.is_locked()
        ):
            self.pending = False
            raise KeyboardInterrupt


class _Listener(event.Listener):
    def __init__(self, deferred: _Deferred) -> None:
        self.deferred = deferred

    def on_start(self, ev: Any) -> None:
        pass

    def on_end(self, ev: Any) -> None:
        self.deferred.released()


@contextlib.contextmanager
def interruptible() -> Iterator[None]:
    """Inside the block, SIGTERM stops like Ctrl-C (a KeyboardInterrupt), and neither is lost
    during a kernel's compilation (see the module docstring). Main thread only; nestable. A
    SIGINT that the process ignores (started in the background) stays ignored."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    deferred = _Deferred()
    listener = _Listener(deferred)
    event.register(_LOCK_EVENT, listener)
    previous_hook = sys.unraisablehook
    sys.unraisablehook = lambda u: deferred.unraisable(u, previous_hook)
    previous_term = signal.signal(signal.SIGTERM, deferred.handler)
    previous_int = signal.getsignal(signal.SIGINT)
    outer = isinstance(getattr(previous_int, "__self__", None), _Deferred)
    if previous_int is signal.default_int_handler or outer:
        signal.signal(signal.SIGINT, deferred.handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous_term)
        signal.signal(signal.SIGINT, previous_int)
        sys.unraisablehook = previous_hook
        event.unregister(_LOCK_EVENT, listener)


@contextlib.contextmanager
def signals_held() -> Iterator[None]:
    """Inside the block, SIGINT and SIGTERM are noted instead of acted on; on leaving it, the
    handlers in place before are restored and a noted signal is raised again, so it acts
    then (a KeyboardInterrupt, or the process's default end on SIGTERM). Main thread only
    (elsewhere the block runs unprotected: Python's handlers run in the main thread); a
    signal the process ignores stays ignored."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    noted: list[int] = []

    def note(signum: int, frame: FrameType | None) -> None:
        noted.append(signum)

    previous: dict[signal.Signals, Any] = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        old = signal.getsignal(sig)
        if old is not signal.SIG_IGN:
            previous[sig] = signal.signal(sig, note)
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        for signum in dict.fromkeys(noted):  # each once, in the order they came
            signal.raise_signal(signum)
