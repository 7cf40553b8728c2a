"""Where simulations run: local worker processes or a Dask cluster, behind one interface.

``cdrr-pin run``, ``reproduce`` and ``sweep`` submit a picklable module-level function and its
argument and wait for the first handles to finish; they never know which backend runs them::

    with LocalExecutor(workers=2) as ex:              # default: one per usable CPU
        ...
    with DaskExecutor("tcp://10.0.0.5:8786") as ex:   # an existing cluster
        ...

A running task reports progress with :func:`cdrr_pin.reporting.report` (e.g. the simulated
time of a long case); the caller collects it with :meth:`Executor.drain`.

Local workers are processes of their own session (:mod:`cdrr_pin._worker`, started by
:func:`cdrr_pin._child.python_command`): a Ctrl-C at
the terminal reaches only the parent, at any moment, also while workers start. The parent
decides: :meth:`Executor.abandon` kills the workers, :meth:`Executor.close` lets them finish
their task and exit. Workers never outlive the parent: the kernel kills them when it dies
(Linux), and each also watches its parent id.

``pip install 'cdrr-pin[dask]'`` installs the Dask backend.
"""

from __future__ import annotations

import asyncio
import pickle
import queue
import re
import signal
import struct
import threading
import uuid
import warnings
from abc import ABC, abstractmethod
from collections.abc import Callable, Collection
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future
from concurrent.futures import wait as futures_wait
from types import TracebackType
from typing import Any

from cdrr_pin._child import usable_cpus
from cdrr_pin._frames import recv_frame
from cdrr_pin._moved import moved_getattr
from cdrr_pin._scheduler import check_scheduler_address, close_quietly, probe_scheduler
from cdrr_pin._worker import Worker
from cdrr_pin.errors import ClusterLost, InvalidArgument, WorkerDied
from cdrr_pin.reporting import reporting_to


class Executor(ABC):
    """Runs ``fn(arg)`` somewhere and reports when it is done.

    Attributes:
        slots: How many tasks can progress at once (processes or worker threads).
    """

    slots: int = 1

    @abstractmethod
    def submit(self, fn: Callable[[Any], Any], arg: Any) -> Any:
        """Start ``fn(arg)``; return a handle for :meth:`wait` and :meth:`result`."""

    @abstractmethod
    def wait(self, handles: Collection[Any], timeout: float) -> tuple[set[Any], set[Any]]:
        """Wait up to ``timeout`` [s] for at least one handle; return (done, not done)."""

    @abstractmethod
    def result(self, handle: Any) -> Any:
        """The value of a finished handle (re-raises the function's exception)."""

    @abstractmethod
    def cancel(self, handles: Collection[Any]) -> None:
        """Cancel handles that have not started (best effort)."""

    def drain(self) -> list[Any]:
        """The progress items reported since the last call (:func:`cdrr_pin.reporting.report`)."""
        return []

    def describe(self) -> str:
        """One line for the progress display, e.g. ``local pool, 2 processes``."""
        return type(self).__name__

    @abstractmethod
    def close(self) -> None:
        """Let running tasks finish, cancel queued ones, release the workers (idempotent)."""

    def abandon(self) -> None:
        """Stop now: cancel everything and release the workers without waiting for tasks."""
        self.close()

    def __enter__(self) -> Executor:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        if exc_type is not None:  # nothing will read the tasks in flight: stop them
            self.abandon()
        else:
            self.close()


def pool_size(tasks: int, workers: int | None = None) -> int:
    """How many local worker processes to start for ``tasks`` tasks: ``workers`` (default: one
    per CPU this process may use, :func:`~cdrr_pin._child.usable_cpus`), never more than the
    tasks, at least 1.

    Raises:
        InvalidArgument: ``workers`` is not None nor an integer >= 1 (0 is not "the default").
    """
    return max(1, min(_workers(workers), tasks))


def _workers(workers: int | None) -> int:
    """``workers``, or one per usable CPU for None; refused unless an integer >= 1."""
    n = usable_cpus() if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidArgument(f"workers must be an integer >= 1, got {workers!r}")
    return n


class LocalExecutor(Executor):
    """``workers`` local worker processes (default: one per CPU this process may run on,
    :func:`cdrr_pin._child.usable_cpus`), started when first needed.

    Raises:
        InvalidArgument: ``workers`` is not an integer >= 1.
    """

    def __init__(self, workers: int | None = None) -> None:
        self.slots = _workers(workers)
        self._tasks: queue.SimpleQueue[tuple[Future[Any], Any, Any, str] | None] = (
            queue.SimpleQueue()
        )
        self._events: queue.SimpleQueue[Any] = queue.SimpleQueue()
        self._threads: list[threading.Thread] = []
        self._workers: set[Worker] = set()
        self._lock = threading.Lock()
        self._closed = False
        self._abandoned = False

    def _serve(self) -> None:
        worker: Worker | None = None
        try:
            while True:
                item = self._tasks.get()
                if item is None or self._abandoned:
                    if item is not None:
                        item[0].cancel()
                    return
                fut, fn, arg, label = item
                del item
                if not fut.set_running_or_notify_cancel():
                    continue
                try:  # pickled here, when it runs: queued tasks hold references, not copies
                    data = pickle.dumps((fn, arg), protocol=pickle.HIGHEST_PROTOCOL)
                except Exception as exc:
                    fut.set_exception(
                        InvalidArgument(
                            f"cannot send {label!r} ({getattr(fn, '__qualname__', fn)}) to a "
                            f"worker process: {type(exc).__name__}: {exc}"
                        )
                    )
                    continue
                del fn, arg
                payload = struct.pack("<Q", len(data)) + data
                del data
                try:
                    if worker is None:
                        with self._lock:
                            if self._abandoned:
                                fut.cancel()
                                return
                        worker = Worker()
                        with self._lock:
                            self._workers.add(worker)
                            if self._abandoned:
                                worker.kill()
                        worker.handshake()  # outside the lock: abandon can kill it meanwhile
                    self._run_one(worker, fut, payload, label)
                except (EOFError, OSError) as exc:
                    if worker is None:  # the worker could not even start
                        if not fut.done():
                            fut.set_exception(exc)
                        continue
                    worker.kill()
                    code = worker.proc.wait()
                    if not fut.done():
                        # a Ctrl-C sent to the process group in the moment between the
                        # worker's fork and its own new session ends it with SIGINT: that is
                        # the user's interrupt, not a dead worker
                        fut.set_exception(
                            KeyboardInterrupt()
                            if code == -signal.SIGINT
                            else WorkerDied(worker.proc.pid, code, label)
                        )
                    with self._lock:
                        self._workers.discard(worker)
                    worker = None
                except BaseException as exc:  # never leave a future pending
                    if not fut.done():
                        fut.set_exception(exc)
        finally:
            if worker is not None:
                worker.stop()
                with self._lock:
                    self._workers.discard(worker)

    def _run_one(self, worker: Worker, fut: Future[Any], payload: bytes, label: str) -> None:
        worker.send.write(payload)
        worker.send.flush()
        while True:
            kind, value = recv_frame(worker.recv)
            if kind == "progress":
                self._events.put(value)
                continue
            if kind == "ok":
                fut.set_result(value)
            else:
                fut.set_exception(value)
            return

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> Future[Any]:
        if self._closed:
            raise InvalidArgument("this executor is closed")
        fut: Future[Any] = Future()
        label = str(getattr(arg, "key", None) or getattr(fn, "__name__", "a task"))
        self._tasks.put((fut, fn, arg, label))
        if len(self._threads) < self.slots:
            t = threading.Thread(target=self._serve, name="cdrr-worker", daemon=True)
            self._threads.append(t)
            t.start()
        return fut

    def wait(self, handles: Collection[Any], timeout: float) -> tuple[set[Any], set[Any]]:
        done, pending = futures_wait(handles, timeout=timeout, return_when=FIRST_COMPLETED)
        return set(done), set(pending)

    def result(self, handle: Any) -> Any:
        return handle.result()

    def cancel(self, handles: Collection[Any]) -> None:
        for h in handles:
            h.cancel()

    def drain(self) -> list[Any]:
        out = []
        while True:
            try:
                out.append(self._events.get_nowait())
            except queue.Empty:
                return out

    def describe(self) -> str:
        return f"local pool, {self.slots} process{'es' if self.slots > 1 else ''}"

    def _drop_queued(self) -> None:
        while True:
            try:
                item = self._tasks.get_nowait()
            except queue.Empty:
                return
            if item is not None:
                item[0].cancel()

    def close(self) -> None:
        if self._closed and not self._threads:
            return
        self._closed = True
        self._drop_queued()
        for _ in self._threads:
            self._tasks.put(None)
        for t in self._threads:
            t.join()
        self._threads = []

    def abandon(self) -> None:
        self._closed = True
        self._abandoned = True
        self._drop_queued()
        with self._lock:
            workers = list(self._workers)
        for w in workers:
            w.kill()
        for _ in self._threads:
            self._tasks.put(None)
        for t in self._threads:
            t.join(timeout=10)
        self._threads = []

    @property
    def pids(self) -> list[int]:
        """Process ids of the workers that are ready for tasks (for tests and diagnostics)."""
        with self._lock:
            return [w.proc.pid for w in self._workers if w.ready]


def _dask_task(packed: tuple[Callable[[Any], Any], Any, str]) -> Any:
    """Run ``fn(arg)`` on a Dask worker, its :func:`~cdrr_pin.reporting.report` items sent to a
    Dask queue."""
    import distributed

    fn, arg, queue_name = packed
    channel = distributed.Queue(queue_name)

    def put(item: Any) -> None:
        try:
            channel.put(item)
        except Exception:  # progress is best effort; it never fails the task
            pass

    with reporting_to(put):
        return fn(arg)


class DaskExecutor(Executor):
    """The workers of a Dask distributed cluster, through ``distributed.Client``.

    Args:
        address: The scheduler, e.g. ``"tcp://127.0.0.1:8786"`` (a client is opened and closed
            by this executor).
        client: An existing ``distributed.Client`` to use instead (left open on close).
        timeout: How long to try to reach the scheduler [s].

    Raises:
        InvalidArgument: Neither or both of ``address`` and ``client``, a malformed or
            unreachable address, an address where something else than a Dask scheduler
            answers (see :mod:`cdrr_pin._scheduler`), or Dask is not installed.
        ClusterLost: From :meth:`wait` and :meth:`result`, when the scheduler went away.
    """

    def __init__(
        self, address: str | None = None, client: Any = None, timeout: float = 20.0
    ) -> None:
        if (address is None) == (client is None):
            raise InvalidArgument("give DaskExecutor either a scheduler address or a client")
        try:
            import distributed
        except ImportError:
            raise InvalidArgument(
                "the Dask backend needs the 'distributed' package: pip install 'cdrr-pin[dask]'"
            ) from None
        self._distributed = distributed
        self._own = client is None
        if client is None:
            address = check_scheduler_address(address)
            probe_scheduler(address, timeout)  # distributed's handshake has no timeout
            try:
                client = distributed.Client(address, timeout=f"{timeout}s")
            except Exception as exc:
                raise InvalidArgument(
                    f"cannot connect to the Dask scheduler at {address!r}: "
                    f"{type(exc).__name__}: {exc}"
                ) from None
        self.client = client
        self._address = str(getattr(client.scheduler, "address", address))
        self._queue_name = f"cdrr-pin-progress-{uuid.uuid4().hex}"
        self._queue = distributed.Queue(self._queue_name, client=client)
        threads = client.nthreads()
        self.slots = max(1, sum(threads.values()))
        self._workers = len(threads)

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> Any:
        # run --scheduler: a prepared case (its plan: 17 MiB for the paper's 10 s at 0.1 ms)
        # travels with its task by design (a sweep's task carries no plan, its worker plans);
        # distributed's advice on large graphs is not the user's to act on
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "Sending large graph", UserWarning)
            return self.client.submit(_dask_task, (fn, arg, self._queue_name), pure=False)

    def wait(self, handles: Collection[Any], timeout: float) -> tuple[set[Any], set[Any]]:
        try:
            done, pending = self._distributed.wait(
                list(handles), timeout=timeout, return_when="FIRST_COMPLETED"
            )
        except (TimeoutError, asyncio.TimeoutError):  # distinct classes before Python 3.11
            return set(), set(handles)
        except (CancelledError, asyncio.CancelledError, OSError) as exc:
            raise self._lost(exc) from None
        return set(done), set(pending)

    def result(self, handle: Any) -> Any:
        try:
            return handle.result()
        except (CancelledError, asyncio.CancelledError) as exc:
            raise self._lost(exc) from None
        except OSError as exc:  # CommClosedError is one; a task's own OSError is not a loss
            if self.client is not None and self.client.status == "running":
                raise
            raise self._lost(exc) from None

    def _lost(self, exc: BaseException) -> ClusterLost:
        """The scheduler went away: close the client quietly (its reconnection attempts log
        tracebacks) and say so."""
        found = re.search(r"reason: ([\w-]+)", str(exc))
        reason = found.group(1) if found else (str(exc).strip().splitlines() or [""])[0]
        self.abandon()
        return ClusterLost(
            f"lost the Dask scheduler at {self._address} while runs were in flight "
            f"({reason}); is it still running? Rerun the same "
            "command once it is"
        )

    def cancel(self, handles: Collection[Any]) -> None:
        if handles and self.client is not None:
            self.client.cancel(list(handles))

    def drain(self) -> list[Any]:
        try:
            return list(self._queue.get(batch=True))
        except Exception:  # the scheduler went away: the caller sees it in wait/result
            return []

    def describe(self) -> str:
        return (
            f"dask {self.client.scheduler.address}, {self._workers} workers, {self.slots} threads"
        )

    def close(self) -> None:
        if self._own and self.client is not None:
            self.client.close()
            self.client = None

    def abandon(self) -> None:
        if self._own and self.client is not None and self.client.status != "running":
            close_quietly(self.client)  # a lost scheduler's client logs each reconnection
            self.client = None
        self.close()


def make_executor(workers: int | None = None, scheduler: str | None = None) -> Executor:
    """The executor that the CLI options ask for: Dask when ``scheduler`` is given.

    Raises:
        InvalidArgument: Both options, a malformed or unreachable scheduler, workers < 1.
    """
    if scheduler is not None:
        if workers is not None:
            raise InvalidArgument(
                "--workers applies to the local pool; a Dask cluster has the "
                "workers it was started with"
            )
        return DaskExecutor(scheduler)
    return LocalExecutor(workers)


__getattr__ = moved_getattr(__name__)
