"""Python child processes that import this very ``cdrr_pin`` (the executor's workers, the
background compile), and how many CPUs there are for them (:func:`usable_cpus`).

``python -m cdrr_pin._worker`` puts the current directory first on the child's ``sys.path``:
started in a clone of the repository with an installed copy (the README's first command),
the child imported the clone's ``cdrr_pin`` and the parent the installed one, two packages
with two kernel caches, so every worker compiled every kernel again (about 20 s of CPU each),
and a clone that differs from the installed copy would have run other code. A child started
by :func:`python_command` takes this process's ``sys.path`` with this package's folder first.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

PACKAGE_PARENT = str(Path(__file__).resolve().parent.parent)
"""The folder that holds this ``cdrr_pin``."""


def child_sys_path() -> list[str]:
    """The child's ``sys.path``: this package's folder first, then this process's text entries
    (an entry of another type, which ``repr`` would not write as a literal, is left out)."""
    return [PACKAGE_PARENT, *(p for p in sys.path if isinstance(p, str))]


def python_command(code: str, *args: str) -> list[str]:
    """``python -c`` running ``code`` (with ``args`` in ``sys.argv[1:]``) after setting
    :func:`child_sys_path` (``sys`` is imported)."""
    program = f"import sys\nsys.path[:] = {child_sys_path()!r}\n{code}"
    return [sys.executable, "-c", program, *args]


def usable_cpus() -> int:
    """The CPUs this process may run on: its CPU affinity where the system has one, else
    ``os.cpu_count()``; at least 1. ``taskset`` or a container's cpuset (``docker
    --cpuset-cpus``) limited to one CPU of a larger machine counts one, so no pool of workers
    or second compile process only competes. A CPU quota (``docker --cpus``, a Kubernetes CPU
    limit) leaves the affinity as it is and is not seen: pass ``workers`` there."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # no affinity on this system (macOS, Windows)
        return os.cpu_count() or 1
