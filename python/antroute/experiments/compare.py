"""Compare planners on one scenario (``antroute compare``): every planner runs on the same world
model, stochastic ones over several seeds, and each is measured by the same checker and set
against the proven lattice optimum."""

from __future__ import annotations

import json
import math
import statistics
from array import array
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from functools import partial
from typing import Any, NamedTuple

from antroute.api import PLANNER_INFO, PlanResult, load_scenario, plan

#: Planners whose result depends on the seed, as the registry (the core's and OMPL's) says.
STOCHASTIC = {name for name, _, seeded, _ in PLANNER_INFO if seeded}


#: The figures of a run that the comparison's table, statistics and JSON need, as the
#: ``PlanResult`` fields of the same names; a run kept by a comparison keeps nothing else.
FIGURES = (
    "length_km", "optimality_gap", "max_turn_deg", "min_clearance_km", "exposure",
    "elapsed_ms", "optimal_length_km", "detection", "detection_gap",
)  # fmt: skip
#: The figures that are counts (kept as whole numbers).
COUNTS = ("turn_violations", "threat_violations")
_NO_COUNT = -(2**63)  # a missing count in its column


class RunFigures(NamedTuple):
    """One run as a comparison keeps it: its seed, outcome and figures (``None`` where the
    result has none)."""

    planner: str
    seed: int
    status: str
    feasible: bool
    optimal_status: str | None
    length_km: float | None
    optimality_gap: float | None
    max_turn_deg: float | None
    min_clearance_km: float | None
    exposure: float | None
    elapsed_ms: float | None
    optimal_length_km: float | None
    detection: float | None
    detection_gap: float | None
    turn_violations: int | None
    threat_violations: int | None

    def to_dict(self) -> dict[str, Any]:
        """The run as the object of ``runs`` in ``antroute compare --json``: the keys of
        ``antroute plan --json`` that the comparison keeps."""
        return self._asdict()


#: Bytes a comparison keeps per run (its columns of figures, with the arrays' spare room):
#: at :data:`MAX_RUNS` runs about 100 MB, whatever the map (a plan's own result, route and
#: pheromone map are let go as soon as its figures are taken).
RUN_BYTES = 120


class RunTable:
    """The runs of one planner as columns of their figures (:data:`RUN_BYTES` a run), so that
    a comparison of a million runs fits in memory. ``append`` takes a ``PlanResult``; indexing
    and iterating give :class:`RunFigures`. With ``keep_results`` the whole results are kept
    as well (in ``results``), for callers that compare a few runs and want their routes."""

    def __init__(self, planner: str, keep_results: bool = True):
        self.planner = planner
        self.results: list[PlanResult] | None = [] if keep_results else None
        self._seeds = array("q")
        self._feasible = array("b")
        self._status = array("B")
        self._optimal_status = array("B")
        self._texts: list[str | None] = []  # the status texts met; the columns hold indices
        self._figures = {key: array("d") for key in FIGURES}
        self._counts = {key: array("q") for key in COUNTS}

    def _code(self, text: str | None) -> int:
        if text not in self._texts:
            self._texts.append(text)
        return self._texts.index(text)

    def append(self, result: PlanResult) -> None:
        """Keep the figures of ``result`` (and the result itself with ``keep_results``)."""
        self._seeds.append(result.seed)
        self._feasible.append(bool(result.feasible))
        self._status.append(self._code(result.status))
        self._optimal_status.append(self._code(result.optimal_status))
        for key, column in self._figures.items():
            value = getattr(result, key)
            column.append(math.nan if value is None else value)
        for key, column in self._counts.items():
            value = getattr(result, key)
            column.append(_NO_COUNT if value is None else value)
        if self.results is not None:
            self.results.append(result)

    def __len__(self) -> int:
        return len(self._seeds)

    def __getitem__(self, i: int) -> RunFigures:
        seed = self._seeds[i]  # raises IndexError past the end, as a list does
        figures = {k: None if math.isnan(c[i]) else c[i] for k, c in self._figures.items()}
        counts = {k: None if c[i] == _NO_COUNT else c[i] for k, c in self._counts.items()}
        return RunFigures(
            planner=self.planner,
            seed=seed,
            status=self._texts[self._status[i]],  # type: ignore[arg-type]
            feasible=bool(self._feasible[i]),
            optimal_status=self._texts[self._optimal_status[i]],
            **figures,
            **counts,
        )

    def __iter__(self) -> Iterator[RunFigures]:
        return (self[i] for i in range(len(self)))

    def values(self, key: str) -> list[float]:
        """The values of figure ``key`` over the runs that have it."""
        if key in self._counts:
            return [v for v in self._counts[key] if v != _NO_COUNT]
        return [v for v in self._figures[key] if not math.isnan(v)]

    def seeds(self) -> list[int]:
        return self._seeds.tolist()

    def count(self, *, status: str | None = None, feasible: bool | None = None) -> int:
        """How many runs have ``status`` (or are ``feasible``)."""
        if feasible is not None:
            return sum(bool(f) == feasible for f in self._feasible)
        if status not in self._texts:
            return 0
        code = self._texts.index(status)
        return self._status.count(code)

    def median_found(self) -> int | None:
        """The index of the run of median length among those that found a route (the lower
        middle one when their number is even; the first such run on ties)."""
        if "found" not in self._texts:
            return None
        code = self._texts.index("found")
        lengths = self._figures["length_km"]
        found = [i for i, s in enumerate(self._status) if s == code]
        if not found:
            return None
        found.sort(key=lengths.__getitem__)
        return found[(len(found) - 1) // 2]


@dataclass
class PlannerSummary:
    """The runs of one planner and their statistics.

    ``runs`` holds each run's figures (:class:`RunTable`); the whole results only with
    ``keep_results``. ``replan`` plans one run again from its seed: what
    :meth:`representative` does when the results were not kept (`compare` sets it)."""

    planner: str
    runs: RunTable = None  # type: ignore[assignment]
    keep_results: bool = True
    replan: Callable[[int], PlanResult] | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        given = self.runs
        self.runs = RunTable(self.planner, self.keep_results)
        for result in given or ():
            self.runs.append(result)

    def stats(self, key: str) -> dict[str, float] | None:
        """Median, min and max of a result field over the runs that have it."""
        v = self.runs.values(key)
        if not v:
            return None
        return {"median": statistics.median(v), "min": min(v), "max": max(v)}

    def to_dict(self) -> dict[str, Any]:
        keys = [
            "length_km", "optimality_gap", "max_turn_deg", "turn_violations",
            "threat_violations", "min_clearance_km", "exposure", "elapsed_ms", "detection",
            "detection_gap",
        ]  # fmt: skip
        return {
            "planner": self.planner,
            "runs": len(self.runs),
            "found": self.runs.count(status="found"),
            "feasible": self.runs.count(feasible=True),
            **{k: self.stats(k) for k in keys},
            "seeds": self.runs.seeds(),
        }

    def representative(self) -> PlanResult | None:
        """The run of median length among those that found a route: its kept result, or the
        run planned again from its seed (the same route: results are reproducible)."""
        i = self.runs.median_found()
        if i is None:
            return None
        if self.runs.results is not None:
            return self.runs.results[i]
        if self.replan is None:
            raise ValueError(
                f"{self.planner}: the summary keeps no results and cannot plan its runs again "
                "(give keep_results=True or replan=)"
            )
        return self.replan(self.runs[i].seed)


@dataclass
class Comparison:
    scenario: Any
    optimal_length_km: float | None
    summaries: list[PlannerSummary]
    #: ``"found"`` or ``"no_path"`` (the lattice search proved that no route exists).
    optimal_status: str | None = None

    def heading(self) -> str:
        """One line on the lattice optimum: its length, or that no lattice route exists."""
        if self.optimal_length_km is not None:
            return f"{self.scenario.name}: lattice optimum {self.optimal_length_km:.2f} km"
        if self.optimal_status == "no_path":
            return (
                f"{self.scenario.name}: no route: the target cannot be reached "
                "(proven on the lattice)"
            )
        return f"{self.scenario.name}: lattice optimum unknown"

    def any_feasible(self) -> bool:
        """Whether some planner found a feasible route in some run."""
        return any(s.runs.count(feasible=True) for s in self.summaries)

    def _head(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario.name,
            "optimal_length_km": self.optimal_length_km,
            "optimal_status": self.optimal_status,
            "planners": [s.to_dict() for s in self.summaries],
        }

    def to_dict(self) -> dict[str, Any]:
        """The comparison as ``antroute compare --json`` writes it: the statistics of each
        planner and, in ``runs``, the figures of every run (:class:`RunFigures`)."""
        return {**self._head(), "runs": [f.to_dict() for s in self.summaries for f in s.runs]}

    def json_chunks(self) -> Iterator[str]:
        """:meth:`to_dict` as JSON text, piece by piece (one run a line), so that the text of
        a million runs is written without their objects all in memory at once."""
        text = json.dumps({**self._head(), "runs": []}, indent=2)
        before, _, after = text.rpartition("[]")
        yield before + "["
        sep = "\n    "
        for s in self.summaries:
            for f in s.runs:
                yield sep + json.dumps(f.to_dict())
                sep = ",\n    "
        yield ("\n  ]" if sep != "\n    " else "]") + after + "\n"


#: Most runs one comparison may ask for (planners x seeds), as for sweeps.
MAX_RUNS = 1_000_000


class PlannedRun(NamedTuple):
    """One run a comparison asks for: the planner, its seed and its parameters."""

    planner: str
    seed: int
    parameters: dict[str, Any]


#: How a comparison plans its runs: given the scenario, its runs in order and their number, the
#: result of each run in the same order (:func:`plan_in_turn`, or a server's run registry).
Runner = Callable[[Any, Iterator[PlannedRun], int], Iterable[PlanResult]]


def plan_in_turn(scenario: Any, runs: Iterator[PlannedRun], total: int) -> Iterator[PlanResult]:
    """Plan the runs one after another in this process, each certified (the default runner of
    :func:`compare`): each result is made only when the comparison asks for it."""
    for r in runs:
        yield plan(scenario, r.planner, seed=r.seed, certify=True, **r.parameters)


def compare(
    scenario: Any,
    planners: list[str],
    seeds: int = 10,
    parameters: dict[str, dict[str, Any]] | None = None,
    *,
    check: Callable[[str, dict[str, Any]], None] | None = None,
    runner: Runner = plan_in_turn,
    keep_results: bool = False,
) -> Comparison:
    """Run each planner on ``scenario`` (stochastic ones with seeds 0 .. seeds-1).

    Every planner name and its parameters are checked before the first run starts, and then
    given to ``check`` (a caller's own limits: it raises to refuse them). ``runner`` plans the
    runs (:func:`plan_in_turn`; ``antroute serve`` runs them at once on its threads). Only each
    run's figures are kept (:data:`RUN_BYTES` a run, :class:`RunTable`), and a planner's
    representative route is planned again from its seed when asked for; with
    ``keep_results`` the whole results are kept instead.

    Examples
    --------
    >>> c = compare("paper-two-adjusted", ["optimal", "astar"], seeds=1)
    >>> [s.runs[0].feasible for s in c.summaries]
    [True, False]
    """
    from antroute.api import resolve_parameters
    from antroute.errors import LimitError, ParameterError

    scenario = load_scenario(scenario)
    if scenario.member_names:
        raise ParameterError(
            f"parameter `scenario`: {scenario.name} is a fleet ([[member]]); compare plans one "
            "UAV: plan the fleet with each planner (antroute plan --planner cbs, prioritised)"
        )
    parameters = parameters or {}
    if not planners:
        raise ParameterError("parameter `planners`: give at least one planner, e.g. aco,optimal")
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ParameterError(
            f"parameter `seeds`: must be a whole number of at least 1, got {seeds!r}"
        )
    total = sum(seeds if name in STOCHASTIC else 1 for name in planners)
    if total > MAX_RUNS:
        raise LimitError(
            f"parameter `seeds`: {total:,} runs requested; at most {MAX_RUNS:,} are supported "
            "(use antroute sweep for long experiments: it resumes)"
        )
    for name in planners:
        resolved = resolve_parameters(name, **parameters.get(name, {}))
        if check is not None:
            check(name, resolved)
    summaries = []
    for name in planners:
        run = partial(plan, scenario, name, certify=True, **parameters.get(name, {}))
        summaries.append(
            PlannerSummary(
                name, keep_results=keep_results, replan=lambda seed, run=run: run(seed=seed)
            )
        )
    # each summary once per run it asks for, in the order of the runs
    owners = [(s, seeds if s.planner in STOCHASTIC else 1) for s in summaries]
    runs = (
        PlannedRun(s.planner, seed, parameters.get(s.planner, {}))
        for s, count in owners
        for seed in range(count)
    )
    optimum = None
    status = None
    # each run's figures are kept, its result let go: memory grows RUN_BYTES a run
    results = iter(runner(scenario, runs, total))
    for s, count in owners:
        for _ in range(count):
            r = next(results)
            optimum = r.optimal_length_km
            status = r.optimal_status or ("found" if optimum is not None else "no_path")
            s.runs.append(r)
    return Comparison(scenario, optimum, summaries, status)


#: The columns of the comparison table, with the priority of each (0 kept longest) when the
#: table does not fit.
TABLE_COLUMNS = [
    ("planner", 0), ("runs", 3), ("found", 0), ("feasible", 0), ("length km", 0), ("gap %", 1),
    ("max turn deg", 2), ("turn viol.", 2), ("threat viol.", 1), ("clearance km", 3),
    ("exposure", 4), ("time ms", 3),
]  # fmt: skip


#: The columns in risk mode (``[threat] mode = "risk"``): the detection probability and the risk
#: gap to the exact front's budget point (``detection_gap``) in place of the radar violations,
#: which risk mode does not count.
RISK_COLUMNS = [
    ("planner", 0), ("runs", 3), ("found", 0), ("feasible", 0), ("length km", 0), ("gap %", 2),
    ("detection", 0), ("risk gap", 1), ("max turn deg", 2), ("turn viol.", 2),
    ("clearance km", 3), ("exposure", 4), ("time ms", 3),
]  # fmt: skip


def risk_mode(comparison: Comparison) -> bool:
    """Whether the comparison's scenario is in risk mode."""
    return comparison.scenario.to_dict().get("threat", {}).get("mode") == "risk"


def time_format(stats: dict[str, float] | None) -> str:
    """The format of a time in ms: two significant digits of the least (0.071, 2.9), at least one
    decimal (25.1), at most four; a planner that takes microseconds does not read ``0.0``."""
    least = min((v for v in (stats or {}).values() if v > 0), default=None)
    if least is None:
        return ".1f"
    return f".{min(4, max(1, 1 - math.floor(math.log10(least))))}f"


def table_rows(comparison: Comparison) -> tuple[list[str], list[list[str]]]:
    """The comparison table's column names and its rows of text, one per planner: median and
    range of each figure; planners with no route show ``no_path``. ``antroute compare`` prints
    them and the page of ``antroute serve`` shows them."""

    def cell(stats: dict[str, float] | None, fmt: str, scale: float = 1.0) -> str:
        if stats is None:
            return "-"
        med, lo, hi = (stats[k] * scale for k in ("median", "min", "max"))
        if lo == hi:
            return format(med, fmt)
        return f"{format(med, fmt)} [{format(lo, fmt)}, {format(hi, fmt)}]"

    risk = risk_mode(comparison)
    rows = []
    for s in comparison.summaries:
        d = s.to_dict()
        found = d["found"]
        threat = (
            [cell(d["detection"], ".4f"), cell(d["detection_gap"], ".4f")]
            if risk
            else [cell(d["threat_violations"], ".0f") if found else "-"]
        )
        rows.append(
            [
                s.planner,
                str(d["runs"]),
                "no_path" if found == 0 else f"{found}/{d['runs']}",
                f"{d['feasible']}/{d['runs']}",
                cell(d["length_km"], ".2f"),
                cell(d["optimality_gap"], ".2f", 100.0),
                *(threat if risk else []),
                cell(d["max_turn_deg"], ".1f"),
                cell(d["turn_violations"], ".0f") if found else "-",
                *([] if risk else threat),
                cell(d["min_clearance_km"], ".2f"),
                cell(d["exposure"], ".2f"),
                cell(d["elapsed_ms"], time_format(d["elapsed_ms"])),
            ]
        )
    return [name for name, _ in (RISK_COLUMNS if risk else TABLE_COLUMNS)], rows


def format_table(comparison: Comparison, width: int = 220) -> Any:
    """A rich table of :func:`table_rows`, at most ``width`` characters wide (the least
    important columns left out until it fits)."""
    from antroute.experiments.tables import Column, fit_table

    columns = [
        Column(name, priority, "left" if name == "planner" else "right")
        for name, priority in (RISK_COLUMNS if risk_mode(comparison) else TABLE_COLUMNS)
    ]
    _, rows = table_rows(comparison)
    return fit_table(None, columns, rows, width)
