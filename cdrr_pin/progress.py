"""One progress display for ``run``, ``reproduce`` and ``sweep``: a tqdm bar on a terminal.

The bar counts simulated seconds over all the cases of the call (so a single long case moves
it too, from the progress its worker reports), and its postfix counts the cases done and
failed. When the stream is not a terminal (a log file, a pipe, CI) it stays quiet: no bar and
no per-case lines.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from typing import TextIO

from tqdm import tqdm


class RunProgress:
    """Simulated time done over all cases [s] and the cases done, on ``stream``.

    Args:
        label: Shown before the bar.
        durations: Simulated time of each case to run [s], by key.
        stream: Default: stderr.
        enabled: Draw the bar; default: only when ``stream`` is a terminal.
        already: Cases done before this call (a resumed sweep), counted in the postfix.
        total_cases: All the cases of the study (default: ``already + len(durations)``).
    """

    def __init__(
        self,
        label: str,
        durations: Mapping[str, float],
        stream: TextIO | None = None,
        enabled: bool | None = None,
        already: int = 0,
        total_cases: int | None = None,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.label = label
        self.durations = {k: float(v) for k, v in durations.items()}
        self.fractions = dict.fromkeys(self.durations, 0.0)
        self.done = already
        self.failed = 0
        self.total_cases = already + len(self.durations) if total_cases is None else total_cases
        self._bar = tqdm(
            total=round(sum(self.durations.values()), 6),
            desc=label,
            unit=" sim s",
            unit_scale=False,
            file=self.stream,
            disable=not enabled,
            dynamic_ncols=True,
            mininterval=0.2,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.1f}/{total:.1f} sim s "
            "[{elapsed}<{remaining}]{postfix}",
            leave=True,
        )
        self._postfix()

    def _postfix(self) -> None:
        text = f"{self.done}/{self.total_cases} cases"
        if self.failed:
            text += f", {self.failed} failed"
        self._bar.set_postfix_str(text, refresh=False)

    def _advance(self, key: str, frac: float) -> None:
        old = self.fractions.get(key)
        if old is None or frac <= old:
            return
        self.fractions[key] = frac
        self._bar.update((frac - old) * self.durations[key])

    def update(self, key: str, frac: float) -> None:
        """Case ``key`` has simulated the fraction ``frac`` (0..1) of its time."""
        self._advance(key, min(max(float(frac), 0.0), 1.0))

    def finish(self, key: str, failed: bool = False) -> None:
        """Case ``key`` is done (its whole time counts as processed, even when it failed)."""
        self._advance(key, 1.0)
        self.done += 1
        self.failed += bool(failed)
        self._postfix()
        self._bar.refresh()

    def write(self, line: str) -> None:
        """Print a line above the bar (or plainly, when there is no bar)."""
        if self.enabled:
            self._bar.write(line, file=self.stream)
        else:
            print(line, file=self.stream, flush=True)

    def close(self) -> None:
        """End the bar (idempotent)."""
        self._bar.close()
