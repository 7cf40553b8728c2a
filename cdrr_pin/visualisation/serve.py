"""``cdrr-pin animate --serve``: the animation page from a local web server (loopback only).

The server binds 127.0.0.1 only, so the page is reachable from this machine and from nowhere
else. It serves the same self-contained page as ``--out`` at ``/``, rebuilt from the run file
whenever the file changes: re-run the simulation, reload the browser, see the new run.
"""

from __future__ import annotations

import os
import sys
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any

from cdrr_pin.errors import CdrrError, OutputError
from cdrr_pin.visualisation.animate import DISPLAY_RATE, page_for_run

LOOPBACK = "127.0.0.1"


class _Page:
    """The page of a run file, rebuilt when the file's modification time changes."""

    def __init__(
        self, run: str | os.PathLike[str], scenario: str | os.PathLike[str] | None, rate: float
    ) -> None:
        self.run = Path(run)
        self.scenario = scenario
        self.rate = rate
        self._lock = threading.Lock()
        self._stamp: tuple[int, int] | None = None
        self._body = b""
        self.body()  # a bad run fails here, before the server starts

    def body(self) -> bytes:
        with self._lock:
            st = self.run.stat()
            stamp = (st.st_mtime_ns, st.st_size)
            if stamp != self._stamp:
                page, _ = page_for_run(self.run, self.scenario, self.rate)
                self._body = page.encode("utf-8")
                self._stamp = stamp
            return self._body


def make_server(
    run: str | os.PathLike[str],
    scenario: str | os.PathLike[str] | None = None,
    rate: float = DISPLAY_RATE,
    port: int = 8000,
) -> ThreadingHTTPServer:
    """A server of the run's page on 127.0.0.1:``port`` (0: any free port), not yet started.

    Raises:
        InvalidArgument: The run or its robot cannot be read (see ``write_animation``).
        OutputError: The port cannot be bound.
    """
    page = _Page(run, scenario, rate)

    class Handler(BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            if self.path.split("?")[0] not in ("/", "/index.html"):
                self.send_error(404, "only / is served")
                return
            try:
                body = page.body()
            except (CdrrError, OSError) as exc:
                self.send_error(500, str(exc))
                return
            self.send_response(200)
            self.send_header("Content-Type", "text/html; charset=utf-8")
            self.send_header("Content-Length", str(len(body)))
            self.send_header("Cache-Control", "no-store")
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, format: str, *args: Any) -> None:
            return  # quiet: the command prints its address once

    try:
        return ThreadingHTTPServer((LOOPBACK, port), Handler)
    except OSError as exc:
        raise OutputError(
            f"cannot serve on {LOOPBACK}:{port}: {exc.strerror or exc} (try --port 0)"
        ) from None


def serve(
    run: str | os.PathLike[str],
    scenario: str | os.PathLike[str] | None = None,
    rate: float = DISPLAY_RATE,
    port: int = 8000,
) -> None:
    """Serve the run's page until Ctrl-C."""
    server = make_server(run, scenario, rate, port)
    bound = server.server_address[1]
    print(
        f"serving {run} at http://{LOOPBACK}:{bound}/ (this machine only); Ctrl-C stops",
        file=sys.stderr,
        flush=True,
    )
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        print("stopped", file=sys.stderr)
    finally:
        server.server_close()
