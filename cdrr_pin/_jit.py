"""Compiled kernels for the simulation's hot path: numba's ``njit`` with the project's defaults.

The loop's numerics on 3- and 4-vectors (cable wrenches, the interval allocation, the OSQP
certificate, the controllers' arithmetic, the RK4 stage combinations) cost far more in numpy
calls than in arithmetic: each numpy call on a tiny array costs ≈ 0.3-1 µs, a compiled kernel
does the whole block in one call of about the same price. The Pinocchio calls stay as they
are. The tests check every kernel against an independent computation (numpy structure matrix,
SVD null space, numpy certificate, textbook RK4, the controllers' equations written out).

- ``cache=True``: compiled on first use after installation (about 5 s for all of them), in
  ``__pycache__`` beside the sources (or numba's per-user cache when that folder is
  read-only; with neither, compiled in every process, with a warning), then loaded from
  there in a fraction of a second by every process. :func:`cdrr_pin.sim.loop.warm_up`
  compiles them before a timed run or a pool of workers.
- ``error_model="numpy"``: a division by zero gives inf/NaN as in numpy instead of raising;
  every kernel guards its divisions (rank and length checks) before they can happen.
- Set ``NUMBA_DISABLE_JIT=1`` to run the kernels as plain Python (debugging, coverage).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba

F = TypeVar("F", bound=Callable[..., Any])


_uncached: list[str] = []


def kernel(fn: F) -> F:
    """Compile ``fn`` lazily with numba (cached, no fastmath: the same IEEE arithmetic).

    Without a writable cache directory numba refuses ``cache=True``; the kernel is then
    compiled in every process, and one warning says how to give it a cache.
    """
    try:
        return cast(F, numba.njit(cache=True, nogil=True, error_model="numpy")(fn))
    except RuntimeError as exc:  # "cannot cache function ...: no locator available"
        if not _uncached:
            warnings.warn(
                f"numba cannot cache cdrr_pin's compiled kernels ({exc}); they are compiled "
                "in every process (about 5 s). Set NUMBA_CACHE_DIR to a writable folder.",
                RuntimeWarning,
                stacklevel=2,
            )
        _uncached.append(fn.__qualname__)
        return cast(F, numba.njit(cache=False, nogil=True, error_model="numpy")(fn))
