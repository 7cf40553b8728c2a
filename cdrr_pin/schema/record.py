"""The record of one sweep run (``runs/KEY.json``): what a stored result must hold to count.

A record is read back when a sweep resumes and when it is summarised, so a record damaged on
disk (a flipped bit, a hand edit, a crash of another tool) must be recognised and set aside,
never used. :class:`RunRecord` checks its structure and types; the checks against the sweep's
definition (the parameters are those of the sample, the controller is one of the sweep's) are
:func:`cdrr_pin.sweep.records.record_problem`'s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated, Any

from cdrr_pin.schema.base import Spec, after, spec
from cdrr_pin.schema.types import Integer, Leaf, Number, Text, is_number, problem, shown

#: The metrics every successful run records (``case_metrics``), and their kinds: ``"number"``
#: (NaN allowed: an empty window gives one), ``"count"`` (an integer >= 0), ``"text"``,
#: ``"counts"`` (a table of integers >= 0). Other metrics a run adds are allowed (numbers,
#: text, counts, or rows: a list of tables of numbers, a therapy session's ``repetitions``).
METRICS: dict[str, str] = {
    "tracking_integral": "number",
    "tension_integral": "number",
    "max_tension": "number",
    "min_tension": "number",
    "max_hand_error": "number",
    "rms_hand_error": "number",
    "steps_infeasible": "count",
    "steps_fallback": "count",
    "max_limit_violation": "number",
    "max_residual": "number",
    "duration": "number",
    "allocator": "text",
    "status_counts": "counts",
}


def _count(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


@dataclass(frozen=True)
class MetricsTable(Leaf):
    """The metrics of a successful run: the :data:`METRICS`, each of its kind."""

    def check(self, value: Any) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise problem("table", f"expected a table of metrics, got {shown(value)}")
        for key in METRICS:
            if key not in value:
                raise problem("missing", f"missing; every run records {key}", at=key)
        from cdrr_pin.sim.result import STATUS_NAMES

        counts = value["status_counts"]
        if isinstance(counts, dict) and sorted(counts) != sorted(STATUS_NAMES):
            raise problem(
                "metric",
                f"expected the step counts of {list(STATUS_NAMES)}, got {sorted(counts)}",
                "status_counts",
            )
        for key, v in value.items():
            kind = METRICS.get(key) or (
                "text"
                if isinstance(v, str)
                else "counts"
                if isinstance(v, dict)
                else "rows"
                if isinstance(v, list)
                else "number"
            )
            ok = {
                "number": is_number(v),  # NaN and inf included: values a run can produce
                "count": _count(v),
                "text": isinstance(v, str),
                "counts": isinstance(v, dict) and all(_count(c) for c in v.values()),
                "rows": isinstance(v, list)
                and all(isinstance(r, dict) and all(map(is_number, r.values())) for r in v),
            }[kind]
            if not ok:
                raise problem("metric", f"expected a {kind} for this metric, got {shown(v)}", key)
        return value


@spec
class RunError(Spec):
    """What a failed run raised."""

    type: Annotated[str, Text()]
    """The exception's class name."""
    message: Annotated[str, Text()]
    """Its message."""
    where: Annotated[str, Text()] = ""
    """The file and line it was raised at."""


@spec
class RunTiming(Spec):
    """Where and how long a run ran (not reproducible: never compared)."""

    pid: Annotated[int, Integer(ge=0)]
    """The worker's process id."""
    host: Annotated[str, Text()]
    """The worker's host name."""
    wall: Annotated[float, Number("s", ge=0.0)]
    """Wall time of the run."""
    us_per_step: Annotated[float, Number("us")] | None = None
    """Wall time per simulated step (a successful run)."""


@spec
class RunRecord(Spec):
    """One run's record."""

    key: Annotated[str, Text(file_name=True)]
    """The run's name: the record's file name without .json."""
    index: Annotated[int, Integer(ge=0)]
    """The sample's index."""
    controller: Annotated[str, Text()]
    """The controller's label."""
    parameters: dict[str, Annotated[float, Number()]]
    """The sample's parameters, by name."""
    sweep_digest: Annotated[str, Text()]
    """The sweep definition's digest."""
    status: Annotated[str, Text(choices=("ok", "failed"))]
    """"ok" (metrics) or "failed" (error)."""
    simulated: Annotated[float, Number("s", ge=0.0)]
    """Simulated time."""
    metrics: Annotated[dict[str, Any], MetricsTable()] | None = None
    """The metrics of a successful run."""
    error: RunError | None = None
    """What a failed run raised."""
    timing: RunTiming | None = None
    """Where and how long the run ran."""

    @after
    def validate(self) -> None:
        """A successful run has metrics and no error; a failed one an error and no metrics."""
        if self.status == "ok" and (self.metrics is None or self.error is not None):
            raise problem("rule", "status ok needs metrics and no error", "metrics")
        if self.status == "failed" and (self.error is None or self.metrics is not None):
            raise problem("rule", "status failed needs an error and no metrics", "error")
