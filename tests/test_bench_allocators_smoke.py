"""The allocation benchmark runs at a tiny size and prints its tables (no timing checks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_allocators.py"


def test_bench_allocators_quick_prints_tables(tmp_path):
    figure = tmp_path / "vs_cables.png"
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick", "--figure", str(figure)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert out.returncode == 0, out.stderr
    for row in (
        "paper's arm: 3 joints, 4 cables",
        "human.urdf right arm: 5 joints, 8 cables",
        "OsqpAllocator",
        "ActiveSetAllocator",
        "LambdaIntervalAllocator",
        "PseudoInverseAllocator",
        "infeasible/feasible",
        "solve_batch(active-set)",
        "time against the number of cables",
    ):
        assert row in out.stdout, row
    assert figure.stat().st_size > 10_000  # a PNG with two panels, not an empty file
    # the exact allocators agree with the independent reference on every family, both arms
    for line in out.stdout.splitlines():
        if line.startswith(("ActiveSetAllocator ", "OsqpAllocator ", "LambdaIntervalAllocator ")):
            assert line.split()[-1] == "100.0%", line
