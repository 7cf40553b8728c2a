"""The prepare benchmark runs at a tiny size and prints its table (no timing checks)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "benchmarks" / "bench_prepare.py"


def test_bench_prepare_quick_prints_table() -> None:
    out = subprocess.run(
        [sys.executable, str(SCRIPT), "--quick"], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0].startswith("one case in a worker") and "us/step" in lines[1]
    assert [line.split()[0] for line in lines[2:4]] == ["rebuilt", "prepared"]
    assert lines[4].startswith("prepared / rebuilt") and lines[5].startswith("parent: prepare")
