"""Compiled kernels for the simulation's hot path: numba's ``njit`` with the project's defaults.

The loop's numerics on 3- and 4-vectors (cable wrenches, the interval allocation, the OSQP
certificate, the RK4 stage combinations) cost far more in numpy calls than in arithmetic:
each numpy call on a tiny array costs ≈ 0.3-1 µs, a compiled kernel does the whole block in
one call of about the same price. Every kernel has a plain-numpy or plain-float twin that the
tests compare it against.

- ``cache=True``: compiled once per installation (in ``__pycache__``, or numba's per-user cache
  when the package folder is read-only), loaded in well under a second afterwards.
- ``error_model="numpy"``: a division by zero gives inf/NaN as in numpy instead of raising;
  every kernel guards its divisions (rank and length checks) before they can happen.
- Set ``NUMBA_DISABLE_JIT=1`` to run the kernels as plain Python (debugging, coverage).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

F = TypeVar("F", bound=Callable[..., Any])


def kernel(fn: F) -> F:
    """Compile ``fn`` lazily with numba (cached, no fastmath: the same IEEE arithmetic)."""
    return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy")(fn))
