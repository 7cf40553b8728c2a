"""The allocation benchmark runs at a tiny size and prints its table (no timing checks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_allocators.py"


def test_bench_allocators_quick_prints_table():
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    for row in (
        "OsqpAllocator (default)",
        "LambdaIntervalAllocator",
        "PseudoInverseAllocator",
        "qpsolvers.solve_qp(osqp), same settings",
        "solve_batch:",
    ):
        assert row in out.stdout, row
    # the default allocator is exact on both families even in the smoke run
    line = next(x for x in out.stdout.splitlines() if x.startswith("OsqpAllocator (default)"))
    assert line.split()[-2:] == ["100.0%", "100.0%"]
