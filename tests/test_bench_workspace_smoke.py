"""The workspace benchmark runs (tiny size) and prints its table; timings are not checked."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent.parent / "benchmarks" / "bench_workspace.py"


def test_bench_workspace_quick():
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(("paper arm", "human arm"))]
    assert len(lines) == 2, proc.stdout
    for line in lines:
        # the last column is the largest difference from pycapacity: it must be tiny
        assert float(line.split()[-1]) < 1e-9, line
