"""The fixed-step simulation loop, its schedules and its results."""

from cdrr_pin.sim.loop import (
    DEFAULT_DT,
    Simulation,
    StabilityCheck,
    check_time_step,
    hand_positions,
)
from cdrr_pin.sim.mujoco_plant import MujocoPlant
from cdrr_pin.sim.result import STATUS_CODES, STATUS_NAMES, SimResult, trapezoid
from cdrr_pin.sim.schedules import (
    ConstantPlant,
    DisturbanceSchedule,
    MassScaleSchedule,
    NoDisturbance,
    PlantSchedule,
    Window,
    WindowedDisturbance,
    cosine_disturbance,
    periodic_disturbance,
)

__all__ = [
    "DEFAULT_DT",
    "STATUS_CODES",
    "STATUS_NAMES",
    "ConstantPlant",
    "DisturbanceSchedule",
    "MassScaleSchedule",
    "MujocoPlant",
    "NoDisturbance",
    "PlantSchedule",
    "SimResult",
    "Simulation",
    "StabilityCheck",
    "Window",
    "WindowedDisturbance",
    "check_time_step",
    "cosine_disturbance",
    "hand_positions",
    "periodic_disturbance",
    "trapezoid",
]
