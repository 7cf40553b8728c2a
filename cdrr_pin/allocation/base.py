"""Common interface of the tension allocators: the problem, the result and its evidence.

Every allocator solves the same problem (Eqs. 7, 10-15 of the paper, made a QP):

.. math::

    \\min_F \\; \\tfrac12 \\lVert W (F - F_{ref}) \\rVert^2
    \\quad \\text{s.t.} \\quad A F = \\tau, \\quad \\underline{F} \\le F \\le \\overline{F}

with ``A`` the structure matrix (nq×m, τ = A F, Eqs. 6-9), ``W`` a positive diagonal weight
(default identity), ``F_ref`` a reference (default 0: the minimum-norm tensions) and the box the
cable bounds ``[f_min, f_max]``, narrowed by an optional tension-rate limit
``|F_k − F_{k−1}| ≤ max_rate·dt``.

The allocators know only matrices and bounds: nothing here imports Pinocchio or the robot.
"""

from __future__ import annotations

import abc
import enum
import math
import time
from dataclasses import dataclass, fields
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from cdrr_pin.errors import InfeasibleTorque, InvalidArgument, NonFiniteError, ShapeError

FloatArray = NDArray[np.float64]

_F64 = np.dtype(np.float64)
_SHAPE_3X4 = (3, 4)
_SHAPE_3 = (3,)

FEASIBILITY_TOL = 1e-9
"""Tolerance of :attr:`Allocation.ok`: bounds to 1e-9 N, A F = τ to 1e-9·(1 + ‖τ‖) [N·m]."""

CERTIFY_TOL = 1e-12
"""Backward-error tolerance of a certified answer: exact for a torque within 1e-12·(1 + ‖τ‖)."""


class Status(str, enum.Enum):
    """Outcome of one allocation (a ``str``: ``alloc.status == "optimal"`` works).

    Attributes:
        OPTIMAL: The primary method's answer, verified (bounds, residual, optimality).
        FALLBACK: The primary method failed or could not be verified; an exact method
            (interval method for one redundant cable, dual active-set Newton otherwise) gave it.
        INFEASIBLE: No tensions within the bounds give τ; the tensions are the bounded ones with
            the least wrench error ‖A F − τ‖ (the minimum-norm ones among those).
        UNCONSTRAINED: Bounds ignored on purpose (pseudo-inverse, Eqs. 11-12).
        INACCURATE: A baseline solver's answer that failed verification (no fallback).
    """

    OPTIMAL = "optimal"
    FALLBACK = "fallback"
    INFEASIBLE = "infeasible"
    UNCONSTRAINED = "unconstrained"
    INACCURATE = "inaccurate"

    def __str__(self) -> str:
        return self.value


#: Status codes of the simulation's records (index = code), the order of :class:`Status`.
STATUS_NAMES = tuple(s.value for s in Status)
STATUS_CODES: dict[str, int] = {name: code for code, name in enumerate(STATUS_NAMES)}


@dataclass(frozen=True, slots=True)
class Allocation:
    """Tensions with the evidence that they solve the problem.

    Attributes:
        tensions: Cable tensions F, shape (m,) [N].
        status: See :class:`Status`.
        residual: Equality residual ‖A F − τ‖₂ [N·m].
        bound_violation: Largest violation of the bounds that were imposed (cable bounds narrowed
            by the rate limit), ≥ 0 [N].
        margin: With one redundant cable, the width of the feasible interval of λ in
            F = F_p + ξ λ with ‖ξ‖ = 1 (Eq. 15) [N], negative when infeasible (computed by the
            interval method and by the OSQP allocator's fast path); otherwise the smallest
            distance of the tensions from their bounds [N] (0 when a bound is active, negative
            when one is violated).
        iterations: Iterations of the method that produced the tensions (0 for closed forms).
        solve_time: Wall-clock time of the whole ``solve`` call [s].
        tau_norm: ‖τ‖₂ of the commanded torque [N·m], used by :attr:`ok`.
        method: Which method produced the tensions, e.g. ``"osqp"``, ``"interval"``,
            ``"dual-newton"``, ``"bvls"``, ``"pinv"``.
    """

    tensions: FloatArray
    status: Status
    residual: float
    bound_violation: float
    margin: float
    iterations: int
    solve_time: float
    tau_norm: float
    method: str

    @property
    def wrench_error(self) -> float:
        """Torque the tensions fail to give, ‖A F − τ‖₂ [N·m] (the residual, named for the
        infeasible case where it is the least achievable error)."""
        return self.residual

    @property
    def ok(self) -> bool:
        """True when the tensions are within the bounds (1e-9 N) and A F = τ to 1e-9·(1+‖τ‖)."""
        return self.bound_violation <= FEASIBILITY_TOL and self.residual <= FEASIBILITY_TOL * (
            1.0 + self.tau_norm
        )


def _bounds(name: str, value: ArrayLike) -> FloatArray:
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidArgument(f"{name} must be a number or an array of numbers: {exc}") from None
    if arr.ndim > 1:
        raise ShapeError(name, "() or (m,)", arr.shape)
    if np.isnan(arr).any():
        raise NonFiniteError(name, int(np.flatnonzero(np.isnan(arr))[0]) if arr.ndim else 0)
    return arr


A_T = TypeVar("A_T", bound="Allocator")


class Allocator(abc.ABC):
    """Base class: bounds, reference, weights, rate limit, and the ``solve`` template.

    Subclasses implement :meth:`_solve`. Bounds are validated once here; ``solve`` does only a
    shape check and a finiteness check of τ before calling the method.

    Args:
        f_min: Lower tension bound [N], a scalar or one per cable (≥ 0: cables only pull).
        f_max: Upper tension bound [N], a scalar or one per cable (may be ``inf``).
        weights: Diagonal of W (one positive number per cable, or a scalar); default 1.
        reference: ``None`` (minimum-norm tensions), ``"mid"`` (mid-range (f_min + f_max)/2),
            ``"previous"`` (the previous call's tensions, mid-range before the first call) or an
            array of m tensions [N].
        max_rate: Tension-rate limit [N/s]: |F_k − F_{k−1}| ≤ max_rate·dt as hard bounds.
        dt: Time between two calls [s]; required with ``max_rate``.
        strict: Raise :class:`~cdrr_pin.errors.InfeasibleTorque` instead of returning an
            infeasible allocation.
    """

    name = "allocator"

    _compiled = False
    """Set by subclasses (in ``_on_configure``) whose ``solve_into`` has a compiled 3×4 path."""

    def __init__(
        self,
        f_min: ArrayLike,
        f_max: ArrayLike,
        *,
        weights: ArrayLike | None = None,
        reference: str | ArrayLike | None = None,
        max_rate: float | None = None,
        dt: float | None = None,
        strict: bool = False,
    ) -> None:
        self.f_min = _bounds("f_min", f_min)
        self.f_max = _bounds("f_max", f_max)
        if (self.f_min < 0).any() or not np.isfinite(self.f_min).all():
            raise InvalidArgument(
                f"f_min must be finite and >= 0 N (cables only pull), got {self.f_min}"
            )
        try:
            ok = bool((np.asarray(self.f_max) >= np.asarray(self.f_min)).all())
        except ValueError:
            raise ShapeError("f_max", self.f_min.shape, self.f_max.shape) from None
        if not ok:
            raise InvalidArgument(
                f"f_max must be >= f_min for every cable, got f_min={self.f_min}, "
                f"f_max={self.f_max} [N]"
            )
        self._weights = None if weights is None else _bounds("weights", weights)
        if self._weights is not None and not (
            (self._weights > 0).all() and np.isfinite(self._weights).all()
        ):
            raise InvalidArgument(f"weights must be finite and > 0, got {self._weights}")
        self._reference_mode: str | None
        self._reference_array: FloatArray | None = None
        if reference is None or isinstance(reference, str):
            if reference not in (None, "mid", "previous"):
                raise InvalidArgument(
                    f"reference must be None, 'mid', 'previous' or an array of tensions [N], "
                    f"got {reference!r}"
                )
            self._reference_mode = reference
        else:
            self._reference_mode = "array"
            self._reference_array = _bounds("reference", reference)
            if not np.isfinite(self._reference_array).all():
                raise NonFiniteError("reference", "some entry")
        if max_rate is not None:
            if isinstance(max_rate, bool) or not isinstance(max_rate, int | float):
                raise InvalidArgument(f"max_rate must be a number [N/s], got {max_rate!r}")
            if dt is not None and (isinstance(dt, bool) or not isinstance(dt, int | float)):
                raise InvalidArgument(f"dt must be a number [s], got {dt!r}")
            if not (math.isfinite(max_rate) and max_rate >= 0):
                raise InvalidArgument(f"max_rate must be finite and >= 0 N/s, got {max_rate}")
            if dt is None or not (math.isfinite(dt) and dt > 0):
                raise InvalidArgument(
                    f"max_rate needs the step dt > 0 [s] between calls, got dt={dt}"
                )
        self.max_rate = max_rate
        self.dt = dt
        self.strict = strict
        self._m = -1
        self._lo: FloatArray = np.empty(0)
        self._hi: FloatArray = np.empty(0)
        self._h: FloatArray = np.empty(0)
        self._c: FloatArray = np.empty(0)
        self._lo_list: list[float] = []
        self._hi_list: list[float] = []
        self._h_list: list[float] = []
        self._weighted = False
        self._previous: FloatArray | None = None

    # --- construction helpers ----------------------------------------------------------------

    @classmethod
    def for_robot(cls: type[A_T], robot: Any, **options: Any) -> A_T:
        """Build the allocator with the bounds of a robot's cable set.

        Args:
            robot: Anything with ``tension_bounds`` = (f_min, f_max) arrays [N], e.g.
                ``cdrr_pin.load_robot()``.
            **options: The allocator's other keyword arguments.
        """
        f_min, f_max = robot.tension_bounds
        return cls(f_min, f_max, **options)

    def reset(self) -> None:
        """Forget the previous tensions (rate limit, ``"previous"`` reference, warm start)."""
        self._previous = None

    @property
    def previous(self) -> FloatArray | None:
        """Tensions of the last call [N], or None after construction or :meth:`reset`.

        After a compiled :meth:`solve_into` this is a view of the record row it wrote.
        """
        return self._previous

    def _configure(self, m: int) -> None:
        """Broadcast bounds, weights and reference to m cables (once per problem size)."""
        try:
            lo = np.broadcast_to(self.f_min, (m,)).astype(np.float64)
            hi = np.broadcast_to(self.f_max, (m,)).astype(np.float64)
            h = (
                np.ones(m)
                if self._weights is None
                else np.broadcast_to(self._weights, (m,)).astype(np.float64) ** 2
            )
        except ValueError:
            raise ShapeError(
                "f_min/f_max/weights",
                f"() or ({m},) for {m} cables",
                f"{self.f_min.shape}/{self.f_max.shape}",
            ) from None
        c: FloatArray
        if self._reference_mode == "array":
            assert self._reference_array is not None
            try:
                c = np.broadcast_to(self._reference_array, (m,)).astype(np.float64)
            except ValueError:
                raise ShapeError("reference", (m,), self._reference_array.shape) from None
        elif self._reference_mode in ("mid", "previous"):
            c = 0.5 * (lo + np.where(np.isfinite(hi), hi, lo))
        else:
            c = np.zeros(m)
        self._m = m
        self._lo, self._hi, self._h, self._c = lo, hi, h, c
        # the same values as float lists, for the interval method's per-cable loop (n ≠ 3)
        self._lo_list, self._hi_list = lo.tolist(), hi.tolist()
        self._h_list = h.tolist()
        self._weighted = self._weights is not None or self._reference_mode is not None
        self._on_configure(m)

    def _on_configure(self, m: int) -> None:  # noqa: B027 - optional hook
        """Hook for subclasses: the problem size changed to m cables."""

    def _box(self) -> tuple[FloatArray, FloatArray]:
        """Bounds of this call: cable bounds narrowed by the rate limit around the previous F."""
        prev = self._previous
        if self.max_rate is None or prev is None:
            return self._lo, self._hi
        assert self.dt is not None
        step = self.max_rate * self.dt
        lo = np.maximum(self._lo, prev - step)
        hi = np.minimum(self._hi, prev + step)
        bad = lo > hi  # only when the previous tensions were outside the cable bounds
        if bad.any():
            lo = np.where(bad, np.clip(prev, self._lo, self._hi), lo)
            hi = np.where(bad, lo, hi)
        return lo, hi

    def _target(self) -> FloatArray:
        """Reference F_ref of this call [N]."""
        if self._reference_mode == "previous" and self._previous is not None:
            return self._previous
        return self._c

    # --- solving -----------------------------------------------------------------------------

    def solve(self, A: ArrayLike, tau: ArrayLike) -> Allocation:
        """Allocate tensions F with A F = τ within the bounds.

        Args:
            A: Structure matrix A(q), shape (nq, m) [N·m/N] (τ = A F, Eqs. 6-9).
            tau: Commanded joint torque τ, shape (nq,) [N·m].

        Returns:
            The tensions and their evidence. An infeasible τ gives status ``"infeasible"`` and
            the bounded tensions with the least wrench error (never NaN).

        Raises:
            ShapeError: A is not 2-D or τ does not match its rows.
            NonFiniteError: A or τ contains NaN or inf.
            InfeasibleTorque: Only with ``strict=True``, when τ is infeasible.
        """
        t0 = time.perf_counter()
        try:  # float64 arrays pass as they are; anything else is converted (float32 too)
            A = A if type(A) is np.ndarray and A.dtype is _F64 else np.asarray(A, dtype=_F64)
            tau = tau if type(tau) is np.ndarray and tau.dtype is _F64 else np.asarray(tau, _F64)
        except (TypeError, ValueError) as exc:
            raise ShapeError("A, tau", "(n, m) and (n,) arrays of numbers", str(exc)) from None
        if A.ndim != 2 or tau.shape != (A.shape[0],):
            raise ShapeError("A, tau", "(n, m) and (n,)", f"{A.shape} and {tau.shape}")
        # A finite iff the sum of its entries' squares is (one BLAS call; overflow of huge
        # finite entries falls through to the exact check)
        flat = A.ravel()
        if not math.isfinite(flat.dot(flat)) and not np.isfinite(A).all():
            bad = np.argwhere(~np.isfinite(A))[0]
            raise NonFiniteError("A", tuple(int(i) for i in bad))
        # hypot is inf or nan when an entry is (and finite for finite entries unless ‖τ‖
        # overflows): one C call on the floats instead of numpy reductions on a tiny array
        if not math.isfinite(math.hypot(*tau.tolist())) and not np.isfinite(tau).all():
            raise NonFiniteError("tau", int(np.flatnonzero(~np.isfinite(tau))[0]))
        if A.shape[1] != self._m:
            self._configure(A.shape[1])
        alloc = self._solve(A, tau, t0)
        self._previous = alloc.tensions
        self._raise_if_strict(alloc, tau)
        return alloc

    def _raise_if_strict(self, alloc: Allocation, tau: FloatArray) -> None:
        """With ``strict=True``: an infeasible allocation raises :class:`InfeasibleTorque`."""
        if self.strict and alloc.status is Status.INFEASIBLE:
            raise InfeasibleTorque(tau, alloc.tensions, alloc.residual)

    def _compiled_ok(self, A: Any, tau: Any, rec: Any, k: int) -> bool:
        """May ``solve_into`` take a compiled 3×4 path? Checks what the kernels cannot: the
        configuration (see ``_compiled``), no rate limit, float64 arrays of shapes (3, 4) and
        (3,), a float64 record of 7 columns and a row k inside it."""
        return (
            self._compiled
            and self.max_rate is None
            and type(A) is np.ndarray
            and type(tau) is np.ndarray
            and type(rec) is np.ndarray
            and A.shape == _SHAPE_3X4
            and tau.shape == _SHAPE_3
            and A.dtype is _F64
            and tau.dtype is _F64
            and rec.dtype is _F64
            and rec.ndim == 2
            and rec.shape[1] == 7
            and 0 <= k < rec.shape[0]
        )

    def solve_into(self, A: FloatArray, tau: FloatArray, rec: FloatArray, k: int) -> None:
        """:meth:`solve` for the simulation loop: its answer written into row k of ``rec``.

        ``rec[k] = [F (m) [N], status code (:data:`STATUS_CODES`), residual [N·m], margin]``.
        The same tensions and evidence as :meth:`solve` (subclasses may use a compiled kernel
        for the common case and must then give the same answer to rounding); no
        :class:`Allocation` object is made. The checks and errors are those of :meth:`solve`:
        anything a compiled path does not accept (other shapes or dtypes, non-finite input)
        goes through :meth:`solve`.

        Raises:
            ShapeError: ``rec`` is not a 2-D array of m + 3 columns.
            InvalidArgument: ``k`` is not a row of ``rec``.
            (and what :meth:`solve` raises)
        """
        write_record(rec, k, self.solve(A, tau))

    @abc.abstractmethod
    def _solve(self, A: FloatArray, tau: FloatArray, t0: float) -> Allocation:
        """Solve one checked problem; ``t0`` is the ``perf_counter`` at the start of solve."""


def write_record(rec: FloatArray, k: int, alloc: Allocation) -> None:
    """rec[k] = [F, status code, residual, margin] (see :meth:`Allocator.solve_into`).

    Raises:
        ShapeError: ``rec`` is not a 2-D array of m + 3 columns.
        InvalidArgument: ``k`` is not a row of ``rec``.
    """
    m = alloc.tensions.size
    shape = np.shape(rec)
    if len(shape) != 2 or shape[1] != m + 3:
        raise ShapeError("rec", f"(k, {m + 3}): [F ({m}), status, residual, margin]", shape)
    if not 0 <= k < shape[0]:
        raise InvalidArgument(f"row k = {k} is outside the record's {shape[0]} rows")
    row = rec[k]
    row[:m] = alloc.tensions
    row[m] = STATUS_CODES[alloc.status]
    row[m + 1] = alloc.residual
    row[m + 2] = alloc.margin


def evidence(
    A: FloatArray, tau: FloatArray, F: FloatArray, lo: FloatArray, hi: FloatArray
) -> tuple[float, float, float]:
    """Residual ‖A F − τ‖ [N·m], largest bound violation [N] and smallest slack [N] of F."""
    r = A @ F - tau
    residual = math.sqrt(r.dot(r))  # = np.linalg.norm(r), bit for bit, without its overhead
    worst = max((lo - F).max(), (F - hi).max()).item()
    return residual, max(worst, 0.0), -worst


_ALLOCATION_FIELDS = (
    "tensions",
    "status",
    "residual",
    "bound_violation",
    "margin",
    "iterations",
    "solve_time",
    "tau_norm",
    "method",
)
if tuple(f.name for f in fields(Allocation)) != _ALLOCATION_FIELDS:  # pragma: no cover
    raise ImportError("new_allocation must set every field of Allocation, in order")
_SETTERS = tuple(getattr(Allocation, name).__set__ for name in _ALLOCATION_FIELDS)


def new_allocation(
    tensions: FloatArray,
    status: Status,
    residual: float,
    bound_violation: float,
    margin: float,
    iterations: int,
    solve_time: float,
    tau_norm: float,
    method: str,
) -> Allocation:
    """``Allocation(...)`` for the hot path: the same frozen object, built in half the time.

    A frozen dataclass's ``__init__`` sets each field through ``object.__setattr__``
    (≈ 1.3 µs for nine fields); this sets the slots through their descriptors (≈ 0.7 µs).
    """
    alloc = object.__new__(Allocation)
    s0, s1, s2, s3, s4, s5, s6, s7, s8 = _SETTERS
    s0(alloc, tensions)
    s1(alloc, status)
    s2(alloc, residual)
    s3(alloc, bound_violation)
    s4(alloc, margin)
    s5(alloc, iterations)
    s6(alloc, solve_time)
    s7(alloc, tau_norm)
    s8(alloc, method)
    return alloc


def make_allocation(
    A: FloatArray,
    tau: FloatArray,
    F: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    status: Status,
    method: str,
    t0: float,
    iterations: int = 0,
    margin: float | None = None,
) -> Allocation:
    """Build an :class:`Allocation` with its evidence computed from F."""
    residual, violation, slack = evidence(A, tau, F, lo, hi)
    return new_allocation(
        F,
        status,
        residual,
        violation,
        slack if margin is None else margin,
        iterations,
        time.perf_counter() - t0,
        math.sqrt(tau.dot(tau)),
        method,
    )
