"""`SimResult`: everything a run recorded, its metrics, and its `.npz` file."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from cdrr_pin._io import atomic_write
from cdrr_pin.allocation.base import STATUS_CODES, STATUS_NAMES

FloatArray = NDArray[np.float64]

# STATUS_CODES / STATUS_NAMES: the codes of the ``status`` array, re-exported from allocation
__all__ = ["STATUS_CODES", "STATUS_NAMES", "SimResult", "trapezoid"]

_ARRAYS = (
    "t",
    "q",
    "v",
    "q_des",
    "v_des",
    "a_des",
    "hand",
    "hand_des",
    "tau_cmd",
    "tau_applied",
    "tensions",
    "disturbance",
    "status",
    "residual",
    "bound_violation",
    "interval_width",
    "slack",
    "plant_index",
)
_EVIDENCE = ("bound_violation", "interval_width", "slack")  # NaN when read from older files


def trapezoid(y: FloatArray, t: FloatArray) -> float:
    """∫ y dt by the trapezoidal rule (numpy's name changed across versions)."""
    if t.size < 2:
        return 0.0
    dt = np.diff(t)
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * dt))


@dataclass
class SimResult:
    """Per-step record of a simulation, sampled at t_k = k·dt (k = 0..K).

    At each sample: the state (q, v), the reference (q_des, v_des, a_des), the hand position and
    its desired position (hand path X_des(t)), the commanded torque τ_cmd, the allocator's
    tensions F with their evidence (the fields of
    :class:`~cdrr_pin.allocation.AllocationRecord`: status, residual [N·m], bound violation
    [N], interval width [N] for one redundant cable, slack [N]), the disturbance Ω and the
    torque the plant
    received τ = A(q_k)(F + Ω) (held over [t_k, t_k+1)). Units: s, rad, rad/s, rad/s², m,
    N·m, N.
    """

    t: FloatArray
    q: FloatArray
    v: FloatArray
    q_des: FloatArray
    v_des: FloatArray
    a_des: FloatArray
    hand: FloatArray
    hand_des: FloatArray
    tau_cmd: FloatArray
    tau_applied: FloatArray
    tensions: FloatArray
    disturbance: FloatArray
    status: NDArray[np.int8]
    residual: FloatArray
    bound_violation: FloatArray
    interval_width: FloatArray
    slack: FloatArray
    plant_index: NDArray[np.int8]
    lower_limits: FloatArray
    upper_limits: FloatArray
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def margin(self) -> FloatArray:
        """The same as :attr:`slack`: smallest distance of the tensions from a bound [N]."""
        return self.slack

    # --- metrics ------------------------------------------------------------------------------
    @property
    def hand_error(self) -> FloatArray:
        """E = X − X_des per step (k, 3) [m]."""
        return self.hand - self.hand_des

    def metrics(
        self,
        track_from: float = 3.0,
        track_to: float | None = None,
        tension_from: float = 0.0,
        tension_to: float | None = None,
    ) -> dict[str, float]:
        """The paper's two integrals and the evidence around them.

        * ``tracking_integral`` = ∫ (E_x² + E_y² + E_z²) dt over [track_from, track_to]
          (the paper: [3, 10] s) [m²·s];
        * ``tension_integral`` = ∫ Σ_i F_i² dt over [tension_from, tension_to] (the paper:
          [0, 10] s) of the allocator's tensions [N²·s];
        * max tension [N], max and RMS hand error after ``track_from`` [m], steps whose
          allocation was infeasible or needed the fallback, the largest joint-limit violation
          [rad] and the largest equality residual ‖A F − τ_cmd‖ [N·m].

        A window that the run does not reach (fewer than two samples) gives NaN for its
        integral and its errors, never a misleading 0.
        """
        t = self.t
        end_t = float(t[-1]) if track_to is None else track_to
        end_f = float(t[-1]) if tension_to is None else tension_to
        track = (t >= track_from - 1e-12) & (t <= end_t + 1e-12)
        tens = (t >= tension_from - 1e-12) & (t <= end_f + 1e-12)
        err2 = np.sum(self.hand_error**2, axis=1)
        f2 = np.sum(self.tensions**2, axis=1)
        below = np.maximum(self.lower_limits - self.q, 0.0)
        above = np.maximum(self.q - self.upper_limits, 0.0)
        nan = float("nan")
        # A window with fewer than two samples has no integral: NaN, not a silent 0.
        tracked = int(np.count_nonzero(track)) >= 2
        after = err2[track] if tracked else np.full(1, nan)
        return {
            "tracking_integral": trapezoid(err2[track], t[track]) if tracked else nan,
            "tension_integral": (
                trapezoid(f2[tens], t[tens]) if np.count_nonzero(tens) >= 2 else nan
            ),
            "max_tension": float(self.tensions.max()),
            "min_tension": float(self.tensions.min()),
            "max_hand_error": float(np.sqrt(after.max())),
            "rms_hand_error": float(np.sqrt(after.mean())),
            "steps_infeasible": int(np.count_nonzero(self.status == STATUS_CODES["infeasible"])),
            "steps_fallback": int(np.count_nonzero(self.status == STATUS_CODES["fallback"])),
            "max_limit_violation": float(max(below.max(), above.max())),
            "max_residual": float(self.residual.max()),
            "duration": float(t[-1] - t[0]),
        }

    # --- files --------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike[str]) -> Path:
        """Write the result to ``path`` (.npz) atomically: a temporary file, then a rename.

        Raises:
            OutputError: The directory is missing or not writable.
        """
        target = Path(path)
        if target.suffix != ".npz":
            target = target.with_suffix(target.suffix + ".npz")
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        arrays["lower_limits"] = self.lower_limits
        arrays["upper_limits"] = self.upper_limits
        arrays["status_names"] = np.array(STATUS_NAMES)
        arrays["meta"] = np.array(json.dumps(self.meta, default=str))
        atomic_write(target, lambda fh: np.savez(fh, **arrays))
        return target

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> SimResult:
        """Read a result written by :meth:`save`."""
        with np.load(Path(path), allow_pickle=False) as data:
            kwargs: dict[str, Any] = {
                name: data[name] if name in data.files else np.full(len(data["t"]), np.nan)
                for name in _ARRAYS
                if name in data.files or name in _EVIDENCE
            }
            kwargs["lower_limits"] = data["lower_limits"]
            kwargs["upper_limits"] = data["upper_limits"]
            kwargs["meta"] = json.loads(str(data["meta"]))
        return cls(**kwargs)

    def truncated(self, steps: int) -> SimResult:
        """The first ``steps`` samples (used to keep what a diverging run computed)."""
        kwargs: dict[str, Any] = {name: getattr(self, name)[:steps] for name in _ARRAYS}
        return SimResult(
            **kwargs,
            lower_limits=self.lower_limits,
            upper_limits=self.upper_limits,
            meta=dict(self.meta),
        )
