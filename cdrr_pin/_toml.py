"""Reading the project's TOML files (cable sets, scenarios, sweeps) with errors that name them."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib


def read_toml(
    path: str | os.PathLike[str], what: str, error: Callable[[Path, str], Exception]
) -> dict[str, Any]:
    """Parse the TOML file at ``path``.

    Args:
        path: The file.
        what: What the file is, for messages (e.g. ``"scenario file"``).
        error: Builds the exception to raise from the path and a message.

    Raises:
        The exception ``error`` builds: the file cannot be read or is not valid TOML.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise error(p, f"cannot read the {what} ({exc})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(p, f"not valid TOML: {exc}") from None
