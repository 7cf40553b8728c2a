"""The worker process of :class:`cdrr_pin.executor.LocalExecutor`: its program (:func:`main`,
started with :func:`cdrr_pin._child.python_command`: this ``cdrr_pin``, not one in the current
folder) and the parent's handle to it (:class:`Worker`: the process and its two pipes).

Protocol: frames of an 8-byte little-endian length and a pickle, on two pipes the parent passes
by file descriptor (the worker's stdout and stderr stay the parent's, for warnings). The first
frame from the parent is ``{"path": sys.path}``, answered by ``("ready", pid)``; then each
frame is ``(fn, arg)`` and the answer is ``("ok", value)`` or ``("error", exception)``,
preceded by any number of ``("progress", item)`` frames that ``fn`` sent through
:func:`cdrr_pin.reporting.report` (the frames: :mod:`cdrr_pin._frames`). End of input: the
worker exits.

The worker is started in its own session, so a Ctrl-C typed at the terminal (sent to the
foreground process group) never reaches it: the parent alone decides what an interruption
means. It asks the kernel to kill it when the parent dies (Linux ``PR_SET_PDEATHSIG``) and also
watches its parent id, so it never outlives the parent, even a parent killed by SIGKILL.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import subprocess
import sys
import threading
import time
from typing import IO

from cdrr_pin._child import python_command
from cdrr_pin._frames import recv_frame, send_frame
from cdrr_pin.reporting import set_process_reporter


def _die_with_parent(parent: int) -> None:
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the parent died before the line above
        os._exit(1)

    def watch() -> None:  # the portable fallback (and a second line of defence)
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


def _error_frame(exc: BaseException) -> tuple[str, BaseException]:
    try:
        pickle.dumps(exc)
    except Exception:
        exc = RuntimeError(f"{type(exc).__name__}: {exc}")
    return ("error", exc)


def _load_main(path: str) -> None:
    """Run the parent's main script as ``__mp_main__`` (its ``if __name__ == "__main__"``
    block does not run) so that functions defined there can be unpickled."""
    import runpy
    import types

    try:
        namespace = runpy.run_path(path, run_name="__mp_main__")
    except BaseException:  # the task then fails to load, with its own message
        return
    module = types.ModuleType("__mp_main__")
    module.__dict__.update(namespace)
    sys.modules["__mp_main__"] = sys.modules["__main__"] = module


def main(argv: list[str]) -> int:
    """Serve tasks on the file descriptors ``argv[0]`` (in) and ``argv[1]`` (out)."""
    in_fd, out_fd, parent = int(argv[0]), int(argv[1]), int(argv[2])
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent(parent)
    rin = os.fdopen(in_fd, "rb")
    wout = os.fdopen(out_fd, "wb")
    try:
        init = recv_frame(rin)
    except EOFError:
        return 0
    sys.path[:] = list(init["path"])
    if init.get("main_path"):  # tasks defined in the parent's script (as multiprocessing does)
        _load_main(init["main_path"])
    set_process_reporter(lambda item: send_frame(wout, ("progress", item)))
    send_frame(wout, ("ready", os.getpid()))
    while True:
        try:
            raw = recv_frame(rin)
        except EOFError:
            return 0
        except Exception as exc:  # the frame was read whole: answer and serve on
            err = RuntimeError(f"the worker cannot load this task: {type(exc).__name__}: {exc}")
            send_frame(wout, _error_frame(err))
            continue
        fn, arg = raw
        try:
            value = fn(arg)
        except BaseException as exc:  # the parent decides; the worker serves on
            send_frame(wout, _error_frame(exc))
            continue
        try:
            send_frame(wout, ("ok", value))
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            send_frame(wout, _error_frame(exc))


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))


# --- the parent's side ------------------------------------------------------------------


def main_path() -> str | None:
    """The parent's main script, when it is a script (not ``python -m`` nor interactive)."""
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    if spec is not None and spec.name and (spec.name == "__main__" or "." in spec.name):
        return None  # python -m pkg: nothing to load, as multiprocessing does
    path = getattr(main, "__file__", None)
    return str(path) if path and os.path.isfile(path) else None


class Worker:
    """The parent's side: one worker process and the pipes to it (owned by one serving thread
    of :class:`cdrr_pin.executor.LocalExecutor`)."""

    def __init__(self) -> None:
        to_child_r, to_child_w = os.pipe()
        from_child_r, from_child_w = os.pipe()
        try:
            self.proc = subprocess.Popen(
                python_command(  # this cdrr_pin, not one in the current directory
                    "from cdrr_pin._worker import main\nsys.exit(main(sys.argv[1:]))",
                    str(to_child_r),
                    str(from_child_w),
                    str(os.getpid()),
                ),
                stdin=subprocess.DEVNULL,
                pass_fds=(to_child_r, from_child_w),
                start_new_session=True,  # terminal signals go to the parent only
                close_fds=True,
            )
        finally:
            os.close(to_child_r)
            os.close(from_child_w)
        self.ready = False
        self.send: IO[bytes] = os.fdopen(to_child_w, "wb")
        self.recv: IO[bytes] = os.fdopen(from_child_r, "rb")

    def handshake(self) -> None:
        """Send the parent's sys.path; wait until the worker is ready (EOFError: it died)."""
        send_frame(self.send, {"path": list(sys.path), "main_path": main_path()})
        kind, _ = recv_frame(self.recv)
        if kind != "ready":
            raise EOFError(f"worker {self.proc.pid} answered {kind!r} instead of 'ready'")
        self.ready = True

    def kill(self) -> None:
        with contextlib.suppress(OSError):
            self.proc.kill()

    def stop(self) -> None:
        """End of input: the worker exits after its current task."""
        with contextlib.suppress(OSError):
            self.send.close()
        try:
            self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.kill()
            self.proc.wait()
        with contextlib.suppress(OSError):
            self.recv.close()
