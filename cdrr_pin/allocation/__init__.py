"""Tension allocation: tensions F with A F = τ and f_min ≤ F ≤ f_max (Eqs. 10-15).

Cables can only pull. Given the structure matrix A(q) (nq×m, τ = A F) and a commanded joint
torque τ, an allocator returns an :class:`Allocation`: the tensions and the evidence (status,
residual ‖A F − τ‖, bound violation, margin, iterations, solve time).

Allocators (each ``Allocator(f_min, f_max, **options)``, ``solve(A, tau)``, ``reset()``):

- :class:`OsqpAllocator`: minimum-norm tensions within bounds for any redundancy; one persistent
  OSQP problem, every answer certified, exact fallback (the default, ``"osqp"``).
- :class:`LambdaIntervalAllocator`: the paper's method for one redundant cable, in closed form
  (``"interval"``).
- :class:`PseudoInverseAllocator`: F = A⁺τ, bounds ignored (``"pinv"``).
- :class:`QpsolversAllocator`: any installed qpsolvers backend (``"qpsolvers:<backend>"``).

:func:`solve_batch` solves stacks of one-redundant-cable problems without a Python loop.
"""

from __future__ import annotations

from typing import Any

from numpy.typing import ArrayLike

from cdrr_pin.allocation.base import FEASIBILITY_TOL, Allocation, Allocator, Status
from cdrr_pin.allocation.closed_form import ClosedFormAllocator, ImprovedClosedFormAllocator
from cdrr_pin.allocation.dykstra import DykstraAllocator
from cdrr_pin.allocation.exact import certify, dual_newton, least_wrench_error
from cdrr_pin.allocation.interval import BatchAllocation, LambdaIntervalAllocator, solve_batch
from cdrr_pin.allocation.mujoco_ import TendonProblem, from_mujoco
from cdrr_pin.allocation.osqp_ import OsqpAllocator
from cdrr_pin.allocation.pinv import PseudoInverseAllocator
from cdrr_pin.allocation.polygon import FeasiblePolygonAllocator
from cdrr_pin.allocation.puncture import PunctureAllocator
from cdrr_pin.allocation.qpsolvers_ import QpsolversAllocator, installed_backends
from cdrr_pin.errors import InvalidArgument

DEFAULT_ALLOCATOR = "osqp"
"""Name of the allocator that scenarios use unless they say otherwise."""

ALLOCATOR_NAMES = ("osqp", "interval", "pinv", "qpsolvers:<backend>")
"""Names accepted by :func:`make_allocator`."""

# --- issue 17: the literature's tension-distribution methods (merge into the registry) -------
LITERATURE_ALLOCATORS: dict[str, type[Allocator]] = {
    "closed-form": ClosedFormAllocator,
    "improved-closed-form": ImprovedClosedFormAllocator,
    "puncture": PunctureAllocator,
    "polygon": FeasiblePolygonAllocator,
    "dykstra": DykstraAllocator,
}
"""Registry names of the literature baselines, accepted by :func:`make_allocator` too."""
# --- end of issue 17 -------------------------------------------------------------------------


def make_allocator(name: str, f_min: ArrayLike, f_max: ArrayLike, **options: Any) -> Allocator:
    """Build an allocator from its name (as scenario files and the CLI write it).

    Args:
        name: ``"osqp"``, ``"interval"``, ``"pinv"`` or ``"qpsolvers:<backend>"``.
        f_min: Lower tension bounds [N], scalar or per cable.
        f_max: Upper tension bounds [N], scalar or per cable.
        **options: Keyword arguments of that allocator's constructor.

    Raises:
        InvalidArgument: Unknown name, or an option that allocator does not take.
        SolverNotFound: ``qpsolvers:<backend>`` with a backend that is not installed.
    """
    key = name.strip().lower()
    cls: type[Allocator]
    if key == "osqp":
        cls = OsqpAllocator
    elif key == "interval":
        cls = LambdaIntervalAllocator
    elif key == "pinv":
        cls = PseudoInverseAllocator
    elif key in LITERATURE_ALLOCATORS:  # issue 17
        cls = LITERATURE_ALLOCATORS[key]
    elif key.startswith("qpsolvers:") and key.split(":", 1)[1]:
        options = {**options, "solver": key.split(":", 1)[1]}
        cls = QpsolversAllocator
    else:
        raise InvalidArgument(
            f"unknown allocator {name!r}; valid names: "
            f"{', '.join((*ALLOCATOR_NAMES, *LITERATURE_ALLOCATORS))} "
            f"(installed qpsolvers backends: {', '.join(installed_backends())})"
        )
    try:
        return cls(f_min, f_max, **options)
    except TypeError as exc:
        raise InvalidArgument(f"allocator {name!r} does not take these options: {exc}") from None


__all__ = [
    "ALLOCATOR_NAMES",
    "DEFAULT_ALLOCATOR",
    "FEASIBILITY_TOL",
    "LITERATURE_ALLOCATORS",
    "Allocation",
    "Allocator",
    "BatchAllocation",
    "ClosedFormAllocator",
    "DykstraAllocator",
    "FeasiblePolygonAllocator",
    "ImprovedClosedFormAllocator",
    "LambdaIntervalAllocator",
    "OsqpAllocator",
    "PseudoInverseAllocator",
    "PunctureAllocator",
    "QpsolversAllocator",
    "Status",
    "TendonProblem",
    "certify",
    "dual_newton",
    "from_mujoco",
    "installed_backends",
    "least_wrench_error",
    "make_allocator",
    "solve_batch",
]
