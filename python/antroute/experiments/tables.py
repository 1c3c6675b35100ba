"""Tables for the terminal (``compare``, ``sweep``): rich tables laid out for the width the
terminal really has. Columns are kept in order of importance: when the table does not fit, the
least important ones are left out (and named in the caption) until it does, and what still does
not fit folds inside its cell instead of wrapping the whole table into a mess."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Column:
    """A column: its header, its importance (0 is kept longest) and its alignment."""

    header: str
    priority: int = 0
    justify: str = "right"


def console(file: Any = None, width: int | None = None) -> Any:
    """A rich console on ``file`` at the terminal's width (80 when it is not a terminal and
    ``COLUMNS`` is not set), or at ``width``."""
    from rich.console import Console

    return Console(file=file, width=width, soft_wrap=False)


def fit_table(
    title: str | None,
    columns: Sequence[Column],
    rows: Sequence[Sequence[str]],
    width: int,
    caption: str | None = None,
    more: str = "see --json",
) -> Any:
    """A rich ``Table`` of ``rows`` that fits in ``width`` characters.

    Examples
    --------
    >>> cols = [Column("planner", 0, "left"), Column("length km", 0), Column("time ms", 5)]
    >>> t = fit_table("t", cols, [["aco", "110.60", "2.1"]], width=22)
    >>> [c.header for c in t.columns], t.caption
    (['planner', 'length km'], 'left out to fit 22 columns: time ms (see --json)')
    """
    from rich.console import Console
    from rich.table import Table

    keep = list(range(len(columns)))
    dropped: list[int] = []

    def build(indices: list[int], fold: bool) -> Table:
        shown_caption = caption
        if dropped:
            names = ", ".join(columns[i].header for i in sorted(dropped))
            note = f"left out to fit {width} columns: {names} ({more})"
            shown_caption = note if caption is None else f"{caption}\n{note}"
        table = Table(title=title, caption=shown_caption)
        for i in indices:
            c = columns[i]
            table.add_column(
                c.header,
                justify=c.justify,  # type: ignore[arg-type]
                no_wrap=not fold,
                overflow="fold",
            )
        for row in rows:
            table.add_row(*(row[i] for i in indices))
        return table

    measure = Console(width=10_000)

    def needed(table: Table) -> int:
        return measure.measure(table).maximum

    table = build(keep, fold=False)
    while needed(table) > width and len(keep) > 1:
        least = max(keep, key=lambda i: (columns[i].priority, i))
        if columns[least].priority == 0:
            break  # only essential columns are left: fold them instead
        keep.remove(least)
        dropped.append(least)
        table = build(keep, fold=False)
    if needed(table) > width:
        table = build(keep, fold=True)
    return table
