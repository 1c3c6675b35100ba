"""Compare planners on one scenario (``antroute compare``): every planner runs on the same world
model, stochastic ones over several seeds, and each is measured by the same checker and set
against the proven lattice optimum."""

from __future__ import annotations

import math
import os
import statistics
from dataclasses import dataclass, field
from typing import Any

from antroute import _core
from antroute.api import PlanResult, load_scenario, plan
from antroute.plot import draw_map, finish_figure, new_figure

#: Planners whose result depends on the seed, as the core's registry says.
STOCHASTIC = {name for name, _, seeded, _ in _core.PLANNER_INFO if seeded}


@dataclass
class PlannerSummary:
    """The runs of one planner and their statistics."""

    planner: str
    runs: list[PlanResult] = field(default_factory=list)

    def _values(self, key: str) -> list[float]:
        return [getattr(r, key) for r in self.runs if getattr(r, key) is not None]

    def stats(self, key: str) -> dict[str, float] | None:
        """Median, min and max of a result field over the runs that have it."""
        v = self._values(key)
        if not v:
            return None
        return {"median": statistics.median(v), "min": min(v), "max": max(v)}

    def to_dict(self) -> dict[str, Any]:
        keys = [
            "length_km", "optimality_gap", "max_turn_deg", "turn_violations",
            "threat_violations", "min_clearance_km", "exposure", "elapsed_ms",
        ]  # fmt: skip
        return {
            "planner": self.planner,
            "runs": len(self.runs),
            "found": sum(r.status == "found" for r in self.runs),
            "feasible": sum(bool(r.feasible) for r in self.runs),
            **{k: self.stats(k) for k in keys},
            "seeds": [r.seed for r in self.runs],
        }

    def representative(self) -> PlanResult | None:
        """The run of median length among those that found a route."""
        found = sorted((r for r in self.runs if r.status == "found"), key=lambda r: r.length_km)
        return found[(len(found) - 1) // 2] if found else None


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
        return any(bool(r.feasible) for s in self.summaries for r in s.runs)

    def to_dict(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario.name,
            "optimal_length_km": self.optimal_length_km,
            "optimal_status": self.optimal_status,
            "planners": [s.to_dict() for s in self.summaries],
            "runs": [r.to_dict() for s in self.summaries for r in s.runs],
        }


#: Most runs one comparison may ask for (planners x seeds), as for sweeps.
MAX_RUNS = 1_000_000


def compare(
    scenario: Any,
    planners: list[str],
    seeds: int = 10,
    parameters: dict[str, dict[str, Any]] | None = None,
) -> Comparison:
    """Run each planner on ``scenario`` (stochastic ones with seeds 0 .. seeds-1).

    Every planner name and its parameters are checked before the first run starts.

    Examples
    --------
    >>> c = compare("paper-two-adjusted", ["optimal", "astar"], seeds=1)
    >>> [s.runs[0].feasible for s in c.summaries]
    [True, False]
    """
    from antroute import LimitError, ParameterError
    from antroute.api import resolve_parameters

    scenario = load_scenario(scenario)
    parameters = parameters or {}
    if not planners:
        raise ParameterError("--planners: give at least one planner, e.g. aco,optimal")
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 1:
        raise ParameterError(f"--seeds: must be a whole number of at least 1, got {seeds!r}")
    total = sum(seeds if name in STOCHASTIC else 1 for name in planners)
    if total > MAX_RUNS:
        raise LimitError(
            f"--seeds: {total:,} runs requested; at most {MAX_RUNS:,} are supported "
            "(use antroute sweep for long experiments: it resumes)"
        )
    for name in planners:
        resolve_parameters(name, **parameters.get(name, {}))
    summaries = []
    optimum = None
    status = None
    for name in planners:
        summary = PlannerSummary(name)
        for seed in range(seeds if name in STOCHASTIC else 1):
            r = plan(scenario, name, seed=seed, certify=True, **parameters.get(name, {}))
            optimum = r.optimal_length_km
            status = r.optimal_status or ("found" if optimum is not None else "no_path")
            summary.runs.append(r)
        summaries.append(summary)
    return Comparison(scenario, optimum, summaries, status)


#: The columns of the comparison table, with the priority of each (0 kept longest) when the
#: table does not fit.
TABLE_COLUMNS = [
    ("planner", 0), ("runs", 3), ("found", 0), ("feasible", 0), ("length km", 0), ("gap %", 1),
    ("max turn deg", 2), ("turn viol.", 2), ("threat viol.", 1), ("clearance km", 3),
    ("exposure", 4), ("time ms", 3),
]  # fmt: skip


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

    rows = []
    for s in comparison.summaries:
        d = s.to_dict()
        found = d["found"]
        rows.append(
            [
                s.planner,
                str(d["runs"]),
                "no_path" if found == 0 else f"{found}/{d['runs']}",
                f"{d['feasible']}/{d['runs']}",
                cell(d["length_km"], ".2f"),
                cell(d["optimality_gap"], ".2f", 100.0),
                cell(d["max_turn_deg"], ".1f"),
                cell(d["turn_violations"], ".0f") if found else "-",
                cell(d["threat_violations"], ".0f") if found else "-",
                cell(d["min_clearance_km"], ".2f"),
                cell(d["exposure"], ".2f"),
                cell(d["elapsed_ms"], time_format(d["elapsed_ms"])),
            ]
        )
    return [name for name, _ in TABLE_COLUMNS], rows


def format_table(comparison: Comparison, width: int = 220) -> Any:
    """A rich table of :func:`table_rows`, at most ``width`` characters wide (the least
    important columns left out until it fits)."""
    from antroute.tables import Column, fit_table

    columns = [
        Column(name, priority, "left" if name == "planner" else "right")
        for name, priority in TABLE_COLUMNS
    ]
    _, rows = table_rows(comparison)
    return fit_table(None, columns, rows, width)


def plot_comparison(comparison: Comparison, path: str | os.PathLike[str] | None = None) -> Any:
    """Draw every planner's median-length route over the threat map, as the paper's Figures 14
    and 15 do; save to ``path`` if given. Returns the figure."""
    import json

    from matplotlib import colormaps

    scenario = json.loads(comparison.scenario.to_json())
    fig, ax = new_figure(path, (8, 7))
    draw_map(ax, scenario)
    colours = colormaps["tab10"]
    for i, s in enumerate(comparison.summaries):
        r = s.representative()
        if r is None:
            continue
        xs = [w[0] for w in r.waypoints_km]
        ys = [w[1] for w in r.waypoints_km]
        style = "-" if r.feasible else "--"
        label = f"{s.planner}: {r.length_km:.1f} km" + ("" if r.feasible else " (breaks a limit)")
        ax.plot(xs, ys, style, color=colours(i % 10), linewidth=1.8, label=label, zorder=4)
    ax.set_title(f"{comparison.scenario.name}: planners compared (median-length run each)")
    return finish_figure(fig, ax, path)
