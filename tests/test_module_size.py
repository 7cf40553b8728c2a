"""No module of cdrr_pin over 500 lines (the house rule: a module that long holds more than one
concept; split it by concept, as allocation/_kernels/ was)."""

from __future__ import annotations

from pathlib import Path

import cdrr_pin

PACKAGE = Path(cdrr_pin.__file__).resolve().parent
MAX_LINES = 500


def test_no_module_is_over_500_lines() -> None:
    sizes = {
        path.relative_to(PACKAGE.parent).as_posix(): len(path.read_text().splitlines())
        for path in PACKAGE.rglob("*.py")
    }
    assert len(sizes) > 100  # the package's modules were found
    over = {name: n for name, n in sizes.items() if n > MAX_LINES}
    assert not over, f"modules over {MAX_LINES} lines: {over}"
