"""Progress of a long batch of runs in its log: runs done, rate and time left, every few seconds.

The Sobol chunk jobs (:func:`qvm.stages.paper.run_sobol_chunk`) report through :class:`Progress` on
stderr, which their job scripts send to the job's log. A batch shorter than the interval
prints nothing.
"""

from __future__ import annotations

import sys
import time

__all__ = ["PROGRESS_INTERVAL_S", "Progress"]

PROGRESS_INTERVAL_S = 10.0  # [s] between two progress lines: a few per minute in a job log


class Progress:
    """Count runs done and say so on ``stream`` at most every ``interval`` seconds.

    Parameters
    ----------
    total : int
        Runs in the batch.
    label : str
        What is running, at the start of each line, e.g. ``sobol chunk 0003, 40 km/h, linear``.
    interval : float
        Least time between two lines [s].
    stream : file-like, optional
        Where lines go; default stderr.

    Notes
    -----
    A line reads ``<label>: 1200/4800 runs (25 %), 310 runs/s, 12 s left``; the rate is the mean
    since the start and the time left assumes it holds. :meth:`finish` adds a closing line
    with the total time if any line was printed. Time is ``time.monotonic``.
    """

    def __init__(self, total: int, label: str, *, interval: float = PROGRESS_INTERVAL_S, stream=None):
        self.total, self.label, self.interval = total, label, interval
        self.stream = sys.stderr if stream is None else stream
        self.done = 0
        self.started = self._last = time.monotonic()
        self.lines = 0

    def _say(self, text: str) -> None:
        print(f"{self.label}: {text}", file=self.stream, flush=True)
        self.lines += 1

    def advance(self, runs: int) -> None:
        """``runs`` more runs are done; print a line if ``interval`` has passed since the last."""
        self.done += runs
        now = time.monotonic()
        if now - self._last < self.interval:
            return
        self._last = now
        rate = self.done / (now - self.started)
        left = (self.total - self.done) / rate if rate > 0 else float("inf")
        share = 100 * self.done / self.total if self.total else 100.0
        self._say(f"{self.done}/{self.total} runs ({share:.0f} %), {rate:.4g} runs/s, {left:.0f} s left")

    def finish(self) -> None:
        """Close with the total time, if the batch lasted long enough to have printed a line."""
        if self.lines:
            elapsed = time.monotonic() - self.started
            self._say(f"{self.done} runs done in {elapsed:.0f} s ({self.done / elapsed:.4g} runs/s)")
