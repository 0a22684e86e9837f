"""Progress on a terminal: one line redrawn in place, silent everywhere else.

Contract: :class:`TerminalLine` draws on ``stream`` (standard error by
default) only when it is a terminal, so that logs and pipes stay clean;
:class:`ProgressLine` shows a search (the solver calls :meth:`~ProgressLine.update`
from its own thread, as often as it likes; the line is redrawn at most a few
times a second), :class:`StepBar` the steps of a benchmark and
:class:`CampaignLine` a campaign's tasks.
:class:`Steps` times the steps after the search (drawing, writing) and,
on a terminal, shows a step that lasts over a second while it runs.
"""

from __future__ import annotations

import sys
import threading
import time
from contextlib import contextmanager

__all__ = ["TerminalLine", "ProgressLine", "StepBar", "Steps", "CampaignLine"]


class TerminalLine:
    """One line of text redrawn in place on ``stream`` when it is a terminal."""

    def __init__(self, stream=None, enabled: bool = True):
        self.stream = stream or sys.stderr
        self.enabled = enabled and self.stream.isatty()
        self._width = 0
        self._lock = threading.Lock()

    def draw(self, text: str) -> None:
        """Replace the line with ``text``."""
        if not self.enabled:
            return
        with self._lock:
            self._width = max(self._width, len(text))
            self.stream.write("\r" + text.ljust(self._width))
            self.stream.flush()

    def close(self) -> None:
        """Clear the line, so that what is printed next starts on a clean one."""
        if self.enabled and self._width:
            with self._lock:
                self.stream.write("\r" + " " * self._width + "\r")
                self.stream.flush()
                self._width = 0


class ProgressLine(TerminalLine):
    """``elapsed  best  bound  gap`` of a running search (a :class:`robtest.solve.Progress`)."""

    def __init__(self, stream=None, enabled: bool = True, min_interval_s: float = 0.2):
        super().__init__(stream, enabled)
        self.min_interval_s = min_interval_s
        self._last = 0.0

    def update(self, progress) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if now - self._last < self.min_interval_s:
            return
        self._last = now
        text = f"  {progress.elapsed_s:6.1f} s  best {_num(progress.cost)}  bound {_num(progress.bound)}"
        if progress.cost is not None and progress.bound:
            text += f"  gap {max(0.0, (progress.bound - progress.cost) / progress.bound):.2%}"
        self.draw(text)


class StepBar(TerminalLine):
    """``[#####.....] 12/40  13 points, run 4: dfs``: call it with ``(done, total, label)``."""

    WIDTH = 30

    def __call__(self, done: int, total: int, label: str) -> None:
        filled = int(self.WIDTH * done / max(total, 1))
        self.draw(f"[{'#' * filled}{'.' * (self.WIDTH - filled)}] {done}/{total}  {label}")


class CampaignLine(TerminalLine):
    """``12/100 done  2 running  3 queued  1 failed  ~35 s left`` of a campaign's tasks."""

    def __init__(self, stream=None, enabled: bool = True, min_interval_s: float = 0.2):
        super().__init__(stream, enabled)
        self.min_interval_s = min_interval_s
        self.recorded = 0
        self._last = 0.0

    def cluster(self, text: str) -> None:
        """Say where the tasks run (a line of its own, above the progress)."""
        if self.enabled:
            self.close()
            print(text, file=self.stream)

    def update(self, p) -> None:
        """Redraw from a :class:`robtest.campaign.engine.CampaignProgress`."""
        self.recorded = p.done + p.failed
        if not self.enabled:
            return
        now = time.monotonic()
        finished = p.done + p.failed + p.skipped == p.total
        if now - self._last < self.min_interval_s and not finished:
            return
        self._last = now
        left = f"  ~{p.left_s:.0f} s left" if p.left_s is not None else ""
        retried = f"  {p.retried} retried" if p.retried else ""
        self.draw(f"  {p.done + p.failed + p.skipped}/{p.total} done  {p.running} running  "
                  f"{p.queued} queued  {p.failed} failed{retried}{left}")


def _num(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f}"


class Steps:
    """Times named steps; on a terminal, a step running past ``show_after_s`` shows
    ``  drawing  1.4 s`` until it ends.

    Examples
    --------
    >>> steps = Steps(enabled=False)
    >>> with steps("drawing"):
    ...     pass
    >>> list(steps.seconds)
    ['drawing']
    """

    def __init__(self, stream=None, enabled: bool = True, show_after_s: float = 1.0,
                 interval_s: float = 0.25):
        self.stream = stream or sys.stderr
        self.enabled = enabled and self.stream.isatty()
        self.show_after_s = show_after_s
        self.interval_s = interval_s
        self.seconds: dict[str, float] = {}

    @contextmanager
    def __call__(self, name: str, detail: str = ""):
        start = time.perf_counter()
        done = threading.Event()
        shown = [0]

        def show():  # in its own thread: the step itself holds the main one
            if done.wait(self.show_after_s):
                return
            while not done.is_set():
                text = f"  {name} {detail}".rstrip() + f"  {time.perf_counter() - start:.1f} s"
                shown[0] = max(shown[0], len(text))
                self.stream.write("\r" + text.ljust(shown[0]))
                self.stream.flush()
                done.wait(self.interval_s)

        thread = threading.Thread(target=show, daemon=True) if self.enabled else None
        if thread:
            thread.start()
        try:
            yield
        finally:
            done.set()
            if thread:
                thread.join()
                if shown[0]:
                    self.stream.write("\r" + " " * shown[0] + "\r")
                    self.stream.flush()
            self.seconds[name] = self.seconds.get(name, 0.0) + time.perf_counter() - start
