"""Where the runs of a sweep execute: a local process pool or a Dask cluster, one interface.

The sweep runner only submits a picklable function and argument and waits for the first
handles to finish; it never knows which backend it talks to::

    with LocalExecutor(workers=2) as ex:          # all cores by default
        ...
    with DaskExecutor("tcp://10.0.0.5:8786") as ex:   # an existing cluster
        ...

``pip install 'cdrr-pin[dask]'`` installs the Dask backend.
"""

from __future__ import annotations

import asyncio
import os
import signal
from abc import ABC, abstractmethod
from collections.abc import Callable, Collection
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor
from concurrent.futures import wait as futures_wait
from multiprocessing import get_context
from types import TracebackType
from typing import Any

from cdrr_pin.errors import InvalidArgument


class Executor(ABC):
    """Runs ``fn(arg)`` somewhere and reports when it is done.

    Attributes:
        slots: How many runs can progress at once (processes or worker threads); the sweep
            keeps this many in flight, so an interruption loses at most that many.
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

    def describe(self) -> str:
        """One line for the progress display, e.g. ``local pool, 2 processes``."""
        return type(self).__name__

    @abstractmethod
    def close(self) -> None:
        """Release the workers (idempotent)."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group: let the parent decide (it drains running work).
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalExecutor(Executor):
    """A pool of ``workers`` local processes (spawn start method; default: all cores)."""

    def __init__(self, workers: int | None = None) -> None:
        n = (os.cpu_count() or 1) if workers is None else workers
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise InvalidArgument(f"workers must be an integer >= 1, got {workers!r}")
        self.slots = n
        self._pool = ProcessPoolExecutor(
            max_workers=n, mp_context=get_context("spawn"), initializer=_ignore_sigint
        )

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> Any:
        return self._pool.submit(fn, arg)

    def wait(self, handles: Collection[Any], timeout: float) -> tuple[set[Any], set[Any]]:
        done, pending = futures_wait(handles, timeout=timeout, return_when=FIRST_COMPLETED)
        return set(done), set(pending)

    def result(self, handle: Any) -> Any:
        return handle.result()

    def cancel(self, handles: Collection[Any]) -> None:
        for h in handles:
            h.cancel()

    def describe(self) -> str:
        return f"local pool, {self.slots} process{'es' if self.slots > 1 else ''}"

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor(Executor):
    """The workers of a Dask distributed cluster, through ``distributed.Client``.

    Args:
        address: The scheduler, e.g. ``"tcp://127.0.0.1:8786"`` (a client is opened and closed
            by this executor).
        client: An existing ``distributed.Client`` to use instead (left open on close).

    Raises:
        InvalidArgument: Neither or both of ``address`` and ``client``, or Dask is not installed.
    """

    def __init__(self, address: str | None = None, client: Any = None) -> None:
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
            try:
                client = distributed.Client(address, timeout="20s")
            except (OSError, TimeoutError, asyncio.TimeoutError) as exc:
                raise InvalidArgument(
                    f"cannot reach the Dask scheduler at {address!r}: {exc}"
                ) from None
        self.client = client
        threads = client.nthreads()
        self.slots = max(1, sum(threads.values()))
        self._workers = len(threads)

    def submit(self, fn: Callable[[Any], Any], arg: Any) -> Any:
        return self.client.submit(fn, arg, pure=False)

    def wait(self, handles: Collection[Any], timeout: float) -> tuple[set[Any], set[Any]]:
        try:
            done, pending = self._distributed.wait(
                list(handles), timeout=timeout, return_when="FIRST_COMPLETED"
            )
        except (TimeoutError, asyncio.TimeoutError):  # distinct classes before Python 3.11
            return set(), set(handles)
        return set(done), set(pending)

    def result(self, handle: Any) -> Any:
        return handle.result()

    def cancel(self, handles: Collection[Any]) -> None:
        if handles:
            self.client.cancel(list(handles))

    def describe(self) -> str:
        return (
            f"dask {self.client.scheduler.address}, {self._workers} workers, {self.slots} threads"
        )

    def close(self) -> None:
        if self._own and self.client is not None:
            self.client.close()
            self.client = None


def make_executor(workers: int | None = None, scheduler: str | None = None) -> Executor:
    """The executor that the CLI options ask for: Dask when ``scheduler`` is given."""
    if scheduler is not None:
        if workers is not None:
            raise InvalidArgument(
                "--workers applies to the local pool; a Dask cluster has the "
                "workers it was started with"
            )
        return DaskExecutor(scheduler)
    return LocalExecutor(workers)
