"""A live progress line on a terminal; silent everywhere else.

The solver calls :meth:`ProgressLine.update` from its own thread, as often
as it likes; the line is redrawn at most a few times a second.
"""

from __future__ import annotations

import sys
import threading
import time

from ..solve import Progress


class ProgressLine:
    """Draws ``elapsed  best  bound  gap`` on ``stream`` when it is a terminal."""

    def __init__(self, stream=None, enabled: bool = True, min_interval_s: float = 0.2):
        self.stream = stream or sys.stderr
        self.enabled = enabled and self.stream.isatty()
        self.min_interval_s = min_interval_s
        self._last = 0.0
        self._width = 0
        self._lock = threading.Lock()

    def update(self, progress: Progress) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        with self._lock:
            if now - self._last < self.min_interval_s:
                return
            self._last = now
            text = f"  {progress.elapsed_s:6.1f} s  best {_num(progress.cost)}  bound {_num(progress.bound)}"
            if progress.cost is not None and progress.bound:
                text += f"  gap {max(0.0, (progress.bound - progress.cost) / progress.bound):.2%}"
            self._width = max(self._width, len(text))
            self.stream.write("\r" + text.ljust(self._width))
            self.stream.flush()

    def close(self) -> None:
        if self.enabled and self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()


def _num(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"
