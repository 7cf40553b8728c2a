"""One exception tree for the whole library.

Every error the library raises on bad input derives from :class:`CdrrError`, so a caller can
catch one class. Messages say what was wrong, with the value at fault, and what to change.
Subclasses also derive from the matching built-in (``ValueError``, ``FileNotFoundError``...) so
that code written against the built-ins keeps working.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdrr_pin import _error_messages as _msg


def _rebuild(cls: type[CdrrError], args: tuple[object, ...], state: dict[str, object]) -> CdrrError:
    err = cls.__new__(cls, *args)
    err.args = args
    err.__dict__.update(state)
    return err


def _frozen(values: ArrayLike) -> NDArray[np.float64]:
    """A read-only float64 copy (data an exception carries must not change afterwards)."""
    arr = np.array(values, dtype=np.float64)
    arr.setflags(write=False)
    return arr


class CdrrError(Exception):
    """Base class of every error raised by cdrr-pin.

    Errors cross process boundaries intact (the parallel runners re-raise a worker's error in
    the parent): pickling restores the message and the attributes without calling the
    subclass's constructor, whose signature differs from ``args``.
    """

    def __reduce__(self) -> tuple[object, ...]:
        return (_rebuild, (type(self), self.args, dict(self.__dict__)))


# --- model loading ---------------------------------------------------------------------------


class ModelFileError(CdrrError, OSError):
    """A model or data file is missing, unreadable or malformed."""

    def __init__(self, path: object, problem: str) -> None:
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")


class UrdfNotFound(ModelFileError, FileNotFoundError):
    """The URDF path does not exist or cannot be read."""


class MalformedUrdf(ModelFileError):
    """The URDF could not be parsed into a Pinocchio model."""


class FrameNotFound(CdrrError, KeyError):
    """A frame name that the model does not have."""

    def __init__(self, frame: str, available: Iterable[str], where: str = "the model") -> None:
        self.frame = frame
        self.available = sorted(set(available))
        self.where = where
        super().__init__(
            f"frame {frame!r} not found in {where}; frames that exist: "
            + ", ".join(repr(f) for f in self.available)
        )

    def __str__(self) -> str:  # KeyError would quote the whole message otherwise
        return str(self.args[0])


# --- arguments -------------------------------------------------------------------------------


class InvalidArgument(CdrrError, ValueError):
    """An argument has the wrong shape, type or value."""


class ShapeError(InvalidArgument):
    """An array argument has the wrong shape."""

    def __init__(self, name: str, expected: object, got: object) -> None:
        self.name = name
        self.expected = expected
        self.got = got
        super().__init__(f"argument {name!r} must have shape {expected}, got {got}")


class NonFiniteError(InvalidArgument):
    """An array argument contains NaN or infinity."""

    def __init__(self, name: str, where: object) -> None:
        self.name = name
        self.where = where
        super().__init__(f"argument {name!r} contains NaN or inf at index {where}")


class JointRangeError(InvalidArgument):
    """A range of motion that does not fit a joint: reversed, or outside the model's limits.

    Attributes:
        joint: The joint's name.
        bound: ``"lower"`` or ``"upper"``, the bound at fault.
        value: The bound given [rad].
        lower, upper: The joint's limits in the model (the URDF's) [rad].
    """

    def __init__(
        self, joint: str, bound: str, value: float, lower: float, upper: float, problem: str
    ) -> None:
        self.joint = joint
        self.bound = bound
        self.value = value
        self.lower = lower
        self.upper = upper
        super().__init__(f"joint {joint!r}: {problem}")


# --- cables ----------------------------------------------------------------------------------


class CableSetError(CdrrError, ValueError):
    """A cable set file or definition is invalid; the message names the key and the cable.

    Attributes:
        source: The file (or "<cable set>" for a set built in code).
        problem: What is wrong and what to change.
        cable: The cable's name, when one cable is at fault.
        field: The key within that cable (``"anchor"``, ``"winch.radius"``).
        key: The dotted key in the file (``"cable[3].winch.radius"``, ``"defaults.f_min"``).
    """

    def __init__(
        self,
        source: object,
        problem: str,
        cable: str | None = None,
        field: str | None = None,
        *,
        index: int | None = None,
        key: str | None = None,
    ) -> None:
        self.source = str(source)
        self.cable = cable
        self.field = field
        self.problem = problem
        if key is None and index is not None:
            key = f"cable[{index}]" + (f".{field}" if field else "")
        self.key = key
        super().__init__(f"{_msg.cable_set_where(self.source, cable, field, key)}: {problem}")


# --- allocation ------------------------------------------------------------------------------


class AllocationError(CdrrError, RuntimeError):
    """A tension allocation failed where the caller asked for strict behaviour."""


class InfeasibleTorque(AllocationError):
    """No tensions within the bounds produce the commanded joint torque.

    Attributes:
        tau: The commanded joint torque τ [N·m].
        tensions: The closest bounded tensions found [N].
        residual: ‖A F − τ‖ of those tensions [N·m] (also as ``wrench_error``).
    """

    def __init__(self, tau: ArrayLike, tensions: ArrayLike, residual: float) -> None:
        self.tau = _frozen(tau)
        self.tensions = _frozen(tensions)
        self.residual = float(residual)
        super().__init__(
            _msg.infeasible_torque(self.tau.tolist(), self.tensions.tolist(), self.residual)
        )

    @property
    def wrench_error(self) -> float:
        """The residual ‖A F − τ‖ [N·m] (the name the allocators' results use)."""
        return self.residual


class UnsupportedRedundancy(AllocationError, ValueError):
    """An allocator was given a problem whose degree of redundancy it cannot handle."""


class SolverNotFound(AllocationError, ValueError):
    """A QP backend that is not installed was requested."""


# --- planning, control, simulation, scenarios ------------------------------------------------


class PlanningError(CdrrError, ValueError):
    """Invalid planner parameters or joint limits."""


class ControlError(CdrrError, ValueError):
    """Invalid controller parameters."""


class SimulationError(CdrrError, RuntimeError):
    """The simulation could not go on."""


class UnstableTimeStep(SimulationError, ValueError):
    """The time step is too large for the closed loop: its sampled linearisation is unstable.

    Attributes:
        dt, dt_max, spectral_radius: The step refused, the largest stable one [s], ρ at dt.
        controller, joint_torques: The controller's description; the joint torques' (a
            patient's) when the controller alone is stable at ``dt`` (they are at fault).
        continuous_abscissa: The continuous-time loop's largest eigenvalue real part [1/s].
    """

    def __init__(
        self,
        dt: float,
        dt_max: float,
        spectral_radius: float,
        controller: str = "the controller",
        joint_torques: str = "",
        continuous_abscissa: float | None = None,
    ) -> None:
        self.dt, self.dt_max = float(dt), float(dt_max)
        self.spectral_radius, self.controller = float(spectral_radius), controller
        self.joint_torques, self.continuous_abscissa = joint_torques, continuous_abscissa
        super().__init__(_msg.unstable_time_step(**self.__dict__))


class UnresolvedMode(SimulationError, ValueError):
    """A plant step too long for a mode of the plant itself (an elastic cable on its mass, a
    winch on its cable) or a tension loop that its sampling makes unstable.

    Attributes:
        what: The loop or step refused (``"plant step"``, ``"tension loop period"``).
        value: The step or period refused [s].
        mode: The mode at fault, in words (which cable or winch, which frequency).
        works: A step or period that would work [s].
    """

    def __init__(self, what: str, value: float, mode: str, works: float, change: str) -> None:
        self.what, self.value = what, float(value)
        self.mode, self.works = mode, float(works)
        super().__init__(
            f"{what} {self.value:g} s cannot resolve {mode}: use {what} <= {self.works:.3g} s"
            f" ({change})"
        )


class SimulationDiverged(SimulationError):
    """The state became non-finite; the message names the time and the step.

    Attributes:
        step: The step whose state diverged.
        time: Its time [s].
        partial_path: Where the samples computed so far were saved, if they were.
        result: The samples computed so far (a ``SimResult``), if the loop kept them.
    """

    def __init__(
        self,
        message: str,
        step: int,
        time: float,
        partial_path: str | None = None,
        result: Any = None,
    ) -> None:
        self.step = step
        self.time = time
        self.partial_path = partial_path
        self.result = result
        super().__init__(message)


class _KeyedFileError(CdrrError, ValueError):
    """An input file with a value at fault: ``source``, the dotted ``key`` and the ``problem``."""

    def __init__(self, source: object, key: str, problem: str) -> None:
        self.source = str(source)
        self.key = key
        self.problem = problem
        super().__init__(f"{self.source}: key {key!r}: {problem}")


class ScenarioError(_KeyedFileError):
    """A scenario or sweep file is invalid; the message names the key and the expected value."""


class OutputError(CdrrError, OSError):
    """Results could not be written where asked."""


class MissingExtra(CdrrError, ImportError):
    """An optional dependency that a command needs is not installed.

    Attributes:
        module: The module that could not be imported.
        extra: The cdrr-pin extra that installs it.
        purpose: What needed it.
    """

    def __init__(self, module: str, extra: str, purpose: str) -> None:
        self.module = module
        self.extra = extra
        self.purpose = purpose
        super().__init__(_msg.missing_extra(module, extra, purpose))


# --- robustness: sizes, joints, saved results, workers, whole-scenario checks ----------------


class ResultFileError(ModelFileError):
    """A saved result (.npz) is missing, unreadable or not a cdrr-pin result."""


class UnsupportedJoint(CdrrError, ValueError):
    """A joint the pipeline cannot handle (nq ≠ nv: continuous, spherical, free-flyer...)."""

    def __init__(self, source: object, joint: str, kind: str, nq: int, nv: int) -> None:
        self.source = str(source)
        self.joint = joint
        self.kind = kind
        self.nq = nq
        self.nv = nv
        super().__init__(_msg.unsupported_joint(self.source, joint, kind, nq, nv))


class SizeError(InvalidArgument):
    """A run or sweep too large to run; the message gives the size it would need."""

    def __init__(self, what: str, needed: str, limit: str, change: str) -> None:
        self.what = what
        self.needed = needed
        self.limit = limit
        self.change = change
        super().__init__(f"{what}: would need {needed}, more than {limit}; {change}")


class WorkerDied(CdrrError, RuntimeError):
    """A worker process ended while it was running a task."""

    def __init__(self, pid: int, returncode: int | None, task: str) -> None:
        self.pid = pid
        self.returncode = returncode
        self.task = task
        super().__init__(_msg.worker_died(pid, returncode, task))


class InternalError(CdrrError, RuntimeError):
    """A rule inside cdrr-pin was broken: a bug of the library, not of its input. The message
    says which rule; please report it with the command that raised it."""


class ClusterLost(CdrrError, RuntimeError):
    """The connection to the Dask scheduler was lost while tasks ran (it stopped or restarted,
    or the network went away); what was stored before is kept."""


class ScenarioCheckFailed(ScenarioError):
    """Checks of every case before the first one starts found problems (all listed)."""

    def __init__(self, source: object, problems: list[str]) -> None:
        self.problems = list(problems)
        super().__init__(
            source,
            "cases",
            f"{len(self.problems)} problem(s) found before running any case:\n  "
            + "\n  ".join(self.problems),
        )


# --- workspace analysis and cable-layout design ---------------------------------------------


class TensionBoundsError(InvalidArgument):
    """Tension bounds that no cable can meet (f_min > f_max, negative or non-finite)."""

    def __init__(self, cable: int, f_min: float, f_max: float, problem: str) -> None:
        self.cable = cable
        self.f_min = f_min
        self.f_max = f_max
        self.problem = problem
        super().__init__(
            f"tension bounds of cable {cable}: f_min = {f_min:g} N, f_max = {f_max:g} N: {problem}"
        )


class TooFewCables(InvalidArgument):
    """A structure matrix with fewer cables than joints (m < n): no torque set has interior."""

    def __init__(self, n: int, m: int) -> None:
        self.n = n
        self.m = m
        super().__init__(_msg.too_few_cables(n, m))


class EmptyGrid(InvalidArgument):
    """A workspace grid or configuration list with no configuration in it."""


class AnchorBoxError(InvalidArgument):
    """An anchor box that is inverted, degenerate in a way not asked for, or infinite."""

    def __init__(self, box: str, problem: str) -> None:
        self.box = box
        self.problem = problem
        super().__init__(f"anchor box {box}: {problem}")


class DesignError(_KeyedFileError):
    """A design file is invalid; the message names the file and the key."""


# --- patients and therapy (issue 23) ----------------------------------------------------------


class PatientError(CdrrError, ValueError):
    """A patient parameter out of its range; the message names it, its value and the range."""

    def __init__(self, name: str, value: object, problem: str, where: str = "") -> None:
        self.name = name
        self.value = value
        self.problem = problem
        self.where = where
        prefix = f"{where}: " if where else ""
        super().__init__(f"{prefix}patient {name} = {value!r}: {problem}")


# --- CASPR model import (cdrr_pin.caspr) -----------------------------------------------------


class CasprFileError(ModelFileError):
    """A CASPR bodies or cables XML file is missing, malformed, or holds a value out of range.

    The message names the file, the element (its tag, its line and, when it has one, its
    ``num``, ``name`` or ``id``) and what to change.
    """

    def __init__(self, path: object, element: str | None, problem: str) -> None:
        self.element = element
        where = problem if element is None else f"{element}: {problem}"
        super().__init__(path, where)
        self.problem = problem


class CasprUnsupported(CasprFileError):
    """A CASPR feature the importer cannot represent (named, never silently dropped)."""

    def __init__(self, path: object, element: str | None, feature: str, problem: str) -> None:
        self.feature = feature
        super().__init__(path, element, problem)


# --- trajectory optimisation (issue 24) ------------------------------------------------------


class OptimisationError(CdrrError, ValueError):
    """A trajectory optimisation cannot be set up (bad request, no URDF, model mismatch)."""


class OptimisationFailed(OptimisationError):
    """The optimiser found no motion that meets every constraint.

    Attributes:
        status: The solver's status (IPOPT's ``return_status``).
        violations: Constraint group → largest violation at the returned point, in the group's
            unit (``"dynamics"`` [N·m], ``"end hand position"`` [m], ...).
        report: The full text report (also the message).
    """

    def __init__(self, status: str, violations: dict[str, float], report: str) -> None:
        self.status = status
        self.violations = dict(violations)
        self.report = report
        super().__init__(report)


class NameMoved(CdrrError, ImportError):
    """A module or name of an earlier release that moved or was renamed (until version 0.2.0).

    Attributes:
        old: The dotted name that was used, e.g. ``"cdrr_pin.allocation.record"``.
        new: Where it went (a dotted name, or a sentence).
    """

    def __init__(self, old: str, new: str) -> None:
        self.old = old
        self.new = new
        super().__init__(f"{old} moved: use {new} (this notice goes at version 0.2.0)")
