"""Schedules of the plant and of the cable disturbance over time.

The paper's study perturbs the plant in two ways (Sections 6.1.2, 6.2.1, 6.3):

* model uncertainty: the links' masses are 1.1 times their nominal values during [2, 3] s
  (:class:`MassScaleSchedule`), while the controller keeps its nominal model;
* a disturbance added to the cable forces, T = J_cᵀ(F + Ω) (Eq. 6), with
  Ω = 6·(1, 1, 1, 1) cos(t/2) N during [8, 9] s (:class:`WindowedDisturbance`).

Both kinds are general: any number of windows, any scale, any function of time. A window is
active for ``start <= t < end`` [s].
"""

from __future__ import annotations

import itertools
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdrr_pin._types import FloatArray
from cdrr_pin.errors import InvalidArgument

if TYPE_CHECKING:
    from cdrr_pin.model.robot import CableRobot


@dataclass(frozen=True)
class Window:
    """A time window ``start <= t < end`` [s]."""

    start: float
    end: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start) and math.isfinite(self.end)) or self.end <= self.start:
            raise InvalidArgument(
                f"a window needs finite start < end [s], got [{self.start}, {self.end})"
            )

    def mask(self, t: FloatArray) -> NDArray[np.bool_]:
        """Boolean mask of the times inside the window."""
        return (t >= self.start) & (t < self.end)


class PlantSchedule(ABC):
    """Which robot model the plant is at time t (the controller's model never changes)."""

    @abstractmethod
    def plants(self) -> list[CableRobot]:
        """Every distinct plant model the schedule can return."""

    @abstractmethod
    def index(self, t: FloatArray) -> NDArray[np.int64]:
        """For each time, the index into :meth:`plants` of the plant active then."""

    def describe(self) -> str:
        """One line for records."""
        return type(self).__name__


class ConstantPlant(PlantSchedule):
    """The plant is always ``robot`` (no model uncertainty)."""

    def __init__(self, robot: CableRobot) -> None:
        self.robot = robot

    def plants(self) -> list[CableRobot]:
        return [self.robot]

    def index(self, t: FloatArray) -> NDArray[np.int64]:
        return np.zeros(np.shape(t), dtype=np.int64)

    def describe(self) -> str:
        return "nominal plant"


class MassScaleSchedule(PlantSchedule):
    """Link masses and inertias scaled by ``scale`` inside each window (the paper: 1.1 in [2, 3) s).

    Args:
        robot: The nominal robot.
        windows: ``(start, end, scale)`` triples [s, s, -]; windows must not overlap.
    """

    def __init__(self, robot: CableRobot, windows: Sequence[tuple[float, float, float]]) -> None:
        self.robot = robot
        self.windows = [Window(float(a), float(b)) for a, b, _ in windows]
        self.scales = [float(s) for _, _, s in windows]
        order = sorted(range(len(self.windows)), key=lambda i: self.windows[i].start)
        for i, j in itertools.pairwise(order):
            if self.windows[j].start < self.windows[i].end:
                raise InvalidArgument(
                    f"mass-scale windows overlap: {self.windows[i]} and {self.windows[j]}"
                )
        self._plants = [robot] + [robot.with_mass_scale(s) for s in self.scales]

    def plants(self) -> list[CableRobot]:
        return self._plants

    def index(self, t: FloatArray) -> NDArray[np.int64]:
        t = np.asarray(t, dtype=np.float64)
        out = np.zeros(t.shape, dtype=np.int64)
        for i, w in enumerate(self.windows):
            out[w.mask(t)] = i + 1
        return out

    def describe(self) -> str:
        return ", ".join(
            f"masses x{s:g} in [{w.start:g}, {w.end:g}) s"
            for w, s in zip(self.windows, self.scales)
        )


class DisturbanceSchedule(ABC):
    """Ω(t), added to the cable tensions in T = J_cᵀ(F + Ω) (Eq. 6) [N]."""

    @abstractmethod
    def values(self, t: FloatArray, ncables: int) -> FloatArray:
        """Ω at each time, shape (len(t), ncables) [N]."""

    def describe(self) -> str:
        """One line for records."""
        return type(self).__name__


class NoDisturbance(DisturbanceSchedule):
    """Ω = 0."""

    def values(self, t: FloatArray, ncables: int) -> FloatArray:
        return np.zeros((np.size(t), ncables))

    def describe(self) -> str:
        return "no disturbance"


class WindowedDisturbance(DisturbanceSchedule):
    """Ω(t) = direction · f(t) inside a window, 0 outside.

    Args:
        start: Window start [s].
        end: Window end [s].
        function: Scalar function of time, vectorised over numpy arrays (e.g. ``np.cos``).
        direction: Per-cable amplitude [N] (scalar: the same on every cable).
        label: Description for records.
    """

    def __init__(
        self,
        start: float,
        end: float,
        function: Callable[[FloatArray], FloatArray],
        direction: ArrayLike = 1.0,
        label: str = "",
    ) -> None:
        self.window = Window(float(start), float(end))
        self.function = function
        self.direction = np.asarray(direction, dtype=np.float64)
        if not np.isfinite(self.direction).all():
            raise InvalidArgument(f"disturbance amplitude must be finite, got {self.direction}")
        self.label = label

    def values(self, t: FloatArray, ncables: int) -> FloatArray:
        t = np.asarray(t, dtype=np.float64)
        direction = (
            np.broadcast_to(self.direction, (ncables,))
            if self.direction.ndim == 0
            else (self.direction)
        )
        if direction.shape != (ncables,):
            raise InvalidArgument(
                f"disturbance has {direction.shape[0]} amplitudes for {ncables} cables"
            )
        out = np.zeros((t.size, ncables))
        mask = self.window.mask(t)
        scalar = np.asarray(self.function(t[mask]), dtype=np.float64)
        out[mask] = scalar[:, None] * direction[None, :]
        if not np.isfinite(out).all():
            raise InvalidArgument(f"disturbance {self.describe()} is not finite in its window")
        return out

    def describe(self) -> str:
        return self.label or f"disturbance in [{self.window.start:g}, {self.window.end:g}) s"


#: The time functions of :func:`periodic_disturbance` [rad/s → -].
PERIODIC_KINDS: dict[str, Callable[[FloatArray, float], FloatArray]] = {
    "cosine": lambda t, w: np.cos(w * t),
    "sine": lambda t, w: np.sin(w * t),
    "constant": lambda t, w: np.ones_like(t),
}


def periodic_disturbance(
    kind: str, amplitude: ArrayLike, frequency: float, start: float, end: float
) -> WindowedDisturbance:
    """Ω = amplitude · f(frequency · t) in [start, end), f = cos, sin or 1.

    Args:
        kind: ``"cosine"``, ``"sine"`` or ``"constant"``.
        amplitude: [N], scalar or per cable.
        frequency: Angular frequency [rad/s] (ignored for ``"constant"``).
        start: Window start [s].
        end: Window end [s].

    Raises:
        InvalidArgument: Unknown kind, or an invalid window or amplitude.
    """
    if kind not in PERIODIC_KINDS:
        raise InvalidArgument(
            f"disturbance kind must be one of {sorted(PERIODIC_KINDS)}, got {kind!r}"
        )
    w = float(frequency)
    amp = np.asarray(amplitude, dtype=np.float64)
    if kind == "constant":
        label = f"Omega = {amp.tolist()} N in [{start:g}, {end:g}) s"
    else:
        label = f"Omega = {amp.tolist()} N x {kind}({w:g} t) in [{start:g}, {end:g}) s"
    return WindowedDisturbance(start, end, _Periodic(kind, w), amp, label=label)


class _Periodic:
    """f(frequency · t) of one of :data:`PERIODIC_KINDS` (a class, unlike a lambda, pickles:
    a prepared case travels to a worker with its disturbance)."""

    def __init__(self, kind: str, frequency: float) -> None:
        self.kind = kind
        self.frequency = frequency

    def __call__(self, t: FloatArray) -> FloatArray:
        return PERIODIC_KINDS[self.kind](t, self.frequency)


def cosine_disturbance(
    amplitude: ArrayLike = 6.0, frequency: float = 0.5, start: float = 8.0, end: float = 9.0
) -> WindowedDisturbance:
    """Ω = amplitude · cos(frequency · t) in [start, end) — the paper's 6·(1,1,1,1) cos(t/2) N.

    Args:
        amplitude: [N], scalar or per cable.
        frequency: Angular frequency [rad/s].
        start: Window start [s].
        end: Window end [s].
    """
    return periodic_disturbance("cosine", amplitude, frequency, start, end)
