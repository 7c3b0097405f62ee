"""Sweep progress: a rich progress bar (rate, ETA) on a terminal, periodic plain lines otherwise.

Both report on stderr; rate and ETA count only the points computed by this run (not those
taken from the journal on --resume).
"""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

__all__ = ["PlainProgress", "RichProgress", "make_progress", "format_duration"]


def format_duration(seconds: float | None) -> str:
    if seconds is None or seconds != seconds or seconds == float("inf"):
        return "?"
    seconds = max(0.0, seconds)
    if seconds < 60:
        return f"{seconds:.0f} s" if seconds >= 10 else f"{seconds:.1f} s"
    minutes, sec = divmod(int(round(seconds)), 60)
    if minutes < 60:
        return f"{minutes} min {sec:02d} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min"


class _Counts:
    def __init__(self) -> None:
        self.total = self.done = self.computed = self.failed = 0
        self.t0 = time.perf_counter()
        self.title = ""

    def start(self, *, total: int, done: int, title: str) -> None:
        self.total, self.done, self.title = total, done, title
        self.computed = self.failed = 0
        self.t0 = time.perf_counter()

    def count(self, record: dict[str, Any]) -> None:
        from softdrop_cli.sweep.runner import FAILURE_STATUSES

        self.done += 1
        self.computed += 1
        if record.get("status") in FAILURE_STATUSES:
            self.failed += 1

    def rate(self) -> float | None:
        elapsed = time.perf_counter() - self.t0
        return self.computed / elapsed if self.computed and elapsed > 0 else None

    def line(self) -> str:
        rate = self.rate()
        left = self.total - self.done
        eta = left / rate if rate else None
        pct = 100.0 * self.done / self.total if self.total else 100.0
        parts = [f"{self.title}: {self.done}/{self.total} points ({pct:.0f} %)"]
        if self.failed:
            parts.append(f"{self.failed} failed")
        parts.append(f"{rate:.2f} points/s" if rate else "rate ?")
        parts.append(f"ETA {format_duration(eta)}" if left else
                     f"{format_duration(time.perf_counter() - self.t0)}")
        return ", ".join(parts)


class PlainProgress(_Counts):
    """One line every ``interval_s`` seconds (and at the end): for CI logs and pipes."""

    def __init__(self, stream: TextIO | None = None, interval_s: float = 10.0):
        super().__init__()
        self.stream = stream or sys.stderr
        self.interval_s = interval_s
        self._last = 0.0

    def _print(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    def start(self, *, total: int, done: int, title: str) -> None:
        super().start(total=total, done=done, title=title)
        self._last = time.perf_counter()

    def advance(self, record: dict[str, Any]) -> None:
        self.count(record)
        now = time.perf_counter()
        if now - self._last >= self.interval_s and self.done < self.total:
            self._last = now
            self._print(self.line())

    def note(self, message: str) -> None:
        self._print(message)

    def stop(self) -> None:
        if self.computed:
            self._print(self.line())


class RichProgress(_Counts):
    """A rich progress bar on the terminal (stderr)."""

    def __init__(self, stream: TextIO | None = None):
        super().__init__()
        from rich.console import Console

        self.console = Console(file=stream or sys.stderr)
        self._progress: Any = None
        self._task: Any = None

    def start(self, *, total: int, done: int, title: str) -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            ProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )
        from rich.text import Text

        counts = self

        class RateColumn(ProgressColumn):
            def render(self, task: Any) -> Text:
                rate = counts.rate()
                return Text(f"{rate:.2f} pt/s" if rate else "? pt/s")

        class FailedColumn(ProgressColumn):
            def render(self, task: Any) -> Text:
                return Text(f"{counts.failed} failed" if counts.failed else "",
                            style="red" if counts.failed else "")

        super().start(total=total, done=done, title=title)
        self._progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            RateColumn(), FailedColumn(), TimeElapsedColumn(), TextColumn("ETA"),
            TimeRemainingColumn(), console=self.console, transient=False)
        self._progress.start()
        self._task = self._progress.add_task(title, total=total, completed=done)

    def advance(self, record: dict[str, Any]) -> None:
        self.count(record)
        if self._progress is not None:
            self._progress.update(self._task, completed=self.done)

    def note(self, message: str) -> None:
        if self._progress is not None:
            self._progress.console.print(message)
        else:
            self.console.print(message)

    def stop(self) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None


def make_progress(stream: TextIO | None = None, interval_s: float = 10.0) -> Any:
    """Rich on a terminal, plain lines otherwise."""
    stream = stream or sys.stderr
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):
        tty = False
    return RichProgress(stream) if tty else PlainProgress(stream, interval_s)
