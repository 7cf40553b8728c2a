"""One exception tree for the whole library.

Every error the library raises on bad input derives from :class:`CdrrError`, so a caller can
catch one class. Messages say what was wrong, with the value at fault, and what to change.
Subclasses also derive from the matching built-in (``ValueError``, ``FileNotFoundError``...) so
that code written against the built-ins keeps working.
"""

from __future__ import annotations

from collections.abc import Iterable


def _rebuild(cls: type[CdrrError], args: tuple[object, ...], state: dict[str, object]) -> CdrrError:
    err = cls.__new__(cls, *args)
    err.args = args
    err.__dict__.update(state)
    return err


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


# --- cables ----------------------------------------------------------------------------------


class CableSetError(CdrrError, ValueError):
    """A cable set file or definition is invalid; the message names the cable and field."""

    def __init__(
        self, source: object, problem: str, cable: str | None = None, field: str | None = None
    ) -> None:
        self.source = str(source)
        self.cable = cable
        self.field = field
        self.problem = problem
        where = self.source
        if cable is not None:
            where += f": cable {cable!r}"
        if field is not None:
            where += f", field {field!r}"
        super().__init__(f"{where}: {problem}")


# --- allocation ------------------------------------------------------------------------------


class AllocationError(CdrrError, RuntimeError):
    """A tension allocation failed where the caller asked for strict behaviour."""


class InfeasibleTorque(AllocationError):
    """No tensions within the bounds produce the commanded joint torque."""

    def __init__(self, message: str, wrench_error: float) -> None:
        self.wrench_error = wrench_error
        super().__init__(message)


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
    """The time step is too large for the controller's gains."""


class SimulationDiverged(SimulationError):
    """The state became non-finite; the message names the time and the step."""

    def __init__(
        self, message: str, step: int, time: float, partial_path: str | None = None
    ) -> None:
        self.step = step
        self.time = time
        self.partial_path = partial_path
        super().__init__(message)


class ScenarioError(CdrrError, ValueError):
    """A scenario or sweep file is invalid; the message names the key and the expected value."""

    def __init__(self, source: object, key: str, problem: str) -> None:
        self.source = str(source)
        self.key = key
        self.problem = problem
        super().__init__(f"{self.source}: key {key!r}: {problem}")


class OutputError(CdrrError, OSError):
    """Results could not be written where asked."""


# --- workspace analysis and cable-layout design ---------------------------------------------


class TensionBoundsError(InvalidArgument):
    """Tension bounds that no cable can meet (f_min > f_max, negative or non-finite)."""

    def __init__(self, cable: int, f_min: float, f_max: float, problem: str) -> None:
        self.cable = cable
        self.f_min = f_min
        self.f_max = f_max
        super().__init__(
            f"tension bounds of cable {cable}: f_min = {f_min:g} N, f_max = {f_max:g} N: {problem}"
        )


class TooFewCables(InvalidArgument):
    """A structure matrix with fewer cables than joints (m < n): no torque set has interior."""

    def __init__(self, n: int, m: int) -> None:
        self.n = n
        self.m = m
        super().__init__(
            f"A has {n} rows (joints) and {m} columns (cables): cables only pull, so at least "
            f"{n + 1} cables are needed for {n} joints and the capacity margin needs m >= n; "
            "add cables or remove joints"
        )


class EmptyGrid(InvalidArgument):
    """A workspace grid or configuration list with no configuration in it."""


class AnchorBoxError(InvalidArgument):
    """An anchor box that is inverted, degenerate in a way not asked for, or infinite."""

    def __init__(self, box: str, problem: str) -> None:
        self.box = box
        self.problem = problem
        super().__init__(f"anchor box {box}: {problem}")


class DesignError(CdrrError, ValueError):
    """A design file is invalid; the message names the file and the key."""

    def __init__(self, source: object, key: str, problem: str) -> None:
        self.source = str(source)
        self.key = key
        self.problem = problem
        super().__init__(f"{self.source}: key {key!r}: {problem}")
