"""The executor benchmark runs at a tiny size and prints its table (no timing checks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_executor.py"


def test_bench_executor_quick_prints_table():
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=180
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith("executor overheads") and "median" in lines[1]
    assert any(line.startswith("worker start-up") for line in lines)
    report = [line for line in lines if line.startswith("one progress report")]
    assert report and report[0].split()[-1] == "200"  # every report reached the caller
