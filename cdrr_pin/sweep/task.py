"""One run of a sweep: the varied scenario of a sample, simulated with one controller.

The task function :func:`run_task` is what every executor runs (a local process or a Dask
worker): same function, same inputs, so the same numbers. It never raises for a failing run;
it returns a record with the error instead.
"""

from __future__ import annotations

import math
import os
import socket
import time
import traceback
from dataclasses import dataclass, replace
from typing import Any

from cdrr_pin.control import defaults
from cdrr_pin.scenario.config import CaseSpec, ControllerSpec, Scenario
from cdrr_pin.scenario.prepare import PreparedCase, prepare
from cdrr_pin.scenario.runner import case_metrics, plan_key
from cdrr_pin.schema.simulation import Uncertainty, Window
from cdrr_pin.sweep.config import Sweep
from cdrr_pin.sweep.plan_cache import PROCESS_PLANS

#: Metrics whose value is a wall-clock measurement: kept out of ``metrics`` (not reproducible).
TIMING_METRICS = ("us_per_step",)


@dataclass(frozen=True)
class SweepTask:
    """One run: sample ``index`` of ``sweep`` with the controller ``controller``.

    ``parameters`` are the sample's drawn values (from :func:`~cdrr_pin.sweep.samples.
    sample_parameters`); they travel with the task so a worker needs no generator. The task
    carries no plan: the process that runs it plans the motion once and keeps it for its next
    runs (:mod:`cdrr_pin.sweep.plan_cache`).
    """

    sweep: Sweep
    index: int
    controller: str
    parameters: dict[str, float]

    @property
    def key(self) -> str:
        """The run's name in the results: ``000012_lyapunov``."""
        return task_key(self.index, self.controller)


def task_key(index: int, controller: str) -> str:
    """The name of run (``index``, ``controller``) in the result store."""
    return f"{index:06d}_{controller}"


def _scaled(value: Any, factor: float) -> Any:
    if isinstance(value, list | tuple):
        return tuple(factor * float(x) for x in value)
    return factor * float(value)


def vary(sweep: Sweep, parameters: dict[str, float]) -> Scenario:
    """The base scenario with a sample's parameters applied (see :mod:`cdrr_pin.sweep.config`).

    Args:
        sweep: The sweep definition.
        parameters: Values by name: ``mass_scale`` [-], ``disturbance_amplitude`` [N],
            ``disturbance_start`` [s], ``disturbance_length`` [s], ``kp_scale`` [-],
            ``kd_scale`` [-].
    """
    s = sweep.base
    changes: dict[str, Any] = {"duration": sweep.duration}
    if "mass_scale" in parameters:
        scale = parameters["mass_scale"]
        windows = s.uncertainty.windows or (Window(0.0, sweep.duration, 1.0),)
        changes["uncertainty"] = Uncertainty(tuple(replace(w, mass_scale=scale) for w in windows))
    d = s.disturbance
    if any(k.startswith("disturbance_") for k in parameters) and d.start is not None:
        start = parameters.get("disturbance_start", d.start)
        length = parameters.get("disturbance_length", (d.end or d.start) - d.start)
        changes["disturbance"] = replace(
            d,
            amplitude=parameters.get("disturbance_amplitude", d.amplitude),
            start=start,
            end=start + length,
        )
    kp, kd = parameters.get("kp_scale", 1.0), parameters.get("kd_scale", 1.0)
    if kp != 1.0 or kd != 1.0:
        controllers = dict(s.controllers)
        for label in sweep.controllers:
            spec = controllers[label]
            params = dict(spec.params)
            params["kp"] = _scaled(params.get("kp", defaults.KP), kp)
            params["kd"] = _scaled(params.get("kd", defaults.KD), kd)
            controllers[label] = ControllerSpec(spec.kind, params)
        changes["controllers"] = controllers
    return s.with_changes(**changes)


def task_case(task: SweepTask) -> CaseSpec:
    """The case a run simulates: its controller with the (varied) uncertainty and disturbance."""
    return CaseSpec(task.key, task.controller, uncertainty=True, disturbance=True)


def prepare_task(task: SweepTask) -> PreparedCase:
    """The run prepared (:func:`~cdrr_pin.scenario.prepare.prepare`): the sample's varied
    scenario, the task's case, the sweep's allocator, and the plan this process keeps for the
    sweep's motion (:data:`~cdrr_pin.sweep.plan_cache.PROCESS_PLANS`: planned by the first
    run that needs it, by the sweep's digest and the run's plan key).

    Raises:
        CdrrError: The run cannot be built or fails a check (see :func:`prepare`).
    """
    scenario, case = vary(task.sweep, task.parameters), task_case(task)
    key = plan_key(scenario, case)
    return PROCESS_PLANS.use(
        (task.sweep.digest, key),
        key,
        lambda plans: prepare(scenario, case, task.sweep.allocator, plans=plans),
    )


def _plain(value: Any) -> Any:
    """JSON-ready copy (ints, floats, strings, dicts, lists: a session's repetition rows)."""
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, bool | int | str) or value is None:
        return value
    return float(value)


def _where(exc: BaseException) -> str:
    frames = traceback.extract_tb(exc.__traceback__)
    if not frames:
        return ""
    f = frames[-1]
    return f"{os.path.basename(f.filename)}:{f.lineno} in {f.name}"


def run_task(task: SweepTask) -> dict[str, Any]:
    """Simulate one run and return its record (never raises for a failing simulation).

    The record holds ``key``, ``index``, ``controller``, ``parameters``, ``status`` (``"ok"``
    or ``"failed"``), ``metrics`` (the scenario's metrics, :func:`~cdrr_pin.scenario.runner.
    case_metrics`, without wall-clock values) or ``error`` (type and message), ``simulated``
    (simulated time [s]) and ``timing`` (wall time [s], µs per step, pid, host).
    """
    started = time.perf_counter()
    record: dict[str, Any] = {
        "key": task.key,
        "index": task.index,
        "controller": task.controller,
        "parameters": dict(task.parameters),
        "sweep_digest": task.sweep.digest,
        "status": "ok",
        "metrics": None,
        "error": None,
        "simulated": 0.0,
    }
    timing: dict[str, Any] = {"pid": os.getpid(), "host": socket.gethostname()}
    try:
        prepared = prepare_task(task)
        result = prepared.run()
        metrics = case_metrics(prepared.scenario, result, prepared.robot)
        for k in TIMING_METRICS:
            timing[k] = float(metrics.pop(k, math.nan))
        record["metrics"] = _plain(metrics)
        record["simulated"] = float(result.t[-1] - result.t[0])
    except Exception as exc:  # any failure of one run is data, not the end of the sweep
        record["status"] = "failed"
        record["error"] = {
            "type": type(exc).__name__,
            "message": str(exc),
            "where": _where(exc),
        }
    timing["wall"] = time.perf_counter() - started
    record["timing"] = timing
    return record
