"""One progress display for ``run``, ``reproduce``, ``sweep`` and ``workspace``: a tqdm bar.

The bar counts an amount of work in one unit over all the items of the call: simulated
seconds over the cases of a run or the runs of a sweep (so a single long case moves it too,
from the progress its worker reports), configurations for a workspace map. Its postfix counts
the items done and failed. When the stream is not a terminal (a log file, a pipe, CI) it stays
quiet: no bar and no per-item lines, unless ``lines`` asks for a line per share of the total
(the workspace map prints one per 10 %).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from typing import TextIO

from tqdm import tqdm


class RunProgress:
    """Work done over all the items of a call (in ``unit``) and the items done, on ``stream``.

    Args:
        label: Shown before the bar.
        sizes: Work of each item to do, by key, in ``unit`` (a case's simulated time [s], a
            map's configurations).
        stream: Default: stderr.
        enabled: Draw the bar; default: only when ``stream`` is a terminal.
        already: Items done before this call (a resumed sweep), counted in the postfix.
        total_cases: All the items of the study (default: ``already + len(sizes)``).
        unit: What ``sizes`` count, after the numbers (default: simulated seconds).
        items: What the postfix counts (``"cases"``, ``"runs"``); None: no postfix.
        digits: Decimals of the amounts shown.
        lines: Off a terminal, print a line each time another ``1/lines`` of the total is
            done (0: quiet).
    """

    def __init__(
        self,
        label: str,
        sizes: Mapping[str, float],
        stream: TextIO | None = None,
        enabled: bool | None = None,
        already: int = 0,
        total_cases: int | None = None,
        unit: str = "sim s",
        items: str | None = "cases",
        digits: int = 1,
        lines: int = 0,
    ) -> None:
        self.stream = stream if stream is not None else sys.stderr
        if enabled is None:
            enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = enabled
        self.label = label
        self.unit = unit
        self.items = items
        self.sizes = {k: float(v) for k, v in sizes.items()}
        self.fractions = dict.fromkeys(self.sizes, 0.0)
        self.done = already
        self.failed = 0
        self.total_cases = already + len(self.sizes) if total_cases is None else total_cases
        self.total = round(sum(self.sizes.values()), 6)
        self.processed = 0.0  # [unit], also when the bar is off
        self.lines = 0 if enabled else lines
        self._line = -1
        self._digits = digits
        self._started = time.perf_counter()
        amount = f"{{n:.{digits}f}}/{{total:.{digits}f}} {unit}"
        self._bar = tqdm(
            total=self.total,
            desc=label,
            unit=" " + unit,
            unit_scale=False,
            file=self.stream,
            disable=not enabled,
            dynamic_ncols=True,
            mininterval=0.2,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| " + amount + " [{elapsed}<{remaining}]"
            "{postfix}",
            leave=True,
        )
        self._postfix()

    def _postfix(self) -> None:
        if self.items is None:
            return
        text = f"{self.done}/{self.total_cases} {self.items}"
        if self.failed:
            text += f", {self.failed} failed"
        self._bar.set_postfix_str(text, refresh=False)

    def _advance(self, key: str, frac: float) -> None:
        old = self.fractions.get(key)
        if old is None or frac <= old:
            return
        self.fractions[key] = frac
        step = (frac - old) * self.sizes[key]
        self.processed += step
        # the steps' float sum may pass the total by an ulp (tqdm would warn "clamping frac")
        self._bar.update(min(step, max(self.total - self._bar.n, 0.0)))
        if self.lines:
            share = int(self.lines * self.processed / self.total) if self.total else self.lines
            if share > self._line:
                self._line = share
                d = self._digits
                print(
                    f"{self.label}: {self.processed:.{d}f}/{self.total:.{d}f} {self.unit} "
                    f"({time.perf_counter() - self._started:.1f} s)",
                    file=self.stream,
                    flush=True,
                )

    def update(self, key: str, frac: float) -> None:
        """Item ``key`` has done the fraction ``frac`` (0..1) of its work."""
        self._advance(key, min(max(float(frac), 0.0), 1.0))

    def finish(self, key: str, failed: bool = False) -> None:
        """Item ``key`` is done (its whole work counts as processed, even when it failed); a
        key not announced in ``sizes`` counts as an item of no work."""
        if key not in self.sizes:
            self.sizes[key] = 0.0
            self.fractions[key] = 0.0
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
