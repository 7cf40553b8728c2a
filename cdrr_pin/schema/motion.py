"""Scenario sections of the arm and its motion: ``[robot]``, ``[initial]``, ``[trajectory]``.

Angles are written in degrees (keys ending in ``_deg``) and read in radians through the
properties (``Initial.q0``, ``Trajectory.planner``), converted once from the decoded values.
"""

from __future__ import annotations

import math
from typing import Annotated

import numpy as np
from pydantic import Field

from cdrr_pin.errors import InvalidArgument
from cdrr_pin.model.world import MAX_BASE_OFFSET, MAX_GRAVITY, World
from cdrr_pin.planning import CROSS_BODY_REACH, MODES, PlannerParams, ReachHandPath
from cdrr_pin.schema.base import Spec, after, spec
from cdrr_pin.schema.types import (
    FilePath,
    Flag,
    Integer,
    ListOf,
    Number,
    NumberOrList,
    Text,
    problem,
)

#: The hand paths the JLA planner can follow.
PLANNED_PATHS = ("paper", "cross_body_reach", "waypoints")
#: The references a scenario can take (``trajectory.path``): a planned path, or "optimal" (the
#: motion optimised by cdrr_pin.planning.optimise, ``[trajectory.optimal]``).
PATHS = (*PLANNED_PATHS, "optimal")

_P = PlannerParams()
#: Default ρ of Eq. 22 [deg]: the planner's, converted as the reader always has (degrees of
#: the smallest default ρ), so a file without the key plans with the same bits.
_RHO_DEG = math.degrees(float(np.min(_P.rho)))

Angles = Annotated[tuple[Annotated[float, Number("deg")], ...], ListOf("numbers [deg]")]
Gravity = Annotated[
    tuple[Annotated[float, Number("m/s^2", ge=-MAX_GRAVITY, le=MAX_GRAVITY)], ...],
    ListOf("numbers [m/s^2]", size=3),
]
BaseXyz = Annotated[
    tuple[Annotated[float, Number("m", ge=-MAX_BASE_OFFSET, le=MAX_BASE_OFFSET)], ...],
    ListOf("numbers [m]", size=3),
]
BaseRpy = Annotated[
    tuple[Annotated[float, Number("deg", ge=-360.0, le=360.0)], ...],
    ListOf("numbers [deg]", size=3),
]


@spec
class Placed(Spec):
    """Where the model stands in the world: gravity and the pose of the URDF's root frame
    (:mod:`cdrr_pin.model.world`). A base of the ``[robot]`` tables."""

    # descriptions as Field(...): a subclass (Robot, DesignRobot) does not read docstrings
    gravity: Gravity = Field(
        default=World().gravity,
        description="Gravity in the world frame. The default is right for a z-up model only: "
        "example-robot-data's human.urdf is y-up and needs [0, -9.81, 0].",
    )
    base_xyz: BaseXyz = Field(
        default=(0.0, 0.0, 0.0),
        description="Position of the URDF's root frame in the world (anchors and hand paths "
        "are world points).",
    )
    base_rpy_deg: BaseRpy = Field(
        default=(0.0, 0.0, 0.0),
        description="Roll, pitch, yaw of the URDF's root frame in the world, about the world's "
        "fixed x, y, z axes (as URDF's origin rpy); [90, 0, 0] turns a y-up model's +y into "
        "the world's +z.",
    )

    @property
    def world(self) -> World:
        """The world the model is loaded into (radians inside)."""
        rpy = tuple(math.radians(x) for x in self.base_rpy_deg)
        return World.of(self.gravity, self.base_xyz, rpy)

    @after
    def validate(self) -> None:
        """Gravity's magnitude is physical."""
        try:
            self.world  # noqa: B018
        except InvalidArgument as exc:
            raise problem("rule", str(exc), "gravity") from None


@spec
class Arm(Placed):
    """A placed arm and the patient's range of motion (:mod:`cdrr_pin.model.joint_range`). A
    base of the ``[robot]`` tables."""

    lower_deg: Angles | None = Field(
        default=None,
        description="The patient's range of motion, lower bound of each joint (inside the "
        "URDF's limits; absent: the URDF's). The planner, the workspace maps and the design "
        "use it as the joint limits.",
    )
    upper_deg: Angles | None = Field(
        default=None,
        description="The patient's range of motion, upper bound of each joint (inside the "
        "URDF's limits, >= lower_deg; absent: the URDF's).",
    )

    @property
    def range_of_motion(self) -> tuple[tuple[float, ...] | None, tuple[float, ...] | None]:
        """(lower, upper) [rad], each None when the file does not give it."""
        lo, hi = self.lower_deg, self.upper_deg
        return (
            None if lo is None else tuple(math.radians(x) for x in lo),
            None if hi is None else tuple(math.radians(x) for x in hi),
        )

    @after
    def validate_range(self) -> None:
        """Both bounds, when given, have one angle per joint: as many as each other."""
        lo, hi = self.lower_deg, self.upper_deg
        if lo is not None and hi is not None and len(lo) != len(hi):
            raise problem(
                "rule",
                f"expected as many angles as lower_deg ({len(lo)}), got {len(hi)}",
                "upper_deg",
            )


@spec
class Robot(Arm):
    """The arm and its cables, where it stands in the world and the patient's range."""

    urdf: Annotated[str, FilePath()] | None = None
    """URDF of the arm: a path (relative to this file) or example-robot-data:<path>; "" or
    absent: the paper's 3-DOF arm."""
    cables: Annotated[str, FilePath()] | None = None
    """Cable file (*.cables.toml) of the arm; "" or absent: the paper's four cables."""
    hand_frame: Annotated[str, Text(what="a frame name (a string)")] = "hand"
    """The frame whose position the planner tracks (the hand)."""
    joints: (
        Annotated[tuple[Annotated[str, Text()], ...], ListOf("joint names", min_size=1)] | None
    ) = None
    """Keep only these joints of the URDF (the others are locked), listed in the URDF's order,
    which is the order of q, q0_deg and per-joint gains: another order is refused."""


@spec
class Initial(Spec):
    """The start state."""

    q0_deg: Angles | None = None
    """Initial joint angles, one per joint (required by every run)."""
    v0_deg_s: (
        Annotated[tuple[Annotated[float, Number("deg/s")], ...], ListOf("numbers [deg/s]")] | None
    ) = None
    """Initial joint rates, one per joint (absent: at rest), for free responses."""

    @property
    def v0(self) -> tuple[float, ...] | None:
        """v0 [rad/s] (None: at rest)."""
        return None if self.v0_deg_s is None else tuple(math.radians(x) for x in self.v0_deg_s)

    @property
    def q0(self) -> tuple[float, ...] | None:
        """q0 [rad]."""
        return None if self.q0_deg is None else tuple(math.radians(x) for x in self.q0_deg)


#: Longest reach and largest waypoint displacement accepted [m]: beyond any arm.
MAX_REACH = 10.0
#: Most waypoints accepted (each is a spline knot).
MAX_WAYPOINTS = 10_000
_R = ReachHandPath((0.0, 0.0, 0.0), (0.0, 1.0, 0.0))  # the defaults of the timing
Seconds = Annotated[float, Number("s", ge=0.0)]
Direction = Annotated[
    tuple[Annotated[float, Number("1", ge=-1e6, le=1e6)], ...], ListOf("numbers", size=3)
]
Displacement = Annotated[
    tuple[Annotated[float, Number("m", ge=-MAX_REACH, le=MAX_REACH)], ...],
    ListOf("numbers [m]", size=3),
]


@spec
class CrossBodyReach(Spec):
    """``[trajectory.cross_body_reach]``: a straight reach out from hand(q0), a hold and the
    way back, each way a minimum-jerk (quintic) profile (cdrr_pin.planning.cross_body_reach_path).
    """

    length: Annotated[float, Number("m", gt=0.0, le=MAX_REACH)] = CROSS_BODY_REACH
    """Length of the reach."""
    direction: Direction = (0.0, 1.0, 0.0)
    """Direction of the reach in the world frame (normalised; the default +y is across the
    body of the paper's right arm)."""
    start: Seconds = _R.start
    """Time the reach begins."""
    rise: Annotated[float, Number("s", gt=0.0)] = _R.rise
    """Duration of the way out, and of the way back."""
    hold: Seconds = _R.hold
    """Time held at full reach."""

    @after
    def validate(self) -> None:
        """A direction at all."""
        if not any(self.direction):
            raise problem("rule", "expected a non-zero direction, got [0, 0, 0]", "direction")


@spec
class Waypoints(Spec):
    """``[trajectory.waypoints]``: the hand (or the joints) through waypoints at given times,
    from the start (hand(q0), q0) at t = 0, on a quintic spline at rest at both ends
    (cdrr_pin.planning.waypoints); held at the last waypoint afterwards. Give ``hand`` or
    ``joints_deg``."""

    times: Annotated[
        tuple[Annotated[float, Number("s", gt=0.0)], ...],
        ListOf("times [s]", max_size=MAX_WAYPOINTS),
    ] = ()
    """Times of the waypoints, > 0 and strictly increasing, at most the duration."""
    hand: (
        Annotated[tuple[Displacement, ...], ListOf("hand positions", max_size=MAX_WAYPOINTS)] | None
    ) = None
    """Hand waypoints, one [x, y, z] per time: displacements from hand(q0) along the world
    axes (relative = true) or world positions."""
    relative: Annotated[bool, Flag()] = True
    """The hand waypoints are displacements from hand(q0) (true) or world positions (false)."""
    joints_deg: (
        Annotated[tuple[Angles, ...], ListOf("joint configurations", max_size=MAX_WAYPOINTS)] | None
    ) = None
    """Joint waypoints, one configuration (one angle per joint) per time; the planner follows
    the hand along them."""

    @after
    def validate(self) -> None:
        """Times increasing; hand or joints, one entry per time."""
        t = self.times
        for i in range(1, len(t)):
            if not t[i] > t[i - 1]:
                raise problem(
                    "rule",
                    f"expected times increasing, got {t[i]:g} after {t[i - 1]:g}",
                    ("times", i),
                )
        if self.hand is not None and self.joints_deg is not None:
            raise problem("rule", "give hand or joints_deg, not both", "joints_deg")
        given = self.hand if self.hand is not None else self.joints_deg
        key = "hand" if self.hand is not None else "joints_deg"
        if given is not None and len(given) != len(t):
            raise problem("rule", f"expected one entry per time ({len(t)}), got {len(given)}", key)


@spec
class Optimal(Spec):
    """``[trajectory.optimal]``: an optimal motion (cdrr_pin.planning.optimise, the tensions as
    bounded controls) between q0 and the hand position the JLA plan of ``reference`` ends at,
    following that path as closely as ``path_weight`` asks (docs/optimisation.md)."""

    reference: Annotated[str, Text(choices=PLANNED_PATHS)] = "paper"
    """The hand path planned first (its end is the motion's end, it is the path term's
    reference and the warm start): "paper", "cross_body_reach" or "waypoints" (with their
    sections)."""
    intervals: Annotated[int, Integer(ge=2, le=2000)] | None = None
    """Knot intervals (default: 10 per second of the scenario)."""
    tension_weight: Annotated[float, Number("1", ge=0.0)] = 1.0
    """w_F on the integral of sum F^2 dt."""
    rate_weight: Annotated[float, Number("s^2", ge=0.0)] = 1e-2
    """w_Fdot on the integral of |dF/dt|^2 dt."""
    path_weight: Annotated[float, Number("N^2/m^2", ge=0.0)] = 1e6
    """w_X on the integral of the hand's squared deviation from the reference."""
    min_margin: Annotated[float, Number("N m")] | None = None
    """Smallest capacity margin allowed at the knots (none when absent)."""
    end_at_rest: Annotated[bool, Flag()] = True
    """The motion ends at rest (zero rates and accelerations)."""


@spec
class Trajectory(Spec):
    """The reference: a hand path planned by the JLA planner (Eqs. 16-25)."""

    path: Annotated[str, Text(choices=PATHS)] = "paper"
    """The reference: "paper" (Eq. 37 about hand(q0)), "cross_body_reach" (its section
    [trajectory.cross_body_reach]), "waypoints" ([trajectory.waypoints]), or "optimal" (the
    motion of ``[trajectory.optimal]``, with the [ocp] extra)."""
    jla: Annotated[bool, Flag()] = True
    """Joint-limit avoidance on (Eq. 22's weight)."""
    mode: Annotated[str, Text(choices=MODES)] = _P.mode
    """ "closed_loop" corrects the accumulated task error; "incremental" is Eq. 25."""
    b0: Annotated[float, Number("1/rad^2", gt=0.0)] = _P.b0
    """Weight of L_A at and beyond the limits (Eq. 22)."""
    rho_deg: Annotated[float | tuple[float, ...], NumberOrList(Number("deg", gt=0.0))] = _RHO_DEG
    """Width of the region where L_A rises (Eq. 22), one value or one per joint."""
    l_e: Annotated[float, Number("1/m^2", gt=0.0)] = float(np.min(_P.l_e))
    """Diagonal of L_E (Eq. 16)."""
    l_s: Annotated[float, Number("1/rad^2", gt=0.0)] = float(np.min(_P.l_s))
    """Diagonal of L_S, the damping (Eq. 16)."""
    task_gain: Annotated[float, Number("1/s", gt=0.0)] = _P.task_gain
    """Closed-loop gain on the accumulated task error."""
    plan_dt: Annotated[float, Number("s", gt=0.0)] = _P.plan_dt
    """Planning step (the plan is then sampled at the simulation's step)."""
    limit_guard: Annotated[bool, Flag()] = _P.limit_guard
    """Add joint-limit inequalities to each planning step."""
    guard_margin_deg: Annotated[float, Number("deg", ge=0.0)] = math.degrees(_P.guard_margin)
    """Distance the inequalities keep from each limit."""
    cross_body_reach: CrossBodyReach = CrossBodyReach()
    """The reach's parameters (used when the path, or the optimal motion's reference, is
    "cross_body_reach")."""
    waypoints: Waypoints = Waypoints()
    """The waypoints (used when the path, or the optimal motion's reference, is
    "waypoints")."""
    optimal: Optimal = Optimal()
    """The optimal motion's request (used when ``path = "optimal"``)."""

    @property
    def planned_path(self) -> str:
        """The hand path the JLA planner follows: ``path``, or the optimal motion's
        reference."""
        return self.optimal.reference if self.path == "optimal" else self.path

    @property
    def planner(self) -> PlannerParams:
        """The planner's parameters, in radians."""
        rho: float | tuple[float, ...] = (
            tuple(math.radians(x) for x in self.rho_deg)
            if isinstance(self.rho_deg, tuple)
            else math.radians(self.rho_deg)
        )
        return PlannerParams(
            b0=self.b0,
            rho=rho,
            l_e=self.l_e,
            l_s=self.l_s,
            mode=self.mode,  # type: ignore[arg-type]
            task_gain=self.task_gain,
            plan_dt=self.plan_dt,
            limit_guard=self.limit_guard,
            guard_margin=math.radians(self.guard_margin_deg),
        )

    @after
    def validate(self) -> None:
        """The planner accepts the parameters; a waypoints path has waypoints."""
        try:
            self.planner  # noqa: B018
        except ValueError as exc:  # PlanningError
            raise problem("rule", str(exc)) from None
        w = self.waypoints
        if self.planned_path == "waypoints" and (not w.times or (w.hand or w.joints_deg) is None):
            raise problem(
                "missing",
                'path "waypoints" needs times and hand (or joints_deg) in this table',
                ("waypoints", "times" if not w.times else "hand"),
            )
