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


def compiled_for(fn: F, *example: Any) -> F:
    """``fn``'s machine code for the argument types of ``example``, without numba's dispatch.

    A numba kernel called through its dispatcher resolves the type of every argument on every
    call: about 0.15 µs plus 0.05 µs per array, which on the loop's tiny arrays costs more than
    the arithmetic. The simulation loop calls about ten kernels per step, always with the same
    array objects (its own records and work arrays), so it resolves the types once, here, and
    calls the compiled code directly.

    The returned function does **not** check its arguments: an array of another dtype, number
    of dimensions or layout than the example's is read as if it had the example's (wrong
    numbers, not an error). Use it only where the caller owns the arrays, or after checking
    dtype, shape and contiguity. The example arguments are only typed, not passed to ``fn``.
    With ``NUMBA_DISABLE_JIT=1`` (no dispatcher) ``fn`` itself is returned.
    """
    compile_ = getattr(fn, "compile", None)
    if compile_ is None:  # NUMBA_DISABLE_JIT=1: a plain Python function
        return fn
    return cast(F, compile_(tuple(numba.typeof(a) for a in example)))
