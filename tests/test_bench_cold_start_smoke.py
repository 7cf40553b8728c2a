"""The cold-start benchmark runs at a tiny size and prints its tables (no timing checks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_cold_start.py"


def test_bench_cold_start_quick_prints_tables():
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith("kernels compiled by `tiny` from an empty cache")
    # the one kernel of the tiny command, compiled once, found by the compile listener
    rows = [line for line in lines if line.startswith("allocation._kernels.linalg.norm ")]
    assert len(rows) == 1 and "Array(float64, 1, 'C'" in rows[0]
    assert any(line.startswith("total, command (pid ") for line in lines)
    assert "compiled by more than one process: 0 (0.00 s CPU in all)" in lines
    first = [line for line in lines if line.startswith("tiny ")]
    assert len(first) == 1 and first[0].endswith("x")
    assert any(line.startswith("matplotlib font cache") for line in lines)
