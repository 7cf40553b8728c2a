"""Drive an executor: keep tasks in flight, hand back results and progress, apply a policy.

``run`` / ``reproduce`` (:func:`cdrr_pin.scenario.runner.run_tasks`), ``sweep``
(:func:`cdrr_pin.sweep.runner.run_sweep`) and ``workspace``
(:func:`cdrr_pin.workspace.maps.workspace_map`) all run their tasks through :func:`drive`::

    drive(ex, ((fn, arg, key) for ...), on_result=store, in_flight=ex.slots,
          on_progress=bar_update, interrupt="finish")

Tasks are taken from the iterable only when there is room for them (at most ``in_flight``
submitted and not yet handed back), so a lazy iterable of 10⁶ tasks makes one task per free
slot. An interruption (``KeyboardInterrupt``: Ctrl-C, or SIGTERM inside
:func:`cdrr_pin._interrupts.interruptible`) is handled by the policy:

``"abandon"``
    The executor is abandoned at once (:meth:`~cdrr_pin.executor.Executor.abandon`: local workers
    killed) and the interrupt is re-raised. ``run`` and ``workspace`` do this: their outputs
    are written only when every task is done.
``"finish"``
    No task is submitted any more; the tasks in flight are waited for and handed back as usual
    (``on_interrupt`` says how many first), then :func:`drive` returns ``True``. A second
    interrupt abandons them (and :func:`drive` still returns ``True``). The sweep does this:
    each record it stores is kept, and a rerun does the rest.

Any other exception (a task's, re-raised by :meth:`~cdrr_pin.executor.Executor.result`, or a
callback's) abandons the executor and is re-raised, under either policy.

Only an executor that the caller of :func:`drive` made itself is abandoned (``owned=True``,
the default). One it was given (``owned=False``: ``workspace_map(executor=ex)``, or ``run``
and ``sweep`` given an executor) belongs to someone else, who may use it again: where the
executor would be abandoned, the tasks of this call that have not been handed back are
cancelled instead (:meth:`~cdrr_pin.executor.Executor.cancel`: the queued ones do not start,
the running ones finish and are not read) and the exception is re-raised, a second
interruption under ``"finish"`` included, so that the owner decides (the executor's ``with``
block abandons it on its way out). The executor stays open and usable.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING, Any, Literal, TypeVar

from cdrr_pin.errors import InvalidArgument

if TYPE_CHECKING:  # the executors' module (subprocess, asyncio) is imported by whoever makes one
    from cdrr_pin.executor import Executor

K = TypeVar("K")

Policy = Literal["abandon", "finish"]
POLICIES: tuple[Policy, ...] = ("abandon", "finish")


def drive(
    ex: Executor,
    tasks: Iterable[tuple[Callable[[Any], Any], Any, K]],
    on_result: Callable[[K, Any], None],
    *,
    in_flight: int | None = None,
    on_progress: Callable[[Any], None] | None = None,
    interrupt: Policy = "abandon",
    on_interrupt: Callable[[int], None] | None = None,
    poll: float = 0.2,
    owned: bool = True,
) -> bool:
    """Run every ``fn(arg)`` of ``tasks`` on ``ex``; call ``on_result(key, value)`` as each ends.

    Args:
        ex: Where the tasks run (not closed here: its owner closes it).
        tasks: ``(fn, arg, key)`` of each task (``fn`` picklable, module level), taken lazily.
        on_result: Called in this process with the task's key and value, in completion order.
        in_flight: Most tasks submitted and not handed back yet (default: ``ex.slots``; give
            the number of tasks to submit them all at once).
        on_progress: Called with each item the tasks report
            (:func:`cdrr_pin.reporting.report`), before the results of the same wake-up; None:
            the executor's progress queue is not read.
        interrupt: What an interruption does, ``"abandon"`` or ``"finish"`` (module docstring).
        on_interrupt: Under ``"finish"``, called once with the number of tasks in flight when
            the first interruption arrives (to close a display and say what happens).
        poll: How long one wait lasts at most [s] (how soon an interruption is noticed).
        owned: Whether the caller made ``ex`` (it may be abandoned); False: ``ex`` is someone
            else's, and this call's tasks are cancelled instead (module docstring).

    Returns:
        True when an interruption stopped the submissions (``"finish"`` only), else False.

    Raises:
        KeyboardInterrupt: Under ``"abandon"``, after abandoning the executor (``owned``) or
            cancelling this call's tasks (not ``owned``); under ``"finish"``, a second
            interruption when not ``owned``.
        InvalidArgument: An unknown policy or ``in_flight`` < 1.
    """
    if interrupt not in POLICIES:
        raise InvalidArgument(f"interrupt policy must be one of {POLICIES}, got {interrupt!r}")
    bound = ex.slots if in_flight is None else in_flight
    if isinstance(bound, bool) or not isinstance(bound, int) or bound < 1:
        raise InvalidArgument(f"in_flight must be an integer >= 1, got {in_flight!r}")
    running: dict[Any, K] = {}
    source = iter(tasks)
    try:
        try:
            while True:
                while len(running) < bound:
                    task = next(source, None)
                    if task is None:
                        bound = 0  # the source is exhausted: never ask it again
                        break
                    fn, arg, key = task
                    running[ex.submit(fn, arg)] = key
                if not running:
                    return False
                _step(ex, running, on_result, on_progress, poll)
        except KeyboardInterrupt:
            if interrupt == "abandon":
                raise
            if on_interrupt is not None:
                on_interrupt(len(running))
            while running:
                _step(ex, running, on_result, on_progress, poll)
            return True
    except KeyboardInterrupt:
        _give_up(ex, running, owned)
        if interrupt == "abandon" or not owned:
            raise
        return True  # the second interruption, while the tasks in flight were finishing
    except BaseException:
        _give_up(ex, running, owned)
        raise


def _give_up(ex: Executor, running: dict[Any, K], owned: bool) -> None:
    """Abandon an executor of our own; cancel our tasks on someone else's (best effort: an
    executor that cannot cancel them any more leaves them to its owner)."""
    if owned:
        ex.abandon()
        return
    with contextlib.suppress(OSError):  # a cluster gone: its owner learns it on its own call
        ex.cancel(list(running))
    running.clear()


def _step(
    ex: Executor,
    running: dict[Any, K],
    on_result: Callable[[K, Any], None],
    on_progress: Callable[[Any], None] | None,
    poll: float,
) -> None:
    """One wake-up: wait for a task, route the progress reported, hand back what finished."""
    finished, _ = ex.wait(list(running), timeout=poll)
    if on_progress is not None:
        for item in ex.drain():
            on_progress(item)
    for h in finished:
        key = running.pop(h)
        on_result(key, ex.result(h))
