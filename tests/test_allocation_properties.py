"""Property-based tests (hypothesis): no allocator lies, for any input.

Random matrices and torques of random magnitudes (1e-300 to 1e308, zeros, NaN, inf), random
shapes and bounds, to every allocator and to :func:`solve_batch`. Each call either raises a named
error of the library (:class:`~cdrr_pin.errors.CdrrError`) or returns tensions that are finite
and within the bounds (the pseudo-inverse ignores bounds by design), with an ``ok`` that agrees
with the residual and bound violation recomputed here, and a status that agrees with ``ok``:
``optimal``/``fallback`` only when the tensions give τ, ``infeasible`` only when they do not.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cdrr_pin.allocation import make_allocator, solve_batch
from cdrr_pin.errors import CdrrError, NonFiniteError, UnsupportedRedundancy

TOL = 1e-9
NAMES = ("osqp", "active-set", "interval", "pinv", "qpsolvers:clarabel")

magnitudes = st.sampled_from([0.0, 1e-300, 1e-12, 1e-3, 1.0, 10.0, 1e6, 1e30, 1e100, 1e200, 1e300])
# |A| beyond 1e6 m is refused (InvalidArgument): a few draws test that, most stay below
a_magnitudes = st.sampled_from([0.0, 1e-300, 1e-100, 1e-12, 1e-3, 0.1, 1.0, 1e3, 1e5, 1e30])
specials = st.sampled_from([math.nan, math.inf, -math.inf])


@st.composite
def problems(draw):  # type: ignore[no-untyped-def]
    n = draw(st.integers(1, 4))
    m = draw(st.integers(max(1, n - 1), n + 4))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    a_scale = draw(a_magnitudes) or 1.0
    t_scale = draw(magnitudes)
    A = rng.standard_normal((n, m)) * a_scale
    if draw(st.booleans()):
        A[:, rng.integers(m)] = 0.0  # a zero column
    if n > 1 and draw(st.booleans()):
        A[-1] = A[0]  # rank-deficient
    tau = rng.standard_normal(n) * t_scale
    if draw(st.integers(0, 9)) == 0:  # some non-finite input
        target = draw(st.sampled_from(["A", "tau"]))
        value = draw(specials)
        if target == "A":
            A[rng.integers(n), rng.integers(m)] = value
        else:
            tau[rng.integers(n)] = value
    lo = float(draw(st.sampled_from([0.0, 1.0, 5.0])))
    hi = float(draw(st.sampled_from([lo, lo + 1.0, 150.0, 1e6, math.inf])))
    return A, tau, lo, max(hi, lo)


def _norm(x: np.ndarray) -> float:
    """‖x‖₂ without overflow of the squares."""
    s = float(np.abs(x).max()) if x.size else 0.0
    return 0.0 if s == 0.0 or not math.isfinite(s) else s * float(np.linalg.norm(x / s))


def _check(alloc, A, tau, lo, hi, bounded=True):  # type: ignore[no-untyped-def]
    F = alloc.tensions
    assert np.isfinite(F).all(), alloc
    if bounded:
        assert np.all(F >= lo - TOL) and np.all(F <= hi + TOL), alloc
    with np.errstate(over="ignore", invalid="ignore"):
        r = A @ F - tau
    tau_norm = _norm(tau)
    residual = _norm(r) if np.isfinite(r).all() else math.inf
    violation = max(float((lo - F).max()), float((F - hi).max()), 0.0)
    tol = TOL * (1.0 + tau_norm)
    # the allocation's own residual is the same number (to rounding)
    if math.isfinite(residual):  # to rounding (summation order): eps times the terms' size
        with np.errstate(over="ignore"):
            size = _norm(np.abs(A) @ np.abs(F)) + tau_norm
        # (+1e-290: a torque below 1e-290 N·m may underflow in the rescaled problem)
        assert alloc.residual == pytest.approx(residual, rel=1e-6, abs=1e-13 * size + 1e-290)
    if residual <= 0.5 * tol and violation <= 0.5 * TOL:
        assert alloc.ok, alloc
    if not (residual <= 2.0 * tol and violation <= 2.0 * TOL):
        assert not alloc.ok, alloc
    if alloc.status in ("optimal", "fallback"):
        assert alloc.ok or residual <= 2.0 * tol, alloc
    if alloc.status == "infeasible":
        assert not alloc.ok, alloc


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(problem=problems(), name=st.sampled_from(NAMES))
def test_no_allocator_lies(problem, name):
    A, tau, lo, hi = problem
    alloc = make_allocator(name, lo, hi)
    finite = bool(np.isfinite(A).all() and np.isfinite(tau).all())
    n, m = A.shape
    try:
        result = alloc.solve(A, tau)
    except NonFiniteError:
        assert not finite
        return
    except UnsupportedRedundancy:
        assert name == "interval" and m != n + 1
        return
    except CdrrError as exc:  # a named error, with a message that says what is wrong
        assert str(exc)
        assert finite
        return
    assert finite
    _check(result, A, tau, lo, hi, bounded=name != "pinv")
    # solve_into on a record gives the same row (the same kernels)
    if name in ("active-set", "interval"):
        from cdrr_pin.allocation import AllocationRecord

        rec = AllocationRecord(1, m)
        fresh = make_allocator(name, lo, hi)
        fresh.solve_into(A, tau, rec, 0)
        np.testing.assert_array_equal(rec.data[0], result.row)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    batch=st.lists(problems(), min_size=1, max_size=4),
    method=st.sampled_from(["active-set", "interval"]),
)
def test_solve_batch_checks_and_never_lies(batch, method):
    n, m = batch[0][0].shape
    same = [p for p in batch if p[0].shape == (n, m)]
    A = np.stack([p[0] for p in same])
    tau = np.stack([p[1] for p in same])
    lo, hi = same[0][2], same[0][3]
    finite = bool(np.isfinite(A).all() and np.isfinite(tau).all())
    try:
        rec = solve_batch(A, tau, lo, hi, method=method)
    except NonFiniteError:
        assert not finite
        return
    except CdrrError as exc:  # e.g. "interval" with m != n + 1, checked before the values
        assert str(exc)
        return
    assert finite
    single = make_allocator(method, lo, hi)
    for k in range(len(same)):
        single.reset()
        one = single.solve(A[k], tau[k])
        np.testing.assert_array_equal(rec.data[k], one.row)
        _check(one, A[k], tau[k], lo, hi)


@pytest.mark.parametrize("bad", [-1.0, math.nan])
def test_solve_batch_refuses_bad_bounds(bad):
    A = np.ones((2, 3, 4))
    with pytest.raises(CdrrError, match="f_min"):
        solve_batch(A, np.ones((2, 3)), bad, 10.0)
