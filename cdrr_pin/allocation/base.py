"""Common interface of the tension allocators: the ``solve`` template and the problem's checks.

Every allocator solves the same problem (Eqs. 7, 10-15 of the paper, made a QP):

.. math::

    \\min_F \\; \\tfrac12 \\lVert W (F - F_{ref}) \\rVert^2
    \\quad \\text{s.t.} \\quad A F = \\tau, \\quad \\underline{F} \\le F \\le \\overline{F}

with ``A`` the structure matrix (nq×m, τ = A F, Eqs. 6-9), ``W`` a positive diagonal weight
(default identity), ``F_ref`` a reference (default 0: the minimum-norm tensions) and the box the
cable bounds ``[f_min, f_max]``, narrowed by an optional tension-rate limit
``|F_k − F_{k−1}| ≤ max_rate·dt`` (all but A and τ in one
:class:`~cdrr_pin.allocation.box.TensionBox`). What they return is in
:mod:`cdrr_pin.allocation.result`.

The allocators know only matrices and bounds: nothing here imports Pinocchio or the robot.
"""

from __future__ import annotations

import math
import time
from typing import Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike

from cdrr_pin._moved import moved_getattr
from cdrr_pin._types import FloatArray
from cdrr_pin.allocation._kernels import certificate as _certificate
from cdrr_pin.allocation._kernels import layout as _layout
from cdrr_pin.allocation._kernels import linalg as _linalg
from cdrr_pin.allocation.box import BOX_FIELDS, TensionBox, as_box
from cdrr_pin.allocation.result import (
    MAX_STRUCTURE,
    STATUS_CODES,
    Allocation,
    AllocationRecord,
    Status,
    new_row,
    view_allocation,
)
from cdrr_pin.allocation.row_kernels import row_kernel
from cdrr_pin.errors import (
    AllocationError,
    InfeasibleTorque,
    InvalidArgument,
    NonFiniteError,
    ShapeError,
)

_F64 = np.dtype(np.float64)
_ST = _layout.STATUS
_RES = _layout.RESIDUAL
_WIDTH = _layout.WIDTH


class _RowKernel:
    """An allocator's entry point of :func:`row_kernel`, bound on first access (then an
    instance attribute: the loop reads a plain attribute, no descriptor call)."""

    def __init__(self, kernel: str) -> None:
        self.kernel = kernel

    def __set_name__(self, owner: type, name: str) -> None:
        self.attr = name

    def __get__(self, obj: object, owner: type | None = None) -> Any:
        if obj is None:
            return self
        fn = row_kernel(self.kernel)
        obj.__dict__[self.attr] = fn
        return fn


A_T = TypeVar("A_T", bound="Allocator")


class Allocator:
    """Base class: the :class:`~cdrr_pin.allocation.box.TensionBox` and the ``solve`` template.

    Subclasses implement :meth:`_solve` (or :meth:`_solve_row`) and :meth:`_options`. The box
    is validated once, by :class:`~cdrr_pin.allocation.box.TensionBox`; ``solve`` does only a
    shape check and a finiteness check of τ before calling the method.

    Args:
        f_min: Lower tension bound [N], a scalar or one per cable (≥ 0: cables only pull), or
            a whole :class:`~cdrr_pin.allocation.box.TensionBox` (bounds, weights, reference,
            rate limit; then no ``f_max``).
        f_max: Upper tension bound [N], a scalar or one per cable (may be ``inf``).
        strict: Raise :class:`~cdrr_pin.errors.InfeasibleTorque` instead of returning an
            infeasible allocation.
    """

    name = "allocator"

    def __init__(
        self,
        f_min: ArrayLike | TensionBox,
        f_max: ArrayLike | None = None,
        *,
        strict: bool = False,
    ) -> None:
        self.box = as_box(f_min, f_max)
        self._check_box(self.box)
        self.strict = strict
        self._m = -1
        self._lo: FloatArray = np.empty(0)
        self._hi: FloatArray = np.empty(0)
        self._h: FloatArray = np.empty(0)
        self._c: FloatArray = np.empty(0)
        self._weighted = self.box.weighted
        self._reference_mode = self.box.reference_mode
        box = self.box
        # [N] the rate limit's step per call, or None (read on every call: a plain attribute)
        self._rate_step = None if box.max_rate is None else box.max_rate * box.dt  # type: ignore[operator]
        self._previous: FloatArray | None = None

    @property
    def f_min(self) -> FloatArray:
        """Lower tension bounds [N] (scalar or per cable), from :attr:`box`."""
        return self.box.f_min

    @property
    def f_max(self) -> FloatArray:
        """Upper tension bounds [N] (scalar or per cable), from :attr:`box`."""
        return self.box.f_max

    @property
    def max_rate(self) -> float | None:
        """Tension-rate limit [N/s] of :attr:`box`, or None."""
        return self.box.max_rate

    @property
    def dt(self) -> float | None:
        """Time between two calls [s] of :attr:`box` (with a rate limit), or None."""
        return self.box.dt

    def params(self) -> dict[str, object]:
        """The allocator's parameters, JSON values, for records (includes ``name``): the box,
        ``strict`` and the allocator's own options."""
        return {"name": self.name, **self.box.params(), "strict": self.strict, **self._options()}

    def _options(self) -> dict[str, object]:
        """The allocator's own options as JSON values (subclasses with options override)."""
        return {}

    def _check_box(self, box: TensionBox) -> None:
        """Hook: refuse a box this method cannot honour (raise :class:`InvalidArgument`)."""

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self.params().items() if k != "name")
        return f"{type(self).__name__}({inner})"

    _exact_into: Any = _RowKernel("exact_into")
    _interval_into: Any = _RowKernel("interval_into")
    _inputs_ok: Any = _RowKernel("inputs_ok")
    _exact_into_packed: Any = _RowKernel("exact_into_packed")
    _KERNEL_FIELDS = ("_exact_into", "_interval_into", "_inputs_ok", "_exact_into_packed")
    """Entry points of :func:`row_kernel`, bound on first use (per instance, not pickled)."""

    def row_kernels(self) -> tuple[str, ...]:
        """The :data:`_KERNEL_FIELDS` this allocator's solves may bind, fallbacks included:
        :func:`cdrr_pin.sim.loop.warm_up` compiles these (and only these) before a run, so that
        no step compiles and a pool's workers load them from the cache. The base class's
        row check only; allocators with compiled row solvers add theirs."""
        return ("_inputs_ok",) if self._row_solver else ()

    def __getstate__(self) -> dict[str, Any]:
        """The state without the compiled kernels' entry points (they do not pickle)."""
        state = self.__dict__.copy()
        for name in self._KERNEL_FIELDS:
            state.pop(name, None)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)  # the kernels bind again on first use

    # --- construction helpers ----------------------------------------------------------------

    @classmethod
    def for_robot(cls: type[A_T], robot: Any, **options: Any) -> A_T:
        """Build the allocator with the bounds of a robot's cable set.

        Args:
            robot: Anything with ``tension_bounds`` = (f_min, f_max) arrays [N], e.g.
                ``cdrr_pin.load_robot()``.
            **options: The box's keywords (``weights``, ``reference``, ``max_rate``, ``dt``)
                and the allocator's own.
        """
        f_min, f_max = robot.tension_bounds
        box = {k: options.pop(k) for k in BOX_FIELDS if k in options}
        return cls(TensionBox(f_min, f_max, **box), **options)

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
        self._lo, self._hi, self._h, self._c = self.box.for_cables(m)
        self._m = m
        self._on_configure(m)

    def _on_configure(self, m: int) -> None:
        """Hook for subclasses: the problem size changed to m cables."""

    def _box(self) -> tuple[FloatArray, FloatArray]:
        """Bounds of this call: cable bounds narrowed by the rate limit around the previous F."""
        step = self._rate_step
        if step is None:
            return self._lo, self._hi
        prev = self._previous
        if prev is None:
            return self._lo, self._hi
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
            ShapeError: A is not 2-D with at least one row and column, or τ does not match it.
            NonFiniteError: A or τ contains NaN or inf.
            InfeasibleTorque: Only with ``strict=True``, when τ is infeasible.
        """
        t0 = time.perf_counter()
        A, tau = checked_problem(A, tau)
        if A.shape[1] != self._m:
            self._configure(A.shape[1])
        alloc = self._solve(A, tau, t0)
        self._previous = alloc.tensions
        self._raise_if_strict(alloc.row, tau)
        return alloc

    def _raise_if_strict(self, row: FloatArray, tau: FloatArray) -> None:
        """With ``strict=True``: an infeasible allocation raises :class:`InfeasibleTorque`."""
        m = self._m
        if self.strict and row[m + _ST] == _layout.INFEASIBLE:
            raise InfeasibleTorque(tau, row[:m], float(row[m + _RES]))

    def solve_into(self, A: FloatArray, tau: FloatArray, record: AllocationRecord, k: int) -> None:
        """:meth:`solve` for the simulation loop: its answer written into row k of ``record``.

        The same code as :meth:`solve` (allocators with a compiled kernel run it on the
        record's row directly, :meth:`solve` runs it on a row of its own), so both give the
        same tensions and evidence bit for bit; no :class:`Allocation` object is made. The
        checks and errors are those of :meth:`solve`.

        Raises:
            InvalidArgument: ``record`` is not an :class:`AllocationRecord`, or ``k`` is not one
                of its rows.
            ShapeError: The record is not for A's number of cables.
            (and what :meth:`solve` raises)
        """
        m = self._m
        if (  # the loop's case, checked inline (the same checks as below, in one expression)
            self._row_solver
            and type(record) is AllocationRecord
            and type(A) is np.ndarray
            and type(tau) is np.ndarray
            and type(k) is int
            and A.dtype is _F64
            and tau.dtype is _F64
            and A.ndim == 2
            and A.shape[1] == m == record._m
            and tau.ndim == 1
            and tau.shape[0] == A.shape[0]
            and 0 <= k < record._data.shape[0]
            and A.flags.c_contiguous
            and tau.flags.c_contiguous
            and record._data.flags.writeable
            and self._inputs_ok(A, tau, MAX_STRUCTURE)
        ):
            row = record._data[k]
            self._solve_row(A, tau, row)
            self._previous = row[:m]
            if self.strict:
                self._raise_if_strict(row, tau)
            return
        if type(record) is not AllocationRecord:
            raise InvalidArgument(
                f"solve_into writes into an AllocationRecord, got {type(record).__name__}"
            )
        record.check_row(k)
        if not record.data.flags.writeable:
            raise InvalidArgument("solve_into cannot write into a read-only AllocationRecord")
        if not self._row_solver:
            alloc = self.solve(A, tau)
            record.write(k, alloc)
            self._previous = record.data[k, : record.m]
            return
        A, tau = checked_problem(A, tau)
        m = A.shape[1]
        if m != record.m:
            raise ShapeError("record", f"a record for {m} cables", f"{record.m} cables")
        if m != self._m:
            self._configure(m)
        row = record.data[k]
        self._solve_row(A, tau, row)
        self._previous = row[:m]
        self._raise_if_strict(row, tau)

    _row_solver = False
    """True for allocators that implement :meth:`_solve_row` (their ``_solve`` is then built
    on it)."""

    def _solve_row(self, A: FloatArray, tau: FloatArray, row: FloatArray) -> str:
        """Solve one checked problem into a record row; returns the method's name."""
        raise NotImplementedError  # pragma: no cover

    def _solve(self, A: FloatArray, tau: FloatArray, t0: float) -> Allocation:
        """Solve one checked problem; ``t0`` is the ``perf_counter`` at the start of solve.

        Subclasses implement this (building the result with :func:`make_allocation`) or,
        for a compiled path shared with :meth:`solve_into`, :meth:`_solve_row`.
        """
        if not self._row_solver:
            raise NotImplementedError(
                f"{type(self).__name__} implements neither _solve nor _solve_row"
            )
        row = new_row(self._m)
        method = self._solve_row(A, tau, row)
        return view_allocation(
            row, self._m, method, time.perf_counter() - t0, math.hypot(*tau.tolist())
        )


def checked_problem(A: ArrayLike, tau: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """A and τ as C-contiguous float64 arrays of shapes (n, m) and (n,), finite.

    Raises:
        ShapeError: Not arrays of numbers, or shapes that do not match (n, m ≥ 1).
        NonFiniteError: NaN or inf in A or τ (the index of the first one).
        InvalidArgument: An entry of A beyond :data:`MAX_STRUCTURE`.
    """
    try:  # float64 C arrays pass as they are; anything else is converted (float32 too)
        if not (type(A) is np.ndarray and A.dtype is _F64 and A.flags.c_contiguous):
            A = np.ascontiguousarray(A, dtype=_F64)
        if not (type(tau) is np.ndarray and tau.dtype is _F64 and tau.flags.c_contiguous):
            tau = np.ascontiguousarray(tau, dtype=_F64)
    except (TypeError, ValueError) as exc:
        raise ShapeError("A, tau", "(n, m) and (n,) arrays of numbers", str(exc)) from None
    if A.ndim != 2 or tau.shape != (A.shape[0],) or A.size == 0:
        raise ShapeError("A, tau", "(n, m) and (n,) with n, m >= 1", f"{A.shape} and {tau.shape}")
    if _linalg.inputs_ok(A, tau, MAX_STRUCTURE):  # one compiled pass: the common case
        return A, tau
    if not np.isfinite(A).all():
        bad = np.argwhere(~np.isfinite(A))[0]
        raise NonFiniteError("A", tuple(int(i) for i in bad))
    if not np.isfinite(tau).all():
        raise NonFiniteError("tau", int(np.flatnonzero(~np.isfinite(tau))[0]))
    bad = np.argwhere(np.abs(A) > MAX_STRUCTURE)[0]
    raise InvalidArgument(
        f"structure matrix entry A{tuple(int(i) for i in bad)} = {A[tuple(bad)]:.3g} is "
        f"beyond {MAX_STRUCTURE:g} N·m/N: its entries are lever arms in metres; check the "
        "cable geometry or the units"
    )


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
    interval_width: float | None = None,
) -> Allocation:
    """Build an :class:`Allocation` with its evidence computed from F.

    The evidence (residual, bound violation, slack and, for one redundant cable, the width of
    the λ interval around F) is computed by the engine's kernel. ``interval_width``, when
    given, is stored instead of the computed one (an allocator that knows the width of τ's
    interval, e.g. a negative one for an infeasible τ) [N].

    Raises:
        AllocationError: F is not finite (an allocator must never return NaN or inf).
    """
    n, m = A.shape
    F = np.ascontiguousarray(F, dtype=_F64)
    if F.shape != (m,):
        raise ShapeError("tensions", (m,), F.shape)
    if not np.isfinite(F).all():
        raise AllocationError(
            f"{method} produced non-finite tensions {F.tolist()} for tau={tau.tolist()} N·m; "
            "the torque or the structure matrix is out of the range this method handles"
        )
    row = new_row(m)
    _certificate.evidence_into(
        A,
        tau,
        F,
        np.ascontiguousarray(lo, _F64),
        np.ascontiguousarray(hi, _F64),
        float(STATUS_CODES[status]),
        int(iterations),
        row,
    )
    if interval_width is not None and m == n + 1:
        row[m + _WIDTH] = interval_width
    return view_allocation(row, m, method, time.perf_counter() - t0, math.hypot(*tau.tolist()))


__getattr__ = moved_getattr(__name__)
