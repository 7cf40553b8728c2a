"""Robustness studies at scale: Monte Carlo and grid sweeps over a scenario.

A sweep file names a base scenario, the controllers to compare and the sampled parameters
(:mod:`cdrr_pin.sweep.config`); sample i is drawn from ``(seed, i)`` alone
(:mod:`cdrr_pin.sweep.samples`); each run is one task (:mod:`cdrr_pin.sweep.task`) executed on a
local process pool or a Dask cluster through one interface (:mod:`cdrr_pin.executor`, shared
with ``run`` and ``reproduce``);
records are stored one file per run as they finish (:mod:`cdrr_pin.sweep.store`), so a rerun
resumes; :mod:`cdrr_pin.sweep.summary` gives the distributions per controller.
"""

from cdrr_pin._moved import moved_getattr
from cdrr_pin.executor import DaskExecutor, Executor, LocalExecutor, make_executor
from cdrr_pin.sweep.config import ParameterSpec, Sweep, load_sweep, parse_sweep
from cdrr_pin.sweep.runner import SweepOutcome, run_sweep
from cdrr_pin.sweep.samples import sample_parameters
from cdrr_pin.sweep.store import ResultStore
from cdrr_pin.sweep.summary import summarize, summary_table, write_summary
from cdrr_pin.sweep.task import SweepTask, run_task, vary

__all__ = [
    "DaskExecutor",
    "Executor",
    "LocalExecutor",
    "ParameterSpec",
    "ResultStore",
    "Sweep",
    "SweepOutcome",
    "SweepTask",
    "load_sweep",
    "make_executor",
    "parse_sweep",
    "run_sweep",
    "run_task",
    "sample_parameters",
    "summarize",
    "summary_table",
    "vary",
    "write_summary",
]

__getattr__ = moved_getattr(__name__)
