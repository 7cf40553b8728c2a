"""The dual active-set method's exact line search against the derivative written out.

Along ν + t d the dual's derivative is φ'(t) = Σ_j s_j clip(z_j − t s_j / h_j, lo_j, hi_j) − τᵀd
with s = Aᵀd: piecewise linear and non-increasing. The line search returns the t ≥ 0 where it
reaches 0 (found by walking its breakpoints in increasing order), inf when it stays positive.
Here φ' is evaluated directly, on problems with many breakpoints in shuffled order.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cdrr_pin.allocation._kernels.active_set import _line_search


def _slope(A, tau, h, lo, hi, z, d, t):
    s = A.T @ d
    return float(s @ np.clip(z - t * s / h, lo, hi) - tau @ d)


@pytest.mark.parametrize("seed", range(40))
def test_the_step_is_where_the_dual_derivative_reaches_zero(seed):
    rng = np.random.default_rng(seed)
    n, m = 3, int(rng.integers(4, 16))  # up to 30 breakpoints
    A = rng.normal(size=(n, m))
    h = rng.uniform(0.5, 2.0, m)
    lo = rng.uniform(0.0, 5.0, m)
    hi = lo + rng.uniform(1.0, 50.0, m)
    z = rng.uniform(-20.0, 80.0, m)
    d = rng.normal(size=n)
    tau = A @ rng.uniform(lo, hi) * rng.uniform(0.2, 1.0)
    slope0 = _slope(A, tau, h, lo, hi, z, d, 0.0)
    t = _line_search(A, tau, h, lo, hi, z, d, slope0)
    if slope0 <= 0.0:
        assert t == 0.0
        return
    if math.isinf(t):  # φ' stays positive: it is so beyond the last breakpoint too
        s = A.T @ d
        far = 10.0 * max(abs((z - b) * h / s).max() for b in (lo, hi))
        assert _slope(A, tau, h, lo, hi, z, d, far) > 0.0
        return
    assert t > 0.0
    scale = float(np.abs(A.T @ d).sum() * np.abs(hi).max() + abs(tau @ d))
    delta = 1e-6 * max(t, 1.0)
    assert _slope(A, tau, h, lo, hi, z, d, max(t - delta, 0.0)) >= -1e-9 * scale
    assert _slope(A, tau, h, lo, hi, z, d, t + delta) <= 1e-9 * scale
    assert abs(_slope(A, tau, h, lo, hi, z, d, t)) <= 1e-6 * scale
