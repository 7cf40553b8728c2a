"""Shared pieces of the hostile-input tests: the short scenario as data, files, processes."""

from __future__ import annotations

import copy
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from concurrent.futures import Future
from pathlib import Path
from typing import Any

from cdrr_pin.executor import Executor

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

SWEEPS = Path(__file__).parent / "sweeps"
SHORT_BASE = SWEEPS / "short_base.toml"
ROOT = Path(__file__).resolve().parents[1]


def short_data() -> dict[str, Any]:
    """The 0.2 s scenario of the sweep tests, as parsed TOML (a fresh copy)."""
    return copy.deepcopy(tomllib.loads(SHORT_BASE.read_text()))


def set_key(data: dict[str, Any], dotted: str, value: Any) -> dict[str, Any]:
    """Set ``a.b[0].c`` in nested TOML data; returns ``data``."""
    node: Any = data
    parts = dotted.replace("]", "").replace("[", ".").split(".")
    for p in parts[:-1]:
        node = node[int(p)] if p.isdigit() else node.setdefault(p, {})
    last = parts[-1]
    if last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value
    return data


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f'"{k}" = {toml_value(x)}' for k, x in v.items()) + " }"
    return repr(float(v)) if isinstance(v, float) else str(v)


def dump_toml(data: dict[str, Any]) -> str:
    """A small TOML writer for the scenario data used here (tables, arrays of tables)."""
    lines: list[str] = []
    tables: list[tuple[str, dict[str, Any]]] = []
    arrays: list[tuple[str, list[dict[str, Any]]]] = []
    for k, v in data.items():
        if isinstance(v, dict):
            tables.append((k, v))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v) and k == "cases":
            arrays.append((k, v))
        else:
            lines.append(f'"{k}" = {toml_value(v)}')

    def table(prefix: str, t: dict[str, Any]) -> None:
        subs = [(k, v) for k, v in t.items() if isinstance(v, dict)]
        lines.append(f"[{prefix}]")
        for k, v in t.items():
            if not isinstance(v, dict):
                lines.append(f'"{k}" = {toml_value(v)}')
        for k, v in subs:
            table(f'{prefix}."{k}"', v)

    for k, t in tables:
        table(f'"{k}"', t)
    for k, items in arrays:
        for item in items:
            lines.append(f'[["{k}"]]')
            for ik, iv in item.items():
                lines.append(f'"{ik}" = {toml_value(iv)}')
    return "\n".join(lines) + "\n"


def write_scenario(directory: Path, data: dict[str, Any], name: str = "s.toml") -> Path:
    path = directory / name
    path.write_text(dump_toml(data))
    return path


def start_cli(
    args: list[str], cwd: Path, env: dict[str, str] | None = None
) -> subprocess.Popen[str]:
    """``python -m cdrr_pin ARGS`` in its own process group, SIGINT at its default disposition
    (as an interactive shell starts it, whatever the test runner's own disposition is);
    ``env``: variables added to the environment."""

    def child_setup() -> None:
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    return subprocess.Popen(
        [sys.executable, "-m", "cdrr_pin", *args],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=child_setup,
        env=None if env is None else {**os.environ, **env},
    )


def children(pid: int) -> list[int]:
    """Process ids whose parent is ``pid`` (from /proc)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", encoding="ascii", errors="replace") as fh:
                stat = fh.read()
        except OSError:
            continue
        fields = stat[stat.rfind(")") + 2 :].split()
        if len(fields) > 1 and int(fields[1]) == pid:
            out.append(int(entry))
    return out


def worker_pids(pid: int) -> list[int]:
    """The cdrr-pin worker processes among the children of ``pid``."""
    out = []
    for c in children(pid):
        try:
            cmd = Path(f"/proc/{c}/cmdline").read_bytes()
        except OSError:
            continue
        if b"cdrr_pin._worker" in cmd:
            out.append(c)
    return out


def alive(pid: int) -> bool:
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rfind(")") + 2] != "Z"  # a zombie has exited


def poll(condition: Callable[[], Any], timeout: float = 120.0, every: float = 0.01) -> Any:
    """Wait until ``condition()`` is truthy (returned) or fail after ``timeout`` [s]."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value:
            return value
        time.sleep(every)
    raise AssertionError(f"condition not met within {timeout} s: {condition}")


class InlineExecutor(Executor):
    """Runs each task when it is submitted, in this process (no worker to start)."""

    def submit(self, fn, arg):
        fut: Future = Future()
        fut.set_result(fn(arg))
        return fut

    def wait(self, handles, timeout):
        return set(handles), set()

    def result(self, handle):
        return handle.result()

    def cancel(self, handles):
        pass

    def close(self):
        pass


def stub_record(task) -> dict:
    return {"sweep_digest": task.sweep.digest, "key": task.key, "status": "ok", "simulated": 0.0}
