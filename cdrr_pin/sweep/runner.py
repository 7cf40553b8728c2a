"""Run a sweep: submit the runs that have no record yet, store each one as it finishes.

The loop (:func:`cdrr_pin.drive.drive`) keeps ``executor.slots`` runs in flight and submits
the next one when one finishes, so the same loop drives a local pool and a Dask cluster, and
an interruption (Ctrl-C, SIGTERM) loses nothing (the ``"finish"`` policy): the runs in flight
are finished and stored, then the sweep stops and a rerun of the same command does the rest.
"""

from __future__ import annotations

import itertools
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cdrr_pin._interrupts import signals_held
from cdrr_pin._lock import FolderLock
from cdrr_pin._moved import moved_getattr
from cdrr_pin.drive import drive
from cdrr_pin.executor import Executor, LocalExecutor, pool_size
from cdrr_pin.progress import RunProgress
from cdrr_pin.sweep.config import Sweep
from cdrr_pin.sweep.samples import sample_parameters
from cdrr_pin.sweep.store import ResultStore
from cdrr_pin.sweep.task import SweepTask, prepare_task, run_task, task_key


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
    """Prepare the base case of each of the sweep's controllers once in this process
    (:func:`~cdrr_pin.scenario.prepare.prepare`, which plans the motion once for all of them)
    and compile its kernels (:func:`~cdrr_pin.scenario.prepare.warm`), so that local workers
    load them from numba's cache instead of each compiling them. A base case that does not
    prepare is left to its runs, which record why they fail."""
    from cdrr_pin.errors import CdrrError
    from cdrr_pin.scenario.prepare import warm

    for label in sweep.controllers:
        try:
            prepared = prepare_task(SweepTask(sweep, 0, label, {}))
        except CdrrError:
            continue
        warm(prepared)


def _missing(sweep: Sweep, done: set[str]) -> Iterator[tuple[int, str]]:
    """(sample, controller) of each run without a record, sample by sample."""
    for i in range(sweep.samples):
        for c in sweep.controllers:
            if task_key(i, c) not in done:
                yield i, c


def pending_tasks(sweep: Sweep, done: set[str]) -> Iterator[SweepTask]:
    """The runs without a record, sample by sample (every controller of sample i together),
    made one at a time as they are taken: ``--limit 1`` of 10⁶ samples draws one sample."""
    drawn: tuple[int, dict[str, float]] | None = None
    for i, c in _missing(sweep, done):
        if drawn is None or drawn[0] != i:
            drawn = (i, sample_parameters(sweep, i))
        yield SweepTask(sweep, i, c, drawn[1])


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
    progress: RunProgress | bool = True,
    task_fn: Callable[[SweepTask], dict[str, Any]] = run_task,
    poll: float = 0.2,
) -> SweepOutcome:
    """Run the runs of ``sweep`` that ``out`` does not hold yet and store each record there.

    Args:
        sweep: The sweep definition.
        out: Output directory (created; refused if it holds another definition's results).
        executor: Where to run (default: a :class:`LocalExecutor`, one process per usable
            CPU, closed after).
        limit: Run at most this many of the missing runs, then stop (a partial sweep; a
            rerun continues). None: all of them.
        progress: A display (its items are the runs, by key), True for the default one on
            stderr (simulated seconds of the runs done, runs done and failed), False for none.
        task_fn: The function run per task (a picklable module-level function).
        poll: How often the loop wakes up to notice interruptions [s].

    Returns:
        What was run; ``outcome.interrupted`` when Ctrl-C/SIGTERM stopped it (the runs in
        flight were finished and stored first; a second interruption abandons them, or, on a
        given ``executor``, cancels them and is re-raised: the executor's owner decides).

    Raises:
        KeyboardInterrupt: A second interruption, on a given ``executor``.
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
    progress: RunProgress | bool,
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
    bar: RunProgress | None
    if isinstance(progress, RunProgress):
        bar = progress
    elif progress:
        keys = itertools.islice(itertools.starmap(task_key, _missing(sweep, done)), todo)
        bar = RunProgress(
            sweep.name,
            dict.fromkeys(keys, sweep.duration),
            already=outcome.skipped,
            total_cases=sweep.total,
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
    ex = LocalExecutor(pool_size(todo)) if executor is None else executor
    if bar is not None:  # the first line, also when the bar is off: what runs where
        bar.write(
            f"{bar.label}: {sweep.total - outcome.skipped} of {sweep.total} runs to do "
            f"({outcome.skipped} already stored); {ex.describe()}"
        )

    def store_done(task: SweepTask, record: dict[str, Any]) -> None:
        # run_task turns every failure of a run into a record; an exception from the executor
        # is the infrastructure's (a worker died, the cluster went away): stop, store nothing.
        # A Ctrl-C while a record is stored and counted acts after: the finished run is kept.
        with signals_held():
            store.write(record)
            outcome.executed.append(task.key)
            outcome.simulated += float(record.get("simulated", 0.0))
            failed = record.get("status") != "ok"
            if failed:
                outcome.failed.append(task.key)
            if bar is not None:
                bar.finish(task.key, failed=failed)

    def finishing(running: int) -> None:
        if bar is not None:
            bar.close()
        if running:
            print(
                f"interrupted: finishing the {running} running run(s) (interrupt "
                "again to abandon them)",
                file=sys.stderr,
                flush=True,
            )

    queue = itertools.islice(pending_tasks(sweep, done), todo)  # made as they are submitted
    try:
        outcome.interrupted = drive(
            ex,
            ((task_fn, task, task) for task in queue),
            store_done,
            interrupt="finish",
            on_interrupt=finishing,
            poll=poll,
            owned=own,  # a caller's executor is left usable, the caller closes it
        )
    finally:
        if own:
            ex.close()
        if bar is not None:
            bar.close()
    outcome.wall = time.perf_counter() - started
    return outcome


__getattr__ = moved_getattr(__name__)
