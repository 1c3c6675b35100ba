"""The summary of a sweep: one line per scenario, planner and combination of parameters, with
the statistics of its runs (`antroute.experiments.stats`), gathered from the database a few
hundred rows at a time so that a million rows need none kept; and its table for the terminal."""

from __future__ import annotations

import itertools
import json
import os
import sqlite3
from array import array
from collections.abc import Iterable, Sequence
from typing import Any

from antroute.experiments.sweep import (
    LOOKUP_KEYS,
    RunSpec,
    database_problem,
    for_planner,
    open_db,
    split_planners,
)

#: The figures summarised, each kept as 8 bytes a run.
_FIGURES = ("length", "gap", "steps", "detection", "detection_gap")


class _Groups:
    """The figures of a sweep's summary, gathered run by run: per (scenario, planner,
    parameters as JSON) the number of runs, of feasible ones, and the lengths, gaps and steps
    (8 bytes a value), so that the summary of a million rows needs no row kept."""

    def __init__(self) -> None:
        self._groups: dict[tuple[str, str, str], dict[str, Any]] = {}

    def add(self, scenario: str, planner: str, parameters: str, feasible: Any, *figures: Any):
        group = self._groups.get((scenario, planner, parameters))
        if group is None:
            group = {
                "runs": 0,
                "feasible": 0,
                **{k: array("d") for k in _FIGURES},
            }
            self._groups[(scenario, planner, parameters)] = group
        group["runs"] += 1
        group["feasible"] += bool(feasible)
        for key, value in zip(_FIGURES, figures, strict=True):
            if value is not None:
                group[key].append(value)

    def lines(self) -> list[dict[str, Any]]:
        from antroute.experiments.stats import summarize

        return [
            {
                "scenario": scenario,
                "planner": planner,
                "parameters": json.loads(params),
                "runs": g["runs"],
                "feasible": g["feasible"],
                "length_km": summarize(g["length"], lower=0.0),
                "gap": summarize(g["gap"]),
                "steps": summarize(g["steps"], lower=0.0),
                "detection": summarize(g["detection"], lower=0.0),
                "detection_gap": summarize(g["detection_gap"]),
            }
            for (scenario, planner, params), g in self._groups.items()
        ]


def summary_rows(rows: list[dict]) -> list[dict[str, Any]]:
    """One line per (scenario, planner, parameters): runs, feasible, length and steps statistics."""
    groups = _Groups()
    for r in rows:
        groups.add(
            r["scenario"], r["planner"], json.dumps(r["parameters"]), r["feasible"],
            r["length_km"], r["optimality_gap"], r["steps_total"], r.get("detection"),
            r.get("detection_gap"),
        )  # fmt: skip
    return groups.lines()


def summary_of(db_path: str | os.PathLike[str], specs: Iterable[RunSpec]) -> list[dict[str, Any]]:
    """:func:`summary_rows` of the runs of ``specs`` in the database at ``db_path``, read a few
    hundred at a time (only the columns the summary needs), so that memory stays bounded."""
    path = os.fspath(db_path)
    db = open_db(path, write=False)
    groups = _Groups()
    it = iter(specs)
    try:
        while chunk := [s.key for s in itertools.islice(it, LOOKUP_KEYS)]:
            query = (
                "SELECT scenario, planner, parameters, feasible, length_km, optimality_gap, "
                "steps_total, detection, detection_gap FROM runs "
                f"WHERE key IN ({', '.join('?' * len(chunk))})"
            )
            for row in db.execute(query, chunk):
                groups.add(*row)
    except sqlite3.Error as e:
        raise database_problem(path, e) from None
    finally:
        db.close()
    return groups.lines()


def summary_table(
    lines: list[dict],
    scenarios: Sequence[Any],
    grid: dict[str, list[Any]],
    base: dict[str, Any] | None,
    planner: str,
    title: str | None = None,
    width: int = 220,
) -> Any:
    """The summary of a sweep (``lines``, from :func:`summary_of` or :func:`summary_rows`) as a
    rich table at most ``width`` wide: one line per scenario and combination of the grid's
    values. With one planner its figures have a column each; with several (``planner`` swept),
    each planner has one column of ``feasible/runs``, length and gap, so that planners compare
    side by side on the same combination."""
    from antroute.experiments.stats import MIN_RUNS_FOR_INTERVAL, fmt
    from antroute.experiments.tables import Column, fit_table

    grid, base, planners, accepted = split_planners(grid, base, planner)
    lines = {
        (line["scenario"], line["planner"], json.dumps(line["parameters"], sort_keys=True)): line
        for line in lines
    }
    names = sorted(grid)
    # risk mode certified: the detection and its gap to the exact budget point beside the length
    risk = any(line["detection_gap"].get("n") for line in lines.values())

    def shown(params: dict[str, Any]) -> str:
        return " ".join(f"{k}={v}" for k, v in sorted(params.items())) or "defaults"

    table_rows = []
    few = False  # a cell with too few runs for an interval (said once, in the caption)
    # a planner that takes none of a swept parameter ran once for all its values: its cell is
    # shown in the first row of them, and the later rows say so
    ignores = {p: [n for n in names if n not in accepted[p]] for p in planners}
    for scenario in scenarios:
        shown_keys: set[tuple[str, str]] = set()
        for values in itertools.product(*(grid[n] for n in names)):
            params = {**base, **dict(zip(names, values, strict=True))}
            found = []
            repeated = []
            for p in planners:
                key = json.dumps(for_planner(params, accepted[p]), sort_keys=True)
                found.append(lines.get((scenario.name, p, key)))
                repeated.append((p, key) in shown_keys)
                shown_keys.add((p, key))
            if len(planners) == 1:
                line = found[0]
                if line is None:
                    continue
                table_rows.append(
                    [
                        scenario.name,
                        shown(params),
                        str(line["runs"]),
                        f"{line['feasible']}/{line['runs']}",
                        fmt(line["length_km"], why=False),
                        fmt(line["gap"], 2, 100.0, why=False),
                        *(
                            [fmt(line["detection"], 4, why=False),
                             fmt(line["detection_gap"], 4, why=False)]
                            if risk else []
                        ),
                        fmt(line["steps"], 0, why=False),
                    ]
                )  # fmt: skip
                few |= 0 < line["length_km"].get("n", 0) < MIN_RUNS_FOR_INTERVAL
            else:
                cells = []
                for p, line, again in zip(planners, found, repeated, strict=True):
                    if line is None:
                        cells.append("-")
                        continue
                    if again:
                        cells.append(f"as above ({p} takes no {', '.join(ignores[p])})")
                        continue
                    text = f"{line['feasible']}/{line['runs']} feasible"
                    if line["length_km"].get("n"):
                        text += f"\n{fmt(line['length_km'], unit=' km', why=False)}"
                    if line["gap"].get("n"):
                        text += f"\ngap {fmt(line['gap'], 2, 100.0, unit=' %', why=False)}"
                    if risk and line["detection_gap"].get("n"):
                        text += f"\ndetection {fmt(line['detection'], 4, why=False)}"
                        text += f"\nrisk gap {fmt(line['detection_gap'], 4, why=False)}"
                    few |= 0 < line["length_km"].get("n", 0) < MIN_RUNS_FOR_INTERVAL
                    cells.append(text)
                table_rows.append([scenario.name, shown(params), *cells])
    if len(planners) == 1:
        columns = [
            Column("scenario", 0, "left"), Column("parameters", 0, "left"), Column("runs", 2),
            Column("feasible", 0), Column("length km", 0), Column("gap %", 1),
            *([Column("detection", 0), Column("risk gap", 1)] if risk else []),
            Column("steps", 3),
        ]  # fmt: skip
        title = f"planner {planners[0]}" if title is None else f"{title} (planner {planners[0]})"
    else:
        columns = [Column("scenario", 0, "left"), Column("parameters", 0, "left")]
        columns += [Column(p, 0) for p in planners]
    caption = (
        f"(n = N): fewer than {MIN_RUNS_FOR_INTERVAL} runs, too few for a 95 % confidence interval"
        if few
        else None
    )
    return fit_table(title, columns, table_rows, width, caption=caption, more="all in the database")
