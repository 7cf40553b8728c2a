"""One writer per output folder: an exclusive lock held for the whole command.

Two commands writing into one folder (two sweeps started together, a ``run`` beside a sweep)
would each pass the folder's checks and then overwrite each other's files, which have the
same names. :class:`FolderLock` takes an exclusive ``flock`` on ``FOLDER/.cdrr-pin.lock``
(released by the kernel when the process ends, however it ends) and writes into it the
process id and command line, so a second command is refused at once with a message naming the
first. The holder removes the file while it still holds the lock, and a process that locks a
file checks that it is still the one at that path (else it opens it again), so a removed
file never lets two processes hold "the" lock. A killed holder leaves the file, which is
harmless: the kernel has released its lock.

The lock is taken once per process and folder; a nested :class:`FolderLock` on a folder the
process already holds (the sweep command around :func:`~cdrr_pin.sweep.run_sweep`) counts
instead of locking again, since ``flock`` would refuse the second open file of the same process.
"""

from __future__ import annotations

import contextlib
import json
import os
import shlex
import sys
import threading
import time
from pathlib import Path
from typing import IO, Any, ClassVar

from cdrr_pin.errors import OutputError

LOCK_NAME = ".cdrr-pin.lock"

try:
    import fcntl
except ImportError:  # pragma: no cover - not POSIX: no lock, as before
    fcntl = None  # type: ignore[assignment]


def _command_line() -> str:
    """This process's command line, ``cdrr-pin ...`` for the command-line interface."""
    argv = list(sys.argv) or ["python"]
    first = Path(argv[0])
    if first.name == "cdrr-pin" or (
        first.name == "__main__.py" and first.parent.name == "cdrr_pin"
    ):
        argv[0] = "cdrr-pin"
    return shlex.join(argv)


def _holder(text: str) -> str:
    """Who holds the lock, from the lock file's text (written by the holder)."""
    try:
        info = json.loads(text)
        pid, command = int(info["pid"]), str(info["command"])
        since = str(info.get("since", "?"))
    except (ValueError, KeyError, TypeError):
        return "another process (it has not written its id yet)"
    return f"process {pid} ({command!r}, since {since})"


class FolderLock:
    """An exclusive lock on ``folder`` for this process (a context manager).

    Args:
        folder: The output folder (created if needed).
        purpose: What this command does there, for the holder's record (``"sweep"``).

    Raises:
        OutputError: Another process holds the lock (the message gives its process id and
            command line), or the lock file cannot be created.
    """

    _held: ClassVar[dict[tuple[int, int], list[Any]]] = {}  # (device, inode) -> [file, count]
    _guard = threading.Lock()

    def __init__(self, folder: str | os.PathLike[str], purpose: str = "") -> None:
        self.folder = Path(folder)
        self.purpose = purpose
        self._key: tuple[int, int] | None = None

    def __enter__(self) -> FolderLock:
        self.acquire()
        return self

    def __exit__(self, *exc_info: object) -> None:  # released whatever was raised
        self.release()

    def acquire(self) -> None:
        """Take the lock (see the class docstring)."""
        if self.folder.exists() and not self.folder.is_dir():
            raise OutputError(f"{self.folder} exists and is not a directory")
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            st = self.folder.stat()
        except OSError as exc:
            raise OutputError(f"cannot create {self.folder}: {exc.strerror or exc}") from None
        key = (st.st_dev, st.st_ino)
        with FolderLock._guard:
            held = FolderLock._held.get(key)
            if held is not None:
                held[1] += 1
                self._key = key
                return
            fh = self._lock_file()
            FolderLock._held[key] = [fh, 1]
            self._key = key

    def _lock_file(self) -> IO[str] | None:
        path = self.folder / LOCK_NAME
        for _ in range(100):
            fh = self._open(path)
            if fcntl is None:  # pragma: no cover
                return fh
            try:
                fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                text = ""
                for _ in range(20):  # the holder writes its id just after locking
                    fh.seek(0)
                    text = fh.read()
                    if text:
                        break
                    time.sleep(0.05)
                fh.close()
                raise OutputError(
                    f"{self.folder} is in use by {_holder(text)}: two commands writing into "
                    "one folder would overwrite each other's files; wait for it to finish, or "
                    "use another --out"
                ) from None
            except OSError as exc:
                fh.close()
                raise OutputError(f"cannot lock {path}: {exc.strerror or exc}") from None
            try:  # the holder before us removes the file: is ours still the one at path?
                mine, there = os.fstat(fh.fileno()), os.stat(path)
                if (mine.st_dev, mine.st_ino) == (there.st_dev, there.st_ino):
                    break
            except FileNotFoundError:
                pass
            fh.close()
        else:
            raise OutputError(f"cannot lock {path}: it keeps being replaced")
        record = {
            "pid": os.getpid(),
            "command": _command_line(),
            "purpose": self.purpose,
            "since": time.strftime("%Y-%m-%d %H:%M:%S"),
        }
        fh.seek(0)
        fh.truncate()
        fh.write(json.dumps(record))
        fh.flush()
        return fh

    @staticmethod
    def _open(path: Path) -> IO[str]:
        try:
            return open(path, "a+", encoding="utf-8")
        except OSError as exc:
            raise OutputError(
                f"cannot create the lock file {path}: {exc.strerror or exc} "
                "(choose another directory with --out)"
            ) from None

    def release(self) -> None:
        """Release the lock (the last nested holder closes the file, which unlocks it)."""
        if self._key is None:
            return
        with FolderLock._guard:
            key, self._key = self._key, None
            held = FolderLock._held.get(key)
            if held is None:
                return
            held[1] -= 1
            if held[1] == 0:
                del FolderLock._held[key]
                if held[0] is not None:  # removed while locked (see _lock_file), then closed
                    with contextlib.suppress(OSError):
                        os.unlink(self.folder / LOCK_NAME)
                    held[0].close()
