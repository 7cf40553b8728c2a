"""What the loop needs of a planned reference."""

from __future__ import annotations

from typing import Protocol

from cdrr_pin._types import FloatArray


class Trajectory(Protocol):
    """What the loop needs of a planned reference (``cdrr_pin.planning.JointTrajectory``)."""

    t: FloatArray
    q: FloatArray
    v: FloatArray
    a: FloatArray
    hand_des: FloatArray

    def resample(self, dt: float) -> Trajectory: ...
