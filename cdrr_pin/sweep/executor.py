"""The sweep's executors are the package's: see :mod:`cdrr_pin.executor` (kept importable here)."""

from cdrr_pin.executor import DaskExecutor, Executor, LocalExecutor, make_executor

__all__ = ["DaskExecutor", "Executor", "LocalExecutor", "make_executor"]
