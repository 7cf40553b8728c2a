"""The scenario file: every parameter of a study, as nested typed sections.

A :class:`Scenario` is its file: one attribute per table (``s.simulation.dt``,
``s.trajectory.planner``, ``s.controllers["lyapunov"].params``), each a frozen spec. Degrees
stay as written (``initial.q0_deg``) and are read in radians through properties
(``s.initial.q0``). :meth:`Scenario.with_changes` builds a modified copy and checks it again,
cross-field rules included. The reader is :func:`cdrr_pin.scenario.config.load_scenario`.
"""

from __future__ import annotations

import dataclasses
from typing import Annotated, Any

from pydantic import Field

from cdrr_pin.errors import ScenarioError
from cdrr_pin.schema.actuation import Actuation, SensorsSpec
from cdrr_pin.schema.base import Spec, after, spec
from cdrr_pin.schema.controllers import CaseSpec, ControllerSpec
from cdrr_pin.schema.decode import revalidated
from cdrr_pin.schema.motion import Initial, Robot, Trajectory
from cdrr_pin.schema.patient import PatientSpec, Session
from cdrr_pin.schema.simulation import DisturbanceSpec, Metrics, Simulation, Uncertainty
from cdrr_pin.schema.types import ListOf, Number, Text, problem
from cdrr_pin.schema.workspace import WorkspaceSpec

#: Old flat attributes of ``Scenario`` and where they are now (an error says so).
MOVED = {
    "urdf": "robot.urdf",
    "cables": "robot.cables",
    "hand_frame": "robot.hand_frame",
    "joints": "robot.joints",
    "q0": "initial.q0",
    "path": "trajectory.path",
    "jla": "trajectory.jla",
    "planner": "trajectory.planner",
    "dt": "simulation.dt",
    "integrator": "simulation.integrator",
    "cable_update": "simulation.cable_update",
    "allocator": "simulation.allocator",
    "allocator_options": "simulation.allocator_options",
    "plant": "simulation.plant",
    "track_from": "metrics.track_from",
    "tension_from": "metrics.tension_from",
}


#: Why a patient's arm has no optimal motion (``path = "optimal"``, ``cdrr-pin optimise``).
PATIENT_NOT_OPTIMISED = (
    "an optimal motion of a patient's arm is not supported: the optimiser builds its symbolic "
    "model from a URDF file, and a patient's arm is scaled in code; plan the patient's motion "
    'with path = "cross_body_reach", "waypoints" or "paper", or optimise the arm of a [robot] '
    "urdf without [patient] / [patients.NAME]"
)


@spec
class Scenario(Spec):
    """A validated scenario (a study): the arm, the reference, the loop, the controllers and
    the cases to run."""

    duration: Annotated[float, Number("s", gt=0.0)]
    """Simulated time of each run."""
    controllers: Annotated[dict[str, ControllerSpec], Field(min_length=1)]
    """The controllers, by label ([controllers.LABEL] tables; at least one)."""
    name: Annotated[str, Text()] = ""
    """A label for tables and figures (default: the file's name without .toml)."""
    description: Annotated[str, Text()] = ""
    """What the study is (free text)."""
    robot: Robot = Robot()
    """The arm and its cables."""
    initial: Initial = Initial()
    """The start state."""
    trajectory: Trajectory = Trajectory()
    """The planned reference."""
    simulation: Simulation = Simulation()
    """The fixed-step loop."""
    uncertainty: Uncertainty = Uncertainty()
    """Model uncertainty of the plant."""
    disturbance: DisturbanceSpec = DisturbanceSpec()
    """Ω(t) added to the cable tensions."""
    metrics: Metrics = Metrics()
    """Windows of the integral metrics."""
    actuation: Actuation = Actuation()
    """How the cables are driven: ideal, or elastic cables on winches with a tension loop."""
    sensors: SensorsSpec = SensorsSpec()
    """What the controller measures (default: the exact state)."""
    cases: Annotated[tuple[CaseSpec, ...], ListOf("[[cases]] tables", min_size=1)] = ()
    """The runs ([[cases]] tables; default: one per controller, with the uncertainty and the
    disturbance when the file has them)."""
    workspace: WorkspaceSpec = WorkspaceSpec()
    """What cdrr-pin workspace maps."""
    patient: PatientSpec | None = None
    """The patient of every case (their arm replaces robot.urdf; docs/therapy.md)."""
    patients: dict[str, PatientSpec] = dataclasses.field(default_factory=dict)
    """Several patients by label ([patients.NAME]), each case naming its own."""
    session: Session = Session()
    """The therapy session: the motion repeated in one run."""
    source: str = dataclasses.field(default="<scenario>", init=False, compare=False, repr=False)
    """The file the scenario was read from (for messages); not a key of the file."""

    def __post_init__(self) -> None:
        if not self.cases:
            cases = tuple(
                CaseSpec(
                    name=label,
                    controller=label,
                    uncertainty=bool(self.uncertainty.windows),
                    disturbance=self.disturbance.kind != "none",
                )
                for label in self.controllers
            )
            object.__setattr__(self, "cases", cases)

    @after
    def validate(self) -> None:
        """The rules across sections: the step fits the run, cases name controllers, earlier
        cases and allocators that exist, and no two cases share a name."""
        dt = self.simulation.dt
        control_dt = self.simulation.control_dt
        if control_dt is not None and control_dt > self.duration:
            raise problem(
                "rule",
                f"expected a control period shorter than duration = {self.duration:g} s, "
                f"got {control_dt:g}",
                ("simulation", "control_dt"),
            )
        if dt > self.duration:
            raise problem(
                "rule",
                f"expected a step shorter than duration = {self.duration:g} s, got {dt:g}",
                ("simulation", "dt"),
            )
        times = self.trajectory.waypoints.times
        if times and self.trajectory.planned_path == "waypoints" and times[-1] > self.duration:
            raise problem(
                "rule",
                f"expected times within duration = {self.duration:g} s, got {times[-1]:g}",
                ("trajectory", "waypoints", "times", len(times) - 1),
            )
        names: set[str] = set()
        for i, c in enumerate(self.cases):
            if c.name in names:
                raise problem("rule", f"duplicate case name {c.name!r}", ("cases", i, "name"))
            names.add(c.name)
            if c.same_as is not None:
                if c.same_as not in names or c.same_as == c.name:
                    raise problem(
                        "rule",
                        f"expected the name of an earlier case, got {c.same_as!r}",
                        ("cases", i, "same_as"),
                    )
                continue
            if c.controller not in self.controllers:
                raise problem(
                    "rule",
                    f"expected one of {list(self.controllers)}, got {c.controller!r}",
                    ("cases", i, "controller"),
                )
            self._check_patient(i, c)
        self._check_patients()

    def _check_patient(self, i: int, c: CaseSpec) -> None:
        """A case names a patient that exists, and must when there are several."""
        if c.patient is not None and c.patient not in self.patients:
            known = list(self.patients) or "none ([patients.NAME] tables)"
            raise problem(
                "rule", f"expected one of {known}, got {c.patient!r}", ("cases", i, "patient")
            )
        if c.patient is None and len(self.patients) > 1:
            raise problem(
                "rule", f"missing; name one of {list(self.patients)}", ("cases", i, "patient")
            )

    def _check_patients(self) -> None:
        """[patient] or [patients.NAME], not both; a patient's arm replaces the URDF's, and
        is not one the optimiser can read."""
        if self.patient is not None and self.patients:
            raise problem("rule", "give [patient] or [patients.NAME], not both", ("patients",))
        if self.patient is not None or self.patients:
            for key in ("urdf", "joints", "hand_frame"):
                if key != "hand_frame" and getattr(self.robot, key) is not None:
                    raise problem(
                        "rule", "set by the patient (their arm): remove it", ("robot", key)
                    )
            if self.robot.hand_frame != "hand":
                raise problem(
                    "rule", "set by the patient (their arm): remove it", ("robot", "hand_frame")
                )
            if self.trajectory.path == "optimal":
                raise problem("rule", PATIENT_NOT_OPTIMISED, ("trajectory", "path"))

    # --- reading ------------------------------------------------------------------------

    def case(self, name: str) -> CaseSpec:
        """The case called ``name`` (ScenarioError listing the cases otherwise)."""
        for c in self.cases:
            if c.name == name:
                return c
        raise ScenarioError(
            self.source,
            "cases",
            f"no case {name!r}; cases: " + ", ".join(c.name for c in self.cases),
        )

    def resolved(self, case: CaseSpec) -> CaseSpec:
        """Follow ``same_as`` to the case that is actually simulated."""
        return self.case(case.same_as) if case.same_as else case

    def patient_of(self, case: CaseSpec | None = None) -> PatientSpec | None:
        """The case's patient: the one it names, the only one there is, or None (no patients;
        without a case, the first one)."""
        if self.patient is not None:
            return self.patient
        if not self.patients:
            return None
        if case is None or case.patient is None:
            return next(iter(self.patients.values()))
        return self.patients[case.patient]

    def input_files(self) -> tuple[str, ...]:
        """Every file this scenario reads besides itself, once each in the order met: the URDF,
        the cable set, each patient's own cable set."""
        patients = [self.patient] if self.patient is not None else list(self.patients.values())
        files = [self.robot.urdf, self.robot.cables, *(p.cables for p in patients)]
        return tuple(dict.fromkeys(f for f in files if f is not None))

    def plan_key(self, case: CaseSpec | None = None) -> tuple[Any, ...]:
        """What the planned reference depends on: scenarios with equal keys share one plan.

        The sections the planner reads (the arm, the start, the trajectory), the duration and
        the step the plan is sampled at, and the case's patient's body (their arm); nothing
        else. (An optimal motion, whose tensions are its controls, would depend on the cable
        set too; it has no patient: refused when read, :data:`PATIENT_NOT_OPTIMISED`.)
        """
        patient = self.patient_of(case)
        body: Any = None if patient is None else patient.body
        return (self.robot, self.initial, self.trajectory, self.duration, self.simulation.dt, body)

    # --- changing -----------------------------------------------------------------------

    def with_changes(self, **changes: Any) -> Scenario:
        """A copy with some top-level keys replaced (sections as spec objects), checked again
        (cross-field rules included).

        Raises:
            ScenarioError: A changed value is invalid (the message names the key).
        """
        bad = sorted(set(changes) & set(MOVED))
        if bad:
            raise ScenarioError(
                self.source,
                bad[0],
                f"Scenario.{bad[0]} moved to Scenario.{MOVED[bad[0]]}: change the section "
                f"(with_changes({MOVED[bad[0]].split('.')[0]}=...))",
            )
        data = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}
        data.update(changes)

        def fail(key: str, message: str) -> ScenarioError:
            return ScenarioError(self.source, key, message)

        out = revalidated(lambda: dataclasses.replace(self, **changes), data, fail)
        object.__setattr__(out, "source", self.source)
        return out

    def changed(self, section: str, **changes: Any) -> Scenario:
        """A copy with some keys of one section replaced: ``s.changed("simulation",
        plant="mujoco")``, checked again."""
        current = getattr(self, section)

        def fail(key: str, message: str) -> ScenarioError:
            return ScenarioError(self.source, key, message)

        data = {f.name: getattr(current, f.name) for f in dataclasses.fields(current) if f.init}
        data.update(changes)
        new = revalidated(lambda: dataclasses.replace(current, **changes), data, fail, section)
        return self.with_changes(**{section: new})

    def __getattr__(self, name: str) -> Any:
        if name in MOVED:
            raise AttributeError(
                f"Scenario.{name} moved to Scenario.{MOVED[name]} (the scenario is nested as "
                "its file is)"
            )
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
