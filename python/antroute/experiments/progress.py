"""The one progress bar of the CLI (plans and sweeps): rich, on stderr, only on a terminal."""

from __future__ import annotations

from typing import Any


def progress_bar(label: str, total: int, counter: str, field: str) -> tuple[Any, Any]:
    """A transient bar ``label [bar] done/total counter {field} time-left`` and its task id."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(
        TextColumn(label),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}" + (f" {counter}" if counter else "")),
        TextColumn("{task.fields[extra]}"),
        TimeRemainingColumn(),
        transient=True,
    )
    return bar, bar.add_task(label, total=total, extra=field)
