"""The kernels say on the terminal when they compile (a cache miss), once per process."""

from __future__ import annotations

import io

import pytest
from numba.core.caching import FunctionCache

import cdrr_pin._jit as jit
from cdrr_pin.allocation._kernels import linalg


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(("stream", "shown"), [(_Terminal(), True), (io.StringIO(), False)])
def test_a_cache_miss_prints_the_notice_once_on_a_terminal(monkeypatch, stream, shown) -> None:
    cache = linalg.inputs_ok._cache  # a kernel's KernelCache
    assert isinstance(cache, jit.KernelCache)
    monkeypatch.setattr(jit, "_noticed", [])
    monkeypatch.setattr(jit.sys, "stderr", stream)
    hit = object()
    monkeypatch.setattr(FunctionCache, "load_overload", lambda self, sig, ctx: hit)
    assert cache.load_overload(None, None) is hit  # loaded from the cache: nothing said
    assert stream.getvalue() == ""
    monkeypatch.setattr(FunctionCache, "load_overload", lambda self, sig, ctx: None)
    assert cache.load_overload(None, None) is None  # a miss: numba compiles next
    assert cache.load_overload(None, None) is None
    expected = jit.COMPILING_NOTICE + "\n" if shown else ""
    assert stream.getvalue() == expected  # once, and only on a terminal


def test_an_allocator_binds_only_the_kernels_it_uses(paper_robot) -> None:
    """Compile only what a call needs: a feasible torque by the interval method never touches
    the exact method's entry points (the largest compile with a cold cache)."""
    import pickle

    import numpy as np

    from cdrr_pin import paper
    from cdrr_pin.allocation import LambdaIntervalAllocator

    alloc = LambdaIntervalAllocator.for_robot(paper_robot)
    assert not {"_exact_into", "_exact_into_packed", "_interval_into"} & set(vars(alloc))
    A, tau = paper_robot.structure_matrix(paper.PHI0), paper_robot.gravity(paper.PHI0)
    first = alloc.solve(A, tau)
    assert first.status == "optimal" and first.method == "interval"
    assert "_interval_into" in vars(alloc) and "_exact_into" not in vars(alloc)
    again = pickle.loads(pickle.dumps(alloc))  # the entry points do not travel; they rebind
    assert "_interval_into" not in vars(again)
    np.testing.assert_array_equal(again.solve(A, tau).tensions, first.tensions)


@pytest.mark.parametrize(
    ("name", "options", "bound"),
    [
        ("active-set", {}, {"_inputs_ok", "_exact_into_packed"}),
        ("active-set", {"max_rate": 1e3, "dt": 1e-3}, {"_inputs_ok", "_exact_into"}),
        ("interval", {}, {"_inputs_ok", "_interval_into", "_exact_into"}),
        ("osqp", {}, {"_inputs_ok", "_interval_into", "_exact_into"}),
    ],
)
def test_warm_up_binds_the_kernels_the_allocator_may_call(paper_robot, name, options, bound):
    """warm_up compiles the row kernels a run of this allocator may call (fallbacks included)
    and no other: the exact method's packed entry point only for a fixed box."""
    from cdrr_pin import paper
    from cdrr_pin.allocation import make_allocator
    from cdrr_pin.control import make_controller
    from cdrr_pin.sim.loop import warm_up

    alloc = make_allocator(name, *paper_robot.tension_bounds, **options)
    controller = make_controller("pd_gravity", paper_robot)
    warm_up(controller, alloc, paper_robot, paper.PHI0)
    fields = {"_exact_into", "_exact_into_packed", "_interval_into", "_inputs_ok"}
    assert fields & set(vars(alloc)) == bound
