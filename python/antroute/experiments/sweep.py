"""Parameter sweeps: the cartesian product of parameter values x seeds x scenarios, one row per
run in a SQLite database, on a local process pool or a Dask distributed cluster. Runs already in
the database are skipped, so an interrupted sweep resumes where it stopped; rows are written as
they finish and committed at least every second (and on an interruption), so a killed sweep
loses at most the runs of its last second. Memory does not grow with the number of runs (specs
made lazily, a bounded window in flight: `antroute.experiments.pools`); the summary is
`antroute.experiments.sweep_summary`'s. `antroute reproduce` uses the same machinery."""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import sqlite3
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Sequence, Sized
from dataclasses import dataclass, field
from typing import Any

from antroute.errors import LimitError, ParameterError
from antroute.version import __version__

#: Most runs one sweep may ask for.
MAX_RUNS = 1_000_000

#: Result fields stored as columns (the whole result is kept as JSON too).
METRICS = [
    ("status", "TEXT"),
    ("feasible", "INTEGER"),
    ("length_km", "REAL"),
    ("length_cells", "REAL"),
    ("colony_length_cells", "REAL"),
    ("optimal_length_km", "REAL"),
    ("optimality_gap", "REAL"),
    ("max_turn_deg", "REAL"),
    ("turn_violations", "INTEGER"),
    ("threat_violations", "INTEGER"),
    ("min_clearance_km", "REAL"),
    ("exposure", "REAL"),
    ("path_source", "TEXT"),
    ("steps_total", "INTEGER"),
    ("steps_first_iteration", "INTEGER"),
    ("iterations", "INTEGER"),
    ("ants", "INTEGER"),
    ("elapsed_ms", "REAL"),
    ("detection", "REAL"),
    ("detection_gap", "REAL"),
]

SCHEMA = (
    "CREATE TABLE IF NOT EXISTS runs (key TEXT PRIMARY KEY, experiment TEXT, scenario TEXT, "
    "planner TEXT, parameters TEXT, seed INTEGER, version TEXT, "
    + ", ".join(f"{name} {kind}" for name, kind in METRICS)
    + ", result TEXT)"
)


@dataclass(frozen=True)
class RunSpec:
    """One run: a scenario (as TOML text, so that it travels to any worker), a planner, its
    parameters and a seed. ``experiment`` groups runs in the database."""

    scenario_toml: str
    scenario_name: str
    planner: str = "aco"
    parameters: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    experiment: str = "sweep"
    certify: bool = True
    keep_iterations: bool = False
    #: A flight instead of a plan: a radar pops up on the route planned before take-off this far
    #: along it (0 to 1), and ``planner`` replans (`pop_up_flight`).
    pop_up_at: float | None = None

    @property
    def key(self) -> str:
        fields = [
            self.experiment,
            self.scenario_toml,
            self.planner,
            self.parameters,
            self.seed,
            self.certify,
            self.keep_iterations,
        ]
        if self.pop_up_at is not None:  # a plan's key stays what it was
            fields.append(self.pop_up_at)
        blob = json.dumps(fields, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:32]


#: The pop-up radar of a flight run (`pop_up_flight`): the paper's radius (3 cells), appearing
#: when the UAV is this many cells of route before its edge.
POP_UP_RADIUS_CELLS = 3.0
POP_UP_LEAD_CELLS = 8.0


def pop_up_flight(scenario: Any, planner: str, parameters: dict, seed: int, at: float) -> dict:
    """The paper's section 4.8.3 on one scenario: plan before take-off, then a radar of radius
    :data:`POP_UP_RADIUS_CELLS` appears centred on that route ``at`` (0 to 1) of the way along
    it, once the UAV is :data:`POP_UP_LEAD_CELLS` of route before its edge (at take-off if the
    UAV is nearer), and ``planner`` replans in flight. The flown length is set against the
    optimum known in hindsight: the lattice optimum from the same start of the scenario with
    the pop-up present from take-off. A flight that keeps out of the pop-up once known flies a
    route of that scenario (it learns of the radar before reaching it), so its gap is >= 0.

    Gives the flight's record (``flight``, without the per-event routes), the pop-up, and
    ``hindsight_km`` (None when the scenario with the pop-up has no route)."""
    from antroute import api
    from antroute.flight import Flight

    flight = Flight(scenario, planner=planner, seed=seed, certify=True, **parameters)
    definition = flight.scenario.to_dict()
    km = definition["map"]["cell_km"]
    route = flight.route
    legs = [
        ((bx - ax) ** 2 + (by - ay) ** 2) ** 0.5
        for (ax, ay), (bx, by) in itertools.pairwise(route.tolist())
    ]
    goal, walked = at * sum(legs), 0.0
    center = route[-1].tolist()
    for (a, b), leg in zip(itertools.pairwise(route.tolist()), legs, strict=True):
        if walked + leg >= goal and leg > 0:
            t = (goal - walked) / leg
            center = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
            break
        walked += leg
    radius = POP_UP_RADIUS_CELLS
    at_km = max(0.0, (goal - radius - POP_UP_LEAD_CELLS) * km)
    pop_up = {"at_km": at_km, "radar": {"center": center, "radius": radius}}
    flight.add_event(pop_up)
    flight.advance(1e12)
    report = flight.report
    for e in report["events"]:
        e.pop("route_before", None)
        e.pop("route_after", None)
    known = {**definition, "radar": [*definition.get("radar", []), pop_up["radar"]]}
    known.pop("event", None)
    try:
        hindsight = api.plan(
            api.Scenario.from_json(json.dumps(known), f"{scenario.name} with the pop-up"),
            "optimal",
        )
        hindsight_km = hindsight.length_km if hindsight.status == "found" else None
    except ValueError:  # the pop-up covers the start or the target: no such scenario
        hindsight_km = None
    return {"flight": report, "pop_up": pop_up, "at": at, "hindsight_km": hindsight_km}


def _flight_row(spec: RunSpec, scenario: Any, parameters: dict) -> dict[str, Any]:
    data = pop_up_flight(scenario, spec.planner, parameters, spec.seed, spec.pop_up_at)
    report, event = data["flight"], data["flight"]["events"][0]
    flown, hindsight = report["flown_length_km"], data["hindsight_km"]
    return {
        "status": report["status"],
        "feasible": report["feasible"],
        "length_km": flown,
        "optimal_length_km": hindsight,
        "optimality_gap": None if not hindsight else flown / hindsight - 1.0,
        "iterations": event.get("iterations"),
        "elapsed_ms": event.get("replan_ms"),
        "result": data,
    }


def run_spec(spec: RunSpec) -> dict[str, Any]:
    """Run one spec and return its database row. A top-level function, so that process pools and
    Dask workers can run it with only antroute installed.

    The runs of a sweep already fill every core, one per process, so a colony run here walks on
    one thread unless the spec says otherwise (its results are the same for any thread count)."""
    from antroute import api

    scenario = api.Scenario.from_toml(spec.scenario_toml, spec.scenario_name)
    parameters = dict(spec.parameters)
    if spec.planner == "aco":
        parameters.setdefault("threads", 1)
    if spec.pop_up_at is not None:
        flown = _flight_row(spec, scenario, parameters)
        data = flown.pop("result")
    else:
        r = api.plan(scenario, spec.planner, seed=spec.seed, certify=spec.certify, **parameters)
        data = r.to_dict()
        if not spec.keep_iterations:
            data.pop("per_iteration", None)
        flown = data
    row = {
        "key": spec.key,
        "experiment": spec.experiment,
        "scenario": scenario.name,
        "planner": spec.planner,
        "parameters": json.dumps(spec.parameters, sort_keys=True),
        "seed": spec.seed,
        "version": __version__,
        "result": json.dumps(data),
    }
    for name, _ in METRICS:
        value = flown.get(name)
        row[name] = int(value) if isinstance(value, bool) else value
    return row


class DatabaseError(ParameterError):
    """The sweep database cannot be opened, read or written."""


def database_problem(path: str, e: sqlite3.Error) -> DatabaseError:
    """The one-line error for ``e`` met on the database at ``path``: what is wrong with it."""
    name = getattr(e, "sqlite_errorname", "")
    if name.startswith(("SQLITE_BUSY", "SQLITE_LOCKED")):
        why = "is locked by another program (another sweep writing it?); wait for it to end"
    elif name.startswith("SQLITE_CANTOPEN") and not os.path.isdir(
        os.path.dirname(os.path.abspath(path))
    ):
        why = "cannot be made: its folder does not exist"
    elif name.startswith(("SQLITE_READONLY", "SQLITE_CANTOPEN")):
        why = "cannot be written (the file or its folder is read-only)"
    elif name.startswith(("SQLITE_FULL", "SQLITE_IOERR")):
        # SQLite's journal has rolled the failed transaction back
        why = (
            "cannot be written (no room: the disk is full or a file size limit is reached); "
            "the runs written before are kept"
        )
    else:
        return DatabaseError(
            f"{path}: not a sweep database that can be written ({e}); "
            "give another parameter `db_path`"
        )
    return DatabaseError(f"{path}: the sweep database {why}; or give another parameter `db_path`")


def open_db(path: str | os.PathLike[str], *, write: bool = True) -> sqlite3.Connection:
    """The sweep database at ``path``, created if new; refused with the file's name and what is
    wrong when it is not a database, not a sweep's, locked by another program, or (``write``)
    cannot be written: a trial write, rolled back, finds that before the first run."""
    path = os.fspath(path)
    try:
        db = sqlite3.connect(path, timeout=LOCK_TIMEOUT_S)
        db.execute(SCHEMA)
        db.commit()
        columns = {row[1] for row in db.execute("PRAGMA table_info(runs)")}
    except sqlite3.Error as e:
        raise database_problem(path, e) from None
    missing = {"key", "result", "parameters"} - columns
    if missing:
        db.close()
        raise DatabaseError(
            f"{path}: its table `runs` is not a sweep's (no {', '.join(sorted(missing))} column); "
            "give another parameter `db_path`"
        )
    # a sweep's database from before a figure had its column (the detection, issue 34): the
    # column is added, empty for the rows it already holds (their results keep the figure)
    added = [(name, kind) for name, kind in METRICS if name not in columns]
    if added and write:
        try:
            for name, kind in added:
                db.execute(f"ALTER TABLE runs ADD COLUMN {name} {kind}")
            db.commit()
        except sqlite3.Error as e:
            db.close()
            raise database_problem(path, e) from None
    if write:
        try:  # the journal and the file itself, as a run's row will need them
            db.execute("INSERT INTO runs (key) VALUES (?)", (_TRIAL_KEY,))
            db.rollback()
        except sqlite3.Error as e:
            db.close()
            raise database_problem(path, e) from None
    return db


#: Seconds to wait for another program's lock on the database before saying it is locked.
LOCK_TIMEOUT_S = 5.0
#: The key of the trial write of `open_db` (rolled back; no run's key has this form).
_TRIAL_KEY = "antroute: trial write"
#: Rows are committed together (one journal sync) at most this many at a time, at least this
#: often, and when the sweep ends or is interrupted.
COMMIT_ROWS = 256
COMMIT_S = 1.0


def _insert(db: sqlite3.Connection, row: dict[str, Any]) -> None:
    cols = list(row)
    db.execute(
        f"INSERT OR REPLACE INTO runs ({', '.join(cols)}) VALUES ({', '.join('?' * len(cols))})",
        [row[c] for c in cols],
    )


def planner_keys(planner: str) -> set[str]:
    """The parameter names ``planner`` accepts (the core's, with ``threads`` and the like)."""
    from antroute.api import resolve_parameters

    return set(resolve_parameters(planner))


def planners_of(grid: dict[str, list[Any]], base: dict[str, Any] | None, planner: str) -> list[str]:
    """The planners a sweep runs: ``planner=`` in the grid or the fixed parameters, else
    ``planner``."""
    if "planner" in grid:
        names = grid["planner"]
    elif base and "planner" in base:
        names = [base["planner"]]
    else:
        names = [planner]
    out = []
    for name in names:
        if not isinstance(name, str):
            raise ParameterError(f"planner: must be a planner name, got {name!r}")
        if name not in out:
            out.append(name)
    return out


def split_planners(
    grid: dict[str, list[Any]], base: dict[str, Any] | None, planner: str
) -> tuple[dict[str, list[Any]], dict[str, Any], list[str], dict[str, set[str]]]:
    """A sweep's grid and fixed parameters without ``planner``, the planners it runs
    (:func:`planners_of`) and the parameter keys each takes."""
    grid = dict(grid)
    base = dict(base or {})
    planners = planners_of(grid, base, planner)
    grid.pop("planner", None)
    base.pop("planner", None)
    return grid, base, planners, {p: planner_keys(p) for p in planners}


def for_planner(params: dict[str, Any], accepted: set[str]) -> dict[str, Any]:
    """The parameters of a combination that a planner takes (the rest do not apply to it)."""
    return {k: v for k, v in params.items() if k in accepted}


def _distinct(values: Iterable[Any]) -> list[Any]:
    """``values`` without repeats (as their JSON tells them apart, as a run's key does)."""
    seen: dict[str, Any] = {}
    for v in values:
        seen.setdefault(json.dumps(v, sort_keys=True), v)
    return list(seen.values())


class GridSpecs:
    """The runs of a sweep (:func:`grid_specs`), made one at a time as they are iterated, so that
    a million of them are never all in memory; ``len`` counts them, :meth:`combinations` gives
    each planner's parameter combinations once (to validate before any run)."""

    def __init__(
        self,
        scenarios: list[tuple[str, str]],
        planners: list[tuple[str, dict[str, Any], list[str], list[list[Any]]]],
        seeds: int,
        experiment: str,
    ):
        self._scenarios = scenarios  # (name, TOML)
        self._planners = planners  # (planner, fixed parameters, grid names, their values)
        self._seeds = seeds
        self._experiment = experiment

    def combinations(self) -> Iterator[tuple[str, dict[str, Any]]]:
        """Every (planner, parameters) of the sweep, once."""
        for planner, fixed, names, values in self._planners:
            for combo in itertools.product(*values):
                yield planner, {**fixed, **dict(zip(names, combo, strict=True))}

    def __len__(self) -> int:
        from math import prod

        combos = sum(prod(len(v) for v in values) for _, _, _, values in self._planners)
        return len(self._scenarios) * combos * self._seeds

    def __iter__(self) -> Iterator[RunSpec]:
        for name, toml in self._scenarios:
            for planner, params in self.combinations():
                for seed in range(self._seeds):
                    yield RunSpec(toml, name, planner, params, seed, self._experiment)


def grid_specs(
    scenarios: Sequence[Any],
    grid: dict[str, list[Any]],
    seeds: int,
    planner: str = "aco",
    base: dict[str, Any] | None = None,
    experiment: str = "sweep",
) -> GridSpecs:
    """The cartesian product of ``grid`` values x seeds 0..seeds-1 x scenarios, as a
    :class:`GridSpecs` (iterated lazily; each run once).

    ``planner`` may be a grid dimension (``grid["planner"] = ["aco", "optimal"]``) or a fixed
    parameter (``base["planner"]``). A parameter is given to the planners that take it and left
    out for the others, whose runs are then not repeated; a parameter that no planner of the
    sweep takes is refused.

    Examples
    --------
    >>> from antroute import load_scenario
    >>> specs = grid_specs([load_scenario("paper-two-adjusted")],
    ...                    {"planner": ["aco", "optimal"], "alpha": [1, 2]}, seeds=2)
    >>> sorted({(s.planner, json.dumps(s.parameters)) for s in specs}), len(specs)
    ([('aco', '{"alpha": 1}'), ('aco', '{"alpha": 2}'), ('optimal', '{}')], 6)
    """
    from math import prod

    from antroute.api import PLANNERS, resolve_parameters

    for s in scenarios:
        if s.member_names:
            raise ParameterError(
                f"parameter `scenarios`: {s.name} is a fleet ([[member]]); a sweep plans one UAV"
            )

    grid, base, planners, accepted = split_planners(grid, base, planner)
    for name in [*sorted(grid), *sorted(base)]:
        if not any(name in keys for keys in accepted.values()):
            only = ", ".join(planners)
            if not any(name in planner_keys(p) for p in PLANNERS):
                # the core's own message, with the nearest known name as a suggestion
                known = next((p for p in planners if accepted[p]), planners[0])
                resolve_parameters(known, **{name: (grid.get(name) or [base[name]])[0]})
            raise ParameterError(f"parameter `{name}`: no planner of this sweep ({only}) takes it")
    names = sorted(grid)
    total = prod(len(grid[n]) for n in names) * seeds * len(scenarios) * len(planners)
    if total > MAX_RUNS:
        raise LimitError(f"sweep: {total:,} runs requested; at most {MAX_RUNS:,} are supported")
    # each planner over the grid dimensions it takes only: no run twice, and no set of the keys
    # seen to find repeats
    per_planner = []
    for p in planners:
        taken = [n for n in names if n in accepted[p]]
        fixed = {k: v for k, v in for_planner(base, accepted[p]).items() if k not in taken}
        per_planner.append((p, fixed, taken, [_distinct(grid[n]) for n in taken]))
    distinct = {(s.name, s.to_toml()): None for s in scenarios}
    return GridSpecs(list(distinct), per_planner, seeds, experiment)


def _progress(total: int | None) -> tuple[Any, Callable[[], None]]:
    if not sys.stderr.isatty():
        return None, lambda: None
    from antroute.experiments.progress import progress_bar

    bar, task = progress_bar("runs", total or 0, "", "")

    def advance() -> None:
        bar.advance(task)
        speed = bar.tasks[0].speed
        bar.update(task, extra="" if speed is None else f"{speed:.1f} runs/s")

    return bar, advance


#: Keys looked up in the database at a time to skip the runs it already has.
LOOKUP_KEYS = 500


def _not_done(
    db: sqlite3.Connection, specs: Iterable[RunSpec], counts: dict[str, int]
) -> Iterator[RunSpec]:
    """The specs whose runs the database does not have yet (counted ``skipped`` otherwise),
    looked up :data:`LOOKUP_KEYS` at a time."""
    it = iter(specs)
    while chunk := list(itertools.islice(it, LOOKUP_KEYS)):
        keys = [s.key for s in chunk]
        query = f"SELECT key FROM runs WHERE key IN ({', '.join('?' * len(keys))})"
        done = {k for (k,) in db.execute(query, keys)}
        for spec, key in zip(chunk, keys, strict=True):
            if key in done:
                counts["skipped"] += 1
            else:
                yield spec


def run_all(
    specs: Iterable[RunSpec],
    db_path: str | os.PathLike[str],
    *,
    scheduler: str | None = None,
    workers: int | None = None,
) -> dict[str, int]:
    """Run every spec not yet in the database at ``db_path``; returns ``{"ran", "skipped"}``.

    Runs go to a local process pool of ``workers`` processes (default: every core; 1 runs them
    in this process) or, with ``scheduler="tcp://host:port"``, to a Dask distributed cluster.
    The engine itself is single-threaded per plan, so the pool does not oversubscribe the cores.

    Memory stays bounded whatever the number of runs: specs are taken from ``specs`` as runs
    are submitted (a bounded window of them in flight, `antroute.experiments.pools`), the database
    is asked which it already has a few hundred at a time, and each row is written as it
    finishes (committed together every :data:`COMMIT_ROWS` rows or :data:`COMMIT_S` seconds, and
    when the sweep ends or is interrupted). A failed write loses no row committed before it:
    SQLite's
    journal rolls the failed transaction back.
    """
    path = os.fspath(db_path)
    if scheduler is not None:
        from antroute.experiments.pools import scheduler_address

        scheduler = scheduler_address(scheduler)  # a bad address is told before the database
    db = open_db(path)
    counts = {"ran": 0, "skipped": 0}
    bar, advance = _progress(len(specs) if isinstance(specs, Sized) else None)
    rows = _execute(_not_done(db, specs, counts), scheduler, workers)
    uncommitted, last_commit = 0, time.monotonic()
    failed = False
    try:
        if bar is not None:
            bar.start()
        for row in rows:
            try:
                _insert(db, row)
                uncommitted += 1
                if uncommitted >= COMMIT_ROWS or time.monotonic() - last_commit >= COMMIT_S:
                    db.commit()
                    uncommitted, last_commit = 0, time.monotonic()
            except sqlite3.Error as e:
                failed = True
                raise database_problem(path, e) from None
            counts["ran"] += 1
            advance()
        db.commit()
    finally:
        if bar is not None:
            bar.stop()
        try:
            if failed:
                db.rollback()
            else:
                db.commit()  # an interruption keeps the rows that finished
        except sqlite3.Error:
            pass  # the error being raised already says what is wrong
        rows.close()  # stops the pool: runs not started are cancelled
        db.close()
    return counts


def _execute(pending: Iterable[RunSpec], scheduler: str | None, workers: int | None):
    from antroute.experiments.pools import run_local, run_on_cluster

    it = iter(pending)
    head = list(itertools.islice(it, 2))
    if not head:
        return
    rest = itertools.chain(head, it)
    if scheduler is not None:
        yield from run_on_cluster(run_spec, rest, scheduler)
        return
    workers = workers or os.cpu_count() or 1
    if workers == 1 or len(head) == 1:
        for spec in rest:
            yield run_spec(spec)
        return
    yield from run_local(run_spec, rest, workers)


def load_rows(db_path: str | os.PathLike[str], experiment: str | None = None) -> list[dict]:
    """The rows of a database as dicts (``result`` parsed), optionally of one experiment."""
    db = open_db(db_path, write=False)
    db.row_factory = sqlite3.Row
    query = "SELECT * FROM runs" + (" WHERE experiment = ?" if experiment else "")
    try:
        rows = [dict(r) for r in db.execute(query, (experiment,) if experiment else ())]
    except sqlite3.DatabaseError as e:
        raise DatabaseError(f"{os.fspath(db_path)}: cannot read the runs: {e}") from None
    finally:
        db.close()
    for r in rows:
        try:
            r["result"] = json.loads(r["result"])
            r["parameters"] = json.loads(r["parameters"])
        except (TypeError, json.JSONDecodeError):
            raise DatabaseError(
                f"{os.fspath(db_path)}: run {r.get('key')!r} holds no result JSON; the database "
                "was changed outside antroute"
            ) from None
    rows.sort(key=lambda r: (r["scenario"], r["planner"], json.dumps(r["parameters"]), r["seed"]))
    return rows


def parse_grid(items: Sequence[str], parameter: str = "grid") -> dict[str, list[Any]]:
    """``["alpha=1,2,4", "heuristic=original,improved"]`` -> ``{"alpha": [1, 2, 4], ...}``;
    its errors name ``parameter`` (the CLI's ``--grid``, or ``--set`` for ``set``).

    Examples
    --------
    >>> parse_grid(["alpha=1,2.5", "refine=true,false", "heuristic=improved"])
    {'alpha': [1, 2.5], 'refine': [True, False], 'heuristic': ['improved']}
    """
    grid: dict[str, list[Any]] = {}
    for item in items:
        name, eq, values = item.partition("=")
        if not eq or not name or not values:
            raise ParameterError(f"parameter `{parameter}`: expected NAME=V1,V2,..., got {item!r}")
        parsed = []
        for v in values.split(","):
            try:
                parsed.append(json.loads(v))
            except json.JSONDecodeError:
                parsed.append(v)
        grid[name.strip()] = parsed
    return grid
