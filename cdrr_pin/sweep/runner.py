"""Run a sweep: submit the runs that have no record yet, store each one as it finishes.

The loop keeps ``executor.slots`` runs in flight and submits the next one when one finishes,
so the same loop drives a local pool and a Dask cluster, and an interruption (Ctrl-C,
SIGTERM) loses nothing: the runs in flight are finished and stored, then the sweep stops and
a rerun of the same command does the rest.
"""

from __future__ import annotations

import itertools
import os
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from cdrr_pin._lock import FolderLock
from cdrr_pin.executor import Executor, LocalExecutor
from cdrr_pin.progress import RunProgress
from cdrr_pin.scenario.prepare import prepare
from cdrr_pin.sweep.config import Sweep
from cdrr_pin.sweep.samples import sample_parameters
from cdrr_pin.sweep.store import ResultStore
from cdrr_pin.sweep.task import SweepTask, run_task, task_case, task_key, vary


class SweepProgress(RunProgress):
    """The sweep's display (:class:`~cdrr_pin.progress.RunProgress`): simulated seconds of the
    runs done, runs done and failed; a bar on a terminal, quiet otherwise.

    Args:
        total: Runs of the sweep.
        already: Runs stored before this call.
        stream: Default: stderr.
        label: Shown before the bar.
        duration: Simulated time of one run [s].
        enabled: Draw the bar; default: only when ``stream`` is a terminal.
        todo: Runs this call will do (default: all those not stored).
    """

    def __init__(
        self,
        total: int,
        already: int,
        stream: TextIO | None = None,
        label: str = "sweep",
        duration: float = 1.0,
        enabled: bool | None = None,
        todo: int | None = None,
    ) -> None:
        todo = max(total - already, 0) if todo is None else todo
        super().__init__(
            label,
            {f"#{i}": duration for i in range(todo)},
            stream=stream,
            enabled=enabled,
            already=already,
            total_cases=total,
        )
        self.total = total
        self.already = already
        self._next = 0

    def start(self, note: str) -> None:
        """Print the first line: what runs where (also when the bar is off)."""
        self.write(
            f"{self.label}: {self.total - self.already} of {self.total} runs to do "
            f"({self.already} already stored); {note}"
        )

    def update(self, record: dict[str, Any]) -> None:  # type: ignore[override]
        """Count one stored record."""
        key = f"#{self._next}"
        self._next += 1
        if key not in self.sizes:  # more records than announced: count them anyway
            self.sizes[key] = 0.0
            self.fractions[key] = 0.0
        self.finish(key, failed=record.get("status") != "ok")


@dataclass
class SweepOutcome:
    """What a call of :func:`run_sweep` did.

    Attributes:
        total: Runs of the sweep (samples × controllers).
        skipped: Runs that already had a record.
        executed: Keys of the runs submitted and stored by this call, in completion order.
        failed: Keys among ``executed`` whose run failed.
        interrupted: True when the call stopped on an interruption before finishing.
        wall: Wall time of the call [s].
        simulated: Simulated time of the executed runs [s].
    """

    total: int
    skipped: int
    executed: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    interrupted: bool = False
    wall: float = 0.0
    simulated: float = 0.0

    @property
    def complete(self) -> bool:
        """Every run of the sweep has a record."""
        return self.skipped + len(self.executed) == self.total


def _warm_up(sweep: Sweep) -> None:
    """Compile the simulation's kernels in this process for the sweep's controllers (the base
    scenario, each controller prepared once: :func:`~cdrr_pin.scenario.prepare.warm`), so that
    local workers load them from numba's cache instead of each compiling them. A base case that
    does not prepare is left to its runs, which record why they fail."""
    from cdrr_pin.errors import CdrrError
    from cdrr_pin.scenario.prepare import warm

    plans: dict[Any, Any] = {}  # one plan for all the controllers
    for label in sweep.controllers:
        task = SweepTask(sweep, 0, label, {})
        try:
            warm(prepare(vary(sweep, {}), task_case(task), sweep.allocator, plans=plans))
        except CdrrError:
            continue


def pending_tasks(sweep: Sweep, done: set[str]) -> Iterator[SweepTask]:
    """The runs without a record, sample by sample (every controller of sample i together),
    made one at a time as they are taken: ``--limit 1`` of 10⁶ samples draws one sample."""
    for i in range(sweep.samples):
        params: dict[str, float] | None = None
        for c in sweep.controllers:
            if task_key(i, c) in done:
                continue
            params = sample_parameters(sweep, i) if params is None else params
            yield SweepTask(sweep, i, c, params)


def stored_runs(sweep: Sweep, done: set[str]) -> int:
    """How many of the keys ``done`` name a run of ``sweep`` (without listing its runs)."""
    n = 0
    for key in done:
        index, _, controller = key.partition("_")
        if index.isdigit() and int(index) < sweep.samples and controller in sweep.controllers:
            n += task_key(int(index), controller) == key
    return n


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    executor: Executor | None = None,
    limit: int | None = None,
    progress: SweepProgress | bool = True,
    task_fn: Callable[[SweepTask], dict[str, Any]] = run_task,
    poll: float = 0.2,
) -> SweepOutcome:
    """Run the runs of ``sweep`` that ``out`` does not hold yet and store each record there.

    Args:
        sweep: The sweep definition.
        out: Output directory (created; refused if it holds another definition's results).
        executor: Where to run (default: a :class:`LocalExecutor` on all cores, closed after).
        limit: Run at most this many of the missing runs, then stop (a partial sweep; a
            rerun continues). None: all of them.
        progress: A display, True for the default one on stderr, False for none.
        task_fn: The function run per task (a picklable module-level function).
        poll: How often the loop wakes up to notice interruptions [s].

    Returns:
        What was run; ``outcome.interrupted`` when Ctrl-C/SIGTERM stopped it (the runs in
        flight were finished and stored first; a second interruption abandons them).

    Raises:
        OutputError: ``out`` is not usable (see :class:`ResultStore`), or another process is
            writing into it (:class:`~cdrr_pin._lock.FolderLock`).
    """
    with FolderLock(out, "sweep"):
        return _run_sweep(sweep, out, executor, limit, progress, task_fn, poll)


def _run_sweep(
    sweep: Sweep,
    out: str | Path,
    executor: Executor | None,
    limit: int | None,
    progress: SweepProgress | bool,
    task_fn: Callable[[SweepTask], dict[str, Any]],
    poll: float,
) -> SweepOutcome:
    started = time.perf_counter()
    store = ResultStore(out, sweep)
    for line in store.report():
        print(f"{sweep.name}: {line}", file=sys.stderr, flush=True)
    done = store.done()
    outcome = SweepOutcome(total=sweep.total, skipped=stored_runs(sweep, done))
    todo = sweep.total - outcome.skipped
    if limit is not None:
        todo = min(todo, max(limit, 0))
    own = executor is None
    bar: SweepProgress | None
    if isinstance(progress, SweepProgress):
        bar = progress
    elif progress:
        bar = SweepProgress(
            sweep.total, outcome.skipped, label=sweep.name, duration=sweep.duration, todo=todo
        )
    else:
        bar = None
    if not todo:
        if bar is not None:
            print(
                f"{sweep.name}: nothing to do, {outcome.skipped} of {sweep.total} runs "
                "already stored",
                file=bar.stream,
                flush=True,
            )
            bar.close()
        outcome.wall = time.perf_counter() - started
        return outcome
    _warm_up(sweep)
    ex = LocalExecutor(min(todo, os.cpu_count() or 1)) if executor is None else executor
    if bar is not None:
        bar.start(ex.describe())

    def store_done(finished: set[Any], running: dict[Any, SweepTask]) -> None:
        for h in finished:
            task = running.pop(h)
            # run_task turns every failure of a run into a record; an exception here is the
            # infrastructure's (a worker died, the cluster went away): stop, store nothing.
            record = ex.result(h)
            store.write(record)
            outcome.executed.append(task.key)
            outcome.simulated += float(record.get("simulated", 0.0))
            if record.get("status") != "ok":
                outcome.failed.append(task.key)
            if bar is not None:
                bar.update(record)

    running: dict[Any, SweepTask] = {}
    queue = itertools.islice(pending_tasks(sweep, done), todo)  # made as they are submitted
    more = True
    try:
        try:
            while more or running:
                while more and len(running) < ex.slots:
                    task = next(queue, None)
                    if task is None:
                        more = False
                        break
                    running[ex.submit(task_fn, task)] = task
                if not running:
                    break
                finished, _ = ex.wait(list(running), timeout=poll)
                store_done(finished, running)
        except KeyboardInterrupt:
            outcome.interrupted = True
            if bar is not None:
                bar.close()
            if running:
                print(
                    f"interrupted: finishing the {len(running)} running run(s) (interrupt "
                    "again to abandon them)",
                    file=sys.stderr,
                    flush=True,
                )
            while running:
                finished, _ = ex.wait(list(running), timeout=poll)
                store_done(finished, running)
    except KeyboardInterrupt:
        outcome.interrupted = True
        ex.abandon()
    finally:
        if own:
            ex.close()
        if bar is not None and not outcome.interrupted:
            bar.close()
    outcome.wall = time.perf_counter() - started
    return outcome
