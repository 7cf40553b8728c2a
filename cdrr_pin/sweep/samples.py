"""Draw sample i's parameters from ``(seed, i)`` alone.

Sample i uses its own generator ``numpy.random.default_rng([seed, i])`` and draws the random
parameters in the file's order, one number each. So a sample is reproducible alone, and does
not depend on the number of samples, the number of workers or the order the runs finish in.
Grid parameters take the point ``i mod size`` of their Cartesian product (first parameter
slowest), without consuming random numbers.
"""

from __future__ import annotations

import math

import numpy as np

from cdrr_pin.sweep.config import ParameterSpec, Sweep


def grid_size(sweep: Sweep) -> int:
    """Number of points of the grid parameters' Cartesian product (1 without grids)."""
    return math.prod(len(p.values) for p in sweep.parameters if p.distribution == "grid")


def _draw(p: ParameterSpec, rng: np.random.Generator) -> float:
    if p.distribution == "uniform":
        return float(rng.uniform(p.low, p.high))
    if p.distribution == "loguniform":
        return float(math.exp(rng.uniform(math.log(p.low), math.log(p.high))))
    if p.distribution == "normal":
        return float(min(max(rng.normal(p.mean, p.std), p.low), p.high))
    if p.distribution == "choice":
        return p.values[int(rng.integers(len(p.values)))]
    return p.values[0]  # fixed


def sample_parameters(sweep: Sweep, index: int) -> dict[str, float]:
    """The parameters of sample ``index`` (0-based), by name, in the sweep's units.

    Raises:
        IndexError: ``index`` is negative.
    """
    if index < 0:
        raise IndexError(f"sample index must be >= 0, got {index}")
    rng = np.random.default_rng([sweep.seed, index])
    point = index % grid_size(sweep)
    grids = [p for p in sweep.parameters if p.distribution == "grid"]
    strides: dict[str, int] = {}
    stride = 1
    for p in reversed(grids):
        strides[p.name] = stride
        stride *= len(p.values)
    out: dict[str, float] = {}
    for p in sweep.parameters:
        if p.distribution == "grid":
            out[p.name] = p.values[(point // strides[p.name]) % len(p.values)]
        else:
            out[p.name] = _draw(p, rng)
    return out
