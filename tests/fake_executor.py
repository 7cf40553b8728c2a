"""A fake executor whose tasks the test finishes: nothing runs in the background, each ``wait``
finishes the oldest task in flight (computing ``fn(arg)`` then), unless the test's hook
interrupts it first, so every moment of a loop that drives it is reached without timing."""

from __future__ import annotations

from collections.abc import Callable, Collection
from typing import Any

from cdrr_pin.executor import Executor


class Handle:
    def __init__(self, fn: Callable[[Any], Any], arg: Any) -> None:
        self.fn, self.arg = fn, arg
        self.done = False
        self.value: Any = None
        self.error: BaseException | None = None


class FakeExecutor(Executor):
    """Tasks finish one per ``wait``, oldest first; ``hook(ex, n_wait)`` runs before that."""

    def __init__(self, slots: int = 2, hook: Callable[[FakeExecutor, int], None] | None = None):
        self.slots = slots
        self.hook = hook
        self.handles: list[Handle] = []
        self.collected: set[int] = set()
        self.most_in_flight = 0
        self.waits = 0
        self.drained = 0
        self.reports: list[Any] = []
        self.abandoned = False
        self.closed = False
        self.cancelled: list[Handle] = []

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> Handle:
        h = Handle(fn, arg)
        self.handles.append(h)
        in_flight = len(self.handles) - len(self.collected)
        self.most_in_flight = max(self.most_in_flight, in_flight)
        return h

    def wait(self, handles: Collection[Any], timeout: float) -> tuple[set[Any], set[Any]]:
        self.waits += 1
        if self.hook is not None:
            self.hook(self, self.waits)
        oldest = next((h for h in self.handles if h in handles and not h.done), None)
        if oldest is not None:
            try:
                oldest.value = oldest.fn(oldest.arg)
            except Exception as exc:
                oldest.error = exc
            oldest.done = True
            self.reports.append(("done", oldest.arg))
        done = {h for h in handles if h.done}
        return done, set(handles) - done

    def result(self, handle: Handle) -> Any:
        self.collected.add(id(handle))
        if handle.error is not None:
            raise handle.error
        return handle.value

    def cancel(self, handles: Collection[Any]) -> None:
        self.cancelled.extend(handles)

    def drain(self) -> list[Any]:
        self.drained += 1
        out, self.reports = self.reports, []
        return out

    def close(self) -> None:
        self.closed = True

    def abandon(self) -> None:
        self.abandoned = True
