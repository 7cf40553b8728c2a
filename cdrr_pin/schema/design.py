"""The design file (``cdrr-pin design DESIGN.toml``): every input of an anchor-layout
optimisation. Offsets, boxes and bounds use the cable file's own limits, so a layout the
optimiser writes is one the cable reader accepts, and an absurd value is refused before the
optimisation runs."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import Discriminator, Field, Tag

from cdrr_pin.schema.base import Spec, after, spec
from cdrr_pin.schema.cables import FrameName, Name, Point, Tension, ViaPoint
from cdrr_pin.schema.motion import Angles, Arm
from cdrr_pin.schema.patient import PatientBody
from cdrr_pin.schema.types import FilePath, Integer, ListOf, Number, Text, problem
from cdrr_pin.schema.workspace import Required

#: Largest seed: scipy's differential evolution takes seeds in [0, 2**32).
MAX_SEED = 2**32 - 1
#: Largest number of generations and population factor: beyond them a run takes days.
MAX_GENERATIONS = 100_000
MAX_POPSIZE = 1_000


@spec
class DesignRobot(Arm):
    """The arm to design for (no cables yet), where it stands in the world and the patient's
    range of motion."""

    urdf: Annotated[str, FilePath()] | None = None
    """URDF of the arm: a path (relative to this file) or example-robot-data:<path>."""
    joints: (
        Annotated[tuple[Annotated[str, Text()], ...], ListOf("joint names", min_size=1)] | None
    ) = None
    """Keep only these joints, listed in the URDF's order (another order is refused)."""
    hand_frame: Annotated[str, Text(what="a frame name (a string)")] = "hand"
    """The hand frame (for a hand-force box)."""


@spec
class TherapyRange(Spec):
    """The therapy range: a joint box and/or the planned path of a scenario."""

    lower_deg: Angles | None = None
    """Lower corner of the joint box, one angle per joint."""
    upper_deg: Angles | None = None
    """Upper corner of the joint box (>= lower_deg)."""
    points: Annotated[int, Integer(ge=1, le=1000)] = 3
    """Samples per joint of the joint box."""
    scenario: Annotated[str, FilePath()] | None = None
    """A scenario file whose planned path is part of the range."""
    path_step: Annotated[float, Number("s", ge=1e-4)] = 0.05
    """Sampling of that path."""

    @after
    def validate(self) -> None:
        """Both corners or neither, of one length, not inverted."""
        lo, hi = self.lower_deg, self.upper_deg
        if (lo is None) != (hi is None):
            raise problem("rule", "give both lower_deg and upper_deg, or neither")
        if lo is not None and hi is not None:
            if len(lo) != len(hi):
                raise problem("rule", "expected as many angles as lower_deg", "upper_deg")
            bad = [i for i, (a, b) in enumerate(zip(lo, hi)) if b < a]
            if bad:
                raise problem("rule", f"joint {bad[0]}: upper < lower; swap them", "upper_deg")


@spec
class Optimiser(Spec):
    """Differential evolution's settings."""

    seed: Annotated[int, Integer(ge=0, le=MAX_SEED)] = 0
    """Seed (same seed, same inputs: same layout)."""
    maxiter: Annotated[int, Integer(ge=1, le=MAX_GENERATIONS)] = 100
    """Generations."""
    popsize: Annotated[int, Integer(ge=2, le=MAX_POPSIZE)] = 15
    """Population size factor (scipy's popsize)."""
    tension_weight: Annotated[float, Number("-", ge=0.0, le=1e6)] = 0.0
    """Weight w of the tension cost in the objective."""


@spec
class BoxSpec(Spec):
    """An axis-aligned box of the world frame where an anchor may go."""

    lower: Point
    """Lower corner."""
    upper: Point
    """Upper corner (>= lower on every axis)."""

    @after
    def validate(self) -> None:
        """Not inverted."""
        for axis, (a, b) in zip("xyz", zip(self.lower, self.upper)):
            if b < a:
                raise problem(
                    "rule",
                    f"inverted along {axis}: lower {list(self.lower)} > upper "
                    f"{list(self.upper)}; swap them",
                    "upper",
                )


def _box_kind(value: Any) -> str:
    return "name" if isinstance(value, str) else "box"


BoxRef = Annotated[
    Annotated[str, Text(what="a box name"), Tag("name")] | Annotated[BoxSpec, Tag("box")],
    Discriminator(_box_kind),
]


@spec
class DesignDefaults(Spec):
    """Bounds every cable takes when it gives none."""

    f_min: Tension | None = None
    """Minimum tension."""
    f_max: Tension | None = None
    """Maximum tension."""


def _cuffs() -> list[str]:
    from cdrr_pin.patient.arm import CUFFS

    return sorted(CUFFS)


@spec
class DesignCable(Spec):
    """A cable to place: its attachment, its anchor box and its bounds."""

    name: Name
    """The cable's name (in the cable file written)."""
    box: BoxRef
    """A named box ([boxes.NAME]) or an inline {lower, upper}."""
    frame: FrameName | None = None
    """The attachment's frame (or a cuff)."""
    offset: Point | None = None
    """The attachment point in that frame (default: its origin)."""
    cuff: Annotated[str, Text(choices=tuple(_cuffs()))] | None = None
    """With [patient]: a cuff of cdrr_pin.patient.CUFFS (frame and offset at fractions of
    this patient's segment lengths) instead of frame and offset."""

    @after
    def validate(self) -> None:
        """A frame (with its offset) or a cuff, not both."""
        if self.cuff is not None and (self.frame is not None or self.offset is not None):
            raise problem("rule", "give cuff or frame/offset, not both", "cuff")
        if self.cuff is None and self.frame is None:
            raise problem("missing", "missing; expected a frame name (or a cuff)", "frame")

    f_min: Tension | None = None
    """Minimum tension (default: [defaults] f_min)."""
    f_max: Tension | None = None
    """Maximum tension (default: [defaults] f_max)."""
    via: Annotated[tuple[ViaPoint, ...], ListOf("via points {frame, offset}")] = ()
    """Points the cable is routed through, as in the cable file; held fixed while the anchor
    moves."""


@spec
class DesignFile(Spec):
    """A design file."""

    range: TherapyRange = TherapyRange()
    """The therapy range the layout must hold (default: the patient's whole range of motion,
    [robot] lower_deg/upper_deg)."""
    cable: Annotated[tuple[DesignCable, ...], ListOf("[[cable]] tables", min_size=1)] = Field(
        default=()
    )
    """The cables to place, in order."""
    description: Annotated[str, Text()] = ""
    """What the design is for (free text)."""
    robot: DesignRobot = DesignRobot()
    """The arm."""
    patient: PatientBody | None = None
    """A patient's arm (cdrr_pin.patient.patient_arm) instead of [robot]'s URDF; [robot] may
    still place it in the world (default: human.urdf's, gravity along its −y)."""
    required: Required = Required()
    """The wrench set required over the range."""
    optimiser: Optimiser = Optimiser()
    """The optimiser's settings."""
    boxes: dict[str, BoxSpec] = Field(default_factory=dict)
    """Named anchor boxes."""
    defaults: DesignDefaults = DesignDefaults()
    """Bounds shared by the cables."""

    @after
    def validate(self) -> None:
        """Cables: at least one, names unique, boxes that exist, bounds given and ordered."""
        if not self.cable:
            raise problem("missing", "no cable defined (add [[cable]] tables)", "cable")
        rng, r = self.range, self.robot
        if rng.lower_deg is None and rng.scenario is None and r.range_of_motion == (None, None):
            raise problem(
                "rule",
                "the therapy range is empty: give lower_deg/upper_deg or a scenario (or the "
                "patient's range, [robot] lower_deg/upper_deg)",
                "range",
            )
        if self.patient is not None:
            r = self.robot
            for key, given in (
                ("urdf", r.urdf is not None),
                ("joints", r.joints is not None),
                ("hand_frame", r.hand_frame != "hand"),
            ):
                if given:
                    raise problem(
                        "rule", "set by the [patient] (their arm): remove it", ("robot", key)
                    )
        seen: set[str] = set()
        for i, c in enumerate(self.cable):
            at = ("cable", i)
            if c.cuff is not None and self.patient is None:
                raise problem(
                    "rule", "a cuff needs a [patient] (the arm it is strapped on)", (*at, "cuff")
                )
            if c.name in seen:
                raise problem("rule", f"duplicate cable name {c.name!r}", (*at, "name"))
            seen.add(c.name)
            if isinstance(c.box, str) and c.box not in self.boxes:
                names = sorted(self.boxes) or "none ([boxes.NAME])"
                raise problem("rule", f"no box {c.box!r}; boxes: {names}", (*at, "box"))
            lo = c.f_min if c.f_min is not None else self.defaults.f_min
            hi = c.f_max if c.f_max is not None else self.defaults.f_max
            for key, value in (("f_min", lo), ("f_max", hi)):
                if value is None:
                    raise problem("missing", "missing (give it here or in [defaults])", (*at, key))
            if lo is not None and hi is not None and (lo < 0.0 or hi < lo):
                raise problem(
                    "rule",
                    f"f_min = {lo:g} N, f_max = {hi:g} N: need 0 <= f_min <= f_max",
                    (*at, "f_min"),
                )
