"""The two-arm loop benchmark runs (tiny size) and prints its table; timings are not checked."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "bench_arms.py"


def test_bench_arms_quick():
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stderr
    rows = [ln.split() for ln in proc.stdout.splitlines() if " human_arm " in ln]
    assert len(rows) == 2, proc.stdout
    assert all(r[-1] == "0" for r in rows), proc.stdout  # no infeasible step on the human arm
