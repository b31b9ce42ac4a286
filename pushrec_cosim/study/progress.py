"""Progress of a study on stderr: a bar with ETA (rich) on a terminal, else lines.

When stderr is not a terminal (a log file, CI), one line every :data:`LINE_EVERY` runs
(and at least every :data:`LINE_PERIOD_S` s): ``name: 10/36 runs (3 recovered, 7 fell,
0 failed), 0:00:04 elapsed, about 0:00:10 left``.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from pushrec_cosim.study.summary import count, format_counts
from pushrec_cosim.study.worker import Record

LINE_EVERY = 10
LINE_PERIOD_S = 30.0


class StudyProgress:
    """``with StudyProgress(name, total, already_done) as bar: bar.advance(record)``."""

    def __init__(self, name: str, total: int, completed: int = 0, *,
                 enabled: bool = True, terminal: bool | None = None) -> None:
        self.name, self.total, self.completed = name, total, completed
        self.enabled = enabled
        self.outcomes: list[str] = []
        self.terminal = sys.stderr.isatty() if terminal is None else terminal
        self._t0 = self._last = time.monotonic()
        self._progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("runs, {task.fields[counts]}"), TimeElapsedColumn(),
            TextColumn("ETA"), TimeRemainingColumn(),
            console=Console(stderr=True), disable=not (enabled and self.terminal),
            transient=False)
        self._task = self._progress.add_task(name, total=total, completed=completed,
                                             counts="0 failed")

    @property
    def failed(self) -> int:
        """Failed runs so far."""
        return self.outcomes.count("failed")

    def __enter__(self) -> StudyProgress:
        self._progress.start()
        return self

    def advance(self, record: Record) -> None:
        """Count one finished run by its outcome."""
        self.outcomes.append(record.outcome)
        self.completed += 1
        counts = format_counts(count(self.outcomes))
        self._progress.update(self._task, advance=1, counts=counts)
        if self.enabled and not self.terminal:
            now = time.monotonic()
            n = len(self.outcomes)
            if n % LINE_EVERY == 0 or now - self._last >= LINE_PERIOD_S \
                    or self.completed == self.total:
                self._last = now
                sys.stderr.write(self.line(now) + "\n")
                sys.stderr.flush()

    def line(self, now: float) -> str:
        """The progress line (non-terminal stderr)."""
        elapsed = now - self._t0
        n = len(self.outcomes)
        left = (self.total - self.completed) * elapsed / n if n else 0.0
        return (f"{self.name}: {self.completed}/{self.total} runs "
                f"({format_counts(count(self.outcomes))}), {_hms(elapsed)} elapsed, "
                f"about {_hms(left)} left")

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self._progress.stop()


def _hms(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}:{s % 3600 // 60:02d}:{s % 60:02d}"
