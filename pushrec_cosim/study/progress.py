"""A progress bar with ETA on stderr (rich), counting done and failed runs."""

from __future__ import annotations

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

from pushrec_cosim.study.worker import Record


class StudyProgress:
    """``with StudyProgress(total, already_done) as bar: bar.advance(record)``."""

    def __init__(self, name: str, total: int, completed: int = 0, *,
                 enabled: bool = True) -> None:
        self.failed = 0
        self.enabled = enabled
        self._progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("runs, {task.fields[failed]} failed"), TimeElapsedColumn(),
            TextColumn("ETA"), TimeRemainingColumn(),
            console=Console(stderr=True), disable=not enabled, transient=False)
        self._task = self._progress.add_task(name, total=total, completed=completed,
                                             failed=0)

    def __enter__(self) -> StudyProgress:
        self._progress.start()
        return self

    def advance(self, record: Record) -> None:
        """Count one finished run (and whether it failed)."""
        if record.status == "failed":
            self.failed += 1
        self._progress.update(self._task, advance=1, failed=self.failed)

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self._progress.stop()
