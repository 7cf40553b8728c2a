"""The executor driver (:func:`cdrr_pin.drive.drive`) on a fake executor whose tasks the test
controls, and the one progress display's counts (:class:`cdrr_pin.progress.RunProgress`).

The fake (``tests/fake_executor.py``) runs nothing in the background: each ``wait`` finishes
the oldest task in flight (computing ``fn(arg)`` then), unless the test's hook interrupts it
first, so every moment of the driver's loop is reached without timing.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from typing import Any

import pytest
from fake_executor import FakeExecutor

from cdrr_pin.drive import drive
from cdrr_pin.errors import InvalidArgument
from cdrr_pin.progress import RunProgress


def square(x: int) -> int:
    return x * x


def fails(x: int) -> int:
    raise ValueError(f"task {x} failed")


class Source:
    """A lazy task list that records how many tasks were taken."""

    def __init__(self, n: int, fn: Callable[[int], int] = square) -> None:
        self.n, self.fn, self.taken = n, fn, 0

    def __iter__(self):
        for i in range(self.n):
            self.taken += 1
            yield self.fn, i, f"k{i}"


def interrupt_at(*n_waits: int) -> Callable[[FakeExecutor, int], None]:
    """A hook that interrupts at each of these waits (1 = the first)."""

    def hook(ex: FakeExecutor, waits: int) -> None:
        if waits in n_waits:
            raise KeyboardInterrupt

    return hook


def test_every_result_is_handed_back_with_its_key_and_the_bound_is_honoured():
    ex = FakeExecutor(slots=3)
    src = Source(10)
    got: dict[str, int] = {}
    assert drive(ex, src, lambda k, v: got.__setitem__(k, v)) is False
    assert got == {f"k{i}": i * i for i in range(10)}
    assert ex.most_in_flight == 3  # ex.slots by default
    assert not ex.abandoned and not ex.closed  # the owner closes it, not the driver
    ex = FakeExecutor(slots=3)
    drive(ex, Source(10), lambda k, v: None, in_flight=10)  # run: all submitted at once
    assert ex.most_in_flight == 10


def test_the_lazy_source_is_read_only_when_a_slot_is_free():
    ex = FakeExecutor(slots=2)
    src = Source(1000)
    seen: list[tuple[int, int]] = []  # (results handed back, tasks taken) at each result

    def on_result(key: str, value: int) -> None:
        seen.append((len(seen) + 1, src.taken))
        if len(seen) == 3:
            raise KeyboardInterrupt

    assert drive(ex, src, on_result, interrupt="finish") is True
    # the k-th result arrives with k + 1 tasks taken (2 in flight, one freed by the k-th)
    assert seen[:3] == [(1, 2), (2, 3), (3, 4)]
    assert src.taken == 4 and len(seen) == 4  # the one in flight at the interrupt was finished


def test_abandon_kills_at_once_and_reraises_with_tasks_in_flight():
    ex = FakeExecutor(slots=2, hook=interrupt_at(3))
    got: list[str] = []
    with pytest.raises(KeyboardInterrupt):
        drive(ex, Source(6), lambda k, v: got.append(k), interrupt="abandon")
    assert ex.abandoned
    assert got == ["k0", "k1"]  # the two waits before the interrupt; k2, k3 were in flight
    assert len(ex.handles) == 4  # nothing submitted after it


def test_finish_keeps_what_is_in_flight_and_submits_nothing_more():
    ex = FakeExecutor(slots=2, hook=interrupt_at(3))
    got: list[str] = []
    told: list[int] = []
    interrupted = drive(
        ex, Source(6), lambda k, v: got.append(k), interrupt="finish", on_interrupt=told.append
    )
    assert interrupted is True and not ex.abandoned
    assert told == [2]  # k2 and k3 were running
    assert got == ["k0", "k1", "k2", "k3"] and len(ex.handles) == 4


def test_finish_abandons_on_a_second_interrupt():
    ex = FakeExecutor(slots=2, hook=interrupt_at(2, 3))
    got: list[str] = []
    assert drive(ex, Source(6), lambda k, v: got.append(k), interrupt="finish") is True
    assert ex.abandoned and got == ["k0"]  # k1 and k2 were given up


@pytest.mark.parametrize("policy", ["abandon", "finish"])
def test_a_task_exception_abandons_and_is_reraised(policy):
    ex = FakeExecutor(slots=2)
    got: list[str] = []
    with pytest.raises(ValueError, match="task 0 failed"):
        drive(ex, Source(5, fails), lambda k, v: got.append(k), interrupt=policy)
    assert ex.abandoned and got == []


def test_a_callback_exception_abandons_and_is_reraised():
    ex = FakeExecutor(slots=2)

    def on_result(key: str, value: int) -> None:
        raise OSError(f"cannot store {key}")

    with pytest.raises(OSError, match="cannot store k0"):
        drive(ex, Source(5), on_result, interrupt="finish")
    assert ex.abandoned


@pytest.mark.parametrize("policy", ["abandon", "finish"])
def test_a_task_exception_on_someone_elses_executor_cancels_ours_and_leaves_it_usable(policy):
    ex = FakeExecutor(slots=3)
    with pytest.raises(ValueError, match="task 0 failed"):
        drive(ex, Source(5, fails), lambda k, v: None, interrupt=policy, owned=False)
    assert not ex.abandoned and not ex.closed
    assert ex.cancelled == ex.handles[1:3]  # k1 and k2 were in flight, k3 and k4 never sent
    got: dict[str, int] = {}
    assert drive(ex, Source(4), lambda k, v: got.__setitem__(k, v), owned=False) is False
    assert got == {f"k{i}": i * i for i in range(4)}  # the next call runs on it as before


def test_an_interrupt_on_someone_elses_executor_cancels_ours_and_is_reraised():
    ex = FakeExecutor(slots=2, hook=interrupt_at(3))
    got: list[str] = []
    with pytest.raises(KeyboardInterrupt):
        drive(ex, Source(6), lambda k, v: got.append(k), interrupt="abandon", owned=False)
    assert not ex.abandoned and got == ["k0", "k1"]
    assert ex.cancelled == ex.handles[2:4]  # k2 and k3, in flight at the interrupt


def test_a_second_interrupt_on_someone_elses_executor_is_reraised_for_its_owner():
    ex = FakeExecutor(slots=2, hook=interrupt_at(2, 3))
    got: list[str] = []
    with pytest.raises(KeyboardInterrupt):  # the owner decides whether to abandon it
        drive(ex, Source(6), lambda k, v: got.append(k), interrupt="finish", owned=False)
    assert not ex.abandoned and got == ["k0"]
    assert ex.cancelled == ex.handles[1:3]  # k1 and k2 were given up


def test_progress_items_are_routed_before_the_results_of_the_same_wake_up():
    ex = FakeExecutor(slots=2)
    events: list[tuple[str, Any]] = []
    drive(
        ex,
        Source(3),
        lambda k, v: events.append(("result", k)),
        on_progress=lambda item: events.append(("progress", item)),
    )
    assert events == [
        ("progress", ("done", 0)),
        ("result", "k0"),
        ("progress", ("done", 1)),
        ("result", "k1"),
        ("progress", ("done", 2)),
        ("result", "k2"),
    ]
    quiet = FakeExecutor(slots=2)
    drive(quiet, Source(3), lambda k, v: None)
    assert quiet.drained == 0  # nobody listens: the progress queue is not read


def test_an_empty_source_submits_nothing_and_bad_arguments_are_refused():
    ex = FakeExecutor()
    assert drive(ex, [], lambda k, v: None) is False and ex.waits == 0
    with pytest.raises(InvalidArgument, match="interrupt policy must be one of"):
        drive(ex, [], lambda k, v: None, interrupt="ignore")  # type: ignore[arg-type]
    with pytest.raises(InvalidArgument, match="in_flight must be an integer >= 1, got 0"):
        drive(ex, [], lambda k, v: None, in_flight=0)


# --- the display ----------------------------------------------------------------------------


def test_display_counts_work_in_its_unit_and_items_done_and_failed():
    stream = io.StringIO()
    bar = RunProgress("runs", {"a": 0.5, "b": 1.5}, stream=stream, enabled=True, already=3)
    bar.update("a", 0.5)  # 0.25 s of 2 s
    assert bar.processed == pytest.approx(0.25) and bar.done == 3
    bar.update("a", 0.2)  # progress never goes back
    assert bar.processed == pytest.approx(0.25)
    bar.finish("a")
    bar.finish("b", failed=True)
    bar.finish("late")  # not announced: one more item, no work
    bar.close()
    assert (bar.processed, bar.done, bar.failed) == (pytest.approx(2.0), 6, 1)
    last = stream.getvalue().split("\r")[-1]
    assert "2.0/2.0 sim s" in last and "6/5 cases, 1 failed" in last and "100%" in last


def test_display_in_another_unit_prints_a_line_per_tenth_off_a_terminal():
    stream = io.StringIO()
    bar = RunProgress("map", {"map": 1000}, stream=stream, unit="configurations", items=None,
                      digits=0, lines=10)  # fmt: skip
    for done in (50, 120, 130, 990, 1000):
        bar.update("map", done / 1000)
    bar.close()
    lines = stream.getvalue().splitlines()
    # a line when first moved, then on entering each new tenth: 0.05, 0.12, 0.99, 1.0
    assert [line.split(" (")[0] for line in lines] == [
        "map: 50/1000 configurations",
        "map: 120/1000 configurations",
        "map: 990/1000 configurations",
        "map: 1000/1000 configurations",
    ]
    quiet = io.StringIO()
    bar = RunProgress("runs", {"a": 1.0}, stream=quiet)  # no lines asked: quiet off a terminal
    bar.update("a", 0.5)
    bar.finish("a")
    bar.close()
    assert quiet.getvalue() == ""


def test_the_bar_never_passes_its_total_by_a_float_sum(recwarn):
    """0.1 + 0.2 > 0.3 in floats: the bar's steps summed past its total and tqdm warned
    ("clamping frac to range [0, 1]") at the end of a run on a Dask cluster."""

    class Terminal(io.StringIO):
        def isatty(self) -> bool:
            return True

    sizes = {"a": 0.1, "b": 0.2}
    assert sum(sizes.values()) != round(sum(sizes.values()), 6)  # the float excess is there
    bar = RunProgress("run", sizes, stream=Terminal())
    for key in ("a", "b"):
        bar.update(key, 0.5)
        bar.finish(key)
    bar.close()
    assert bar.processed == pytest.approx(0.3)
    assert not [w for w in recwarn if "clamping" in str(w.message)]
