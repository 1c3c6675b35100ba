"""`antroute reproduce`: every experiment of the paper rerun through the sweep machinery, with
statistics over seeds, written as a Markdown report that sets the paper's figures beside
antroute's and says in words whether they agree.

The paper's own runs are single NetLogo simulations; antroute's are the mean, standard deviation
and 95 % confidence interval over seeds (see :mod:`antroute.experiments.stats`). Numbers are
reported as measured, never adjusted.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from antroute import api
from antroute.errors import ParameterError
from antroute.experiments import sweep
from antroute.experiments.reproduce_paper import SECTIONS, TABLE7, WALKS
from antroute.experiments.reproduce_report import (
    FLAT_PRESETS,
    POP_UP_AT,
    THREAT_PRESETS,
    Report,
    group_by,
)
from antroute.experiments.stats import MIN_RUNS_FOR_INTERVAL

#: The parameters of the paper's sections 4.1 to 4.3 (alpha, beta, rho).
PAPER_41 = {"variant": "paper", "alpha": 4, "beta": 1, "rho": 0.3}


def _spec(scenario: Any, params: dict, seed: int, experiment: str, **kw: Any) -> sweep.RunSpec:
    return sweep.RunSpec(
        scenario.to_toml(), scenario.name, kw.pop("planner", "aco"), params, seed, experiment, **kw
    )


def fine_grid(scenario: Any, factor: int = 2) -> Any:
    """The same scenario on a grid ``factor`` times as fine (section 4.5): ``factor`` x the cells
    of 1 / ``factor`` the size, every cell coordinate multiplied by ``factor``.

    The scenario's own data are scaled, so nothing is lost: start, target, the map's cells and
    origin, radar centres and radii and no-fly vertices change (in cell units; in km they stay),
    and everything else (threat model, start heading rules, UAV, ``geo_origin``, altitudes) is
    kept. Every cell centre of the coarse grid is a cell centre of the fine one.
    """
    if isinstance(factor, bool) or not isinstance(factor, int) or factor < 1:
        raise ParameterError(f"fine_grid: factor must be a whole number >= 1, got {factor!r}")
    d = scenario.to_dict()
    m = d["map"]
    cols, rows = m["cells"]
    origin = m.get("origin") or [-(cols // 2), -(rows // 2)]
    d["name"] = f"{d['name']}-fine"
    if d.get("description"):
        d["description"] += f" (on a grid {factor} times as fine)"
    d["start"] = [factor * c for c in d["start"]]
    d["target"] = [factor * c for c in d["target"]]
    m["cells"] = [factor * cols, factor * rows]
    m["origin"] = [factor * c for c in origin]
    m["cell_km"] = m["cell_km"] / factor
    for radar in d.get("radar", []):
        radar["center"] = [factor * c for c in radar["center"]]
        radar["radius"] = factor * radar["radius"]
    for zone in d.get("no_fly", []):
        zone["polygon"] = [[factor * x, factor * y] for x, y in zone["polygon"]]
    return api.Scenario.from_json(json.dumps(d), d["name"])


def _experiments(seeds: int, quick: bool) -> dict[str, list[sweep.RunSpec]]:
    load = api.load_scenario
    free = load("paper-threat-free")
    ex: dict[str, list[sweep.RunSpec]] = {}
    budget = {"ants": 50, "iterations": 200}
    ex["threat-free"] = [
        _spec(free, {**PAPER_41, **budget}, s, "threat-free") for s in range(seeds)
    ] + [_spec(free, budget, s, "threat-free") for s in range(seeds)]
    ex["first-iterations"] = [
        _spec(free, {**PAPER_41, **w, "alpha": a, "ants": 50, "iterations": 6}, s,
              "first-iterations", keep_iterations=True)
        for w in WALKS.values() for a in (4, 0) for s in range(seeds)
    ]  # fmt: skip
    ex["table1"] = [
        _spec(free, {**PAPER_41, **w, "ants": n, "iterations": it}, s, "table1")
        for w in WALKS.values() for n in (50, 100, 25) for it in (200, 100, 50)
        for s in range(seeds)
    ]  # fmt: skip
    ex["scenarios"] = [
        _spec(load(name), {**v, "ants": 52, "iterations": 80}, s, "scenarios")
        for name, _ in THREAT_PRESETS for v in (PAPER_41, {}) for s in range(seeds)
    ]  # fmt: skip
    three = load("paper-three-threats")
    rows = sorted({(a, b, g, r) for a, b, g, r, _, _ in TABLE7})
    ex["table7"] = [
        _spec(three, {"variant": "paper", "radar": "weigh", "alpha": a, "beta": b, "gamma": g,
                      "rho": r, "ants": 52, "iterations": 80, **w}, s, "table7")
        for w in WALKS.values() for a, b, g, r in rows for s in range(seeds)
    ]  # fmt: skip
    ex["table8"] = [
        _spec(free, {**PAPER_41, **budget, **w, "heuristic": h}, s, "table8",
              keep_iterations=True)
        for w in WALKS.values() for h in ("original", "improved") for s in range(seeds)
    ]  # fmt: skip
    ex["fine-grid"] = [
        _spec(sc, budget, s, "fine-grid")
        for name in ("paper-three-threats", "paper-four-threats")
        for sc in (load(name), fine_grid(load(name)))
        for s in range(seeds)
    ]
    four = load("paper-four-threats")
    rrt_seeds = range(min(seeds, 3) if quick else seeds)
    ex["baselines"] = (
        [_spec(four, {}, s, "baselines") for s in range(seeds)]
        + [_spec(four, {**PAPER_41, "ants": 52, "iterations": 80}, s, "baselines")
           for s in range(seeds)]
        + [_spec(four, {}, 0, "baselines", planner=p)
           for p in ("optimal", "astar", "theta-star", "hybrid-astar")]
        + [_spec(four, {}, s, "baselines", planner=p) for p in ("rrt", "rrt-star")
           for s in rrt_seeds]
    )  # fmt: skip
    ex["replanning"] = [
        sweep.RunSpec(load(name).to_toml(), name, planner, {}, s, "replanning", pop_up_at=at)
        for name in FLAT_PRESETS for at in POP_UP_AT
        for planner, runs in (("aco", seeds), ("optimal", 1)) for s in range(runs)
    ]  # fmt: skip
    ex["stability"] = [
        _spec(free, {**PAPER_41, "ants": 50, "iterations": it}, s, "stability")
        for it in (50, 100) for s in range(seeds)
    ]  # fmt: skip
    return ex


def _sections(report: Report, rows: list[dict], seeds: int, quick: bool = False) -> None:
    """The report's body, section by section: 1 to 9 the paper's tables and figures
    (:data:`antroute.experiments.reproduce_paper.SECTIONS`), then the replanning (10), the terrain
    (11), the flight dynamics (12) and the exact fronts of length against detection (13)."""
    by_exp = group_by(rows, lambda r: r["experiment"])
    for experiment, section in SECTIONS:
        section(report, by_exp[experiment])
    from antroute.experiments.reproduce_dynamics import dynamics_section
    from antroute.experiments.reproduce_flight import replanning_section
    from antroute.experiments.reproduce_front import front_section
    from antroute.experiments.reproduce_terrain import terrain_section

    replanning_section(report, by_exp["replanning"])
    terrain_section(report, seeds)
    dynamics_section(report, quick)
    front_section(report)


def reproduce(
    out: str | os.PathLike[str] = "reproduction",
    *,
    seeds: int | None = None,
    quick: bool = False,
    scheduler: str | None = None,
    workers: int | None = None,
) -> Path:
    """Rerun the paper's experiments into ``out/results.sqlite`` and write ``out/report.md``.

    Returns the report's path. Runs already in the database are not run again.
    """
    seeds = seeds or (3 if quick else 20)
    if seeds < 2:
        raise ParameterError(f"parameter `seeds`: at least 2 are needed for a spread, got {seeds}")
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    db = out_dir / "results.sqlite"
    experiments = _experiments(seeds, quick)
    specs = [s for group in experiments.values() for s in group]
    try:
        counts = sweep.run_all(specs, db, scheduler=scheduler, workers=workers)
        keys = {s.key for s in specs}
        rows = [r for r in sweep.load_rows(db) if r["key"] in keys]
    except sweep.DatabaseError as e:
        # the database is `out`'s results.sqlite: the parameter to change is `out`
        raise sweep.DatabaseError(
            str(e).replace("parameter `db_path`", "parameter `out`")
        ) from None
    report = Report(out_dir)
    from antroute.version import __version__

    report.add(
        "# antroute reproduction of the paper's experiments",
        "",
        f"antroute {__version__}; {seeds} seeds per stochastic figure "
        f"({'quick' if quick else 'full'} run); {len(rows)} runs in `results.sqlite` "
        f"({counts['ran']} run now, {counts['skipped']} reused). Figures are mean ± standard "
        "deviation [95 % confidence interval of the mean, Student's t], n = the number of runs, "
        f"over seeds. With fewer than {MIN_RUNS_FOR_INTERVAL} runs no interval is given (with "
        "n = 2 the t quantile is 12.7: the interval says nothing). Lengths, steps, counts and "
        "the colony's gaps cannot be negative, so their intervals are clipped at 0 (the true "
        "mean lies above 0 anyway, so the coverage stays 95 %). Gaps are to the proven "
        "16-heading lattice optimum (`optimal`). The paper's numbers are single NetLogo runs.",
        "",
    )
    _sections(report, rows, seeds, quick)
    path = out_dir / "report.md"
    from antroute.io import atomic

    atomic.write_text(path, "\n".join(report.lines) + "\n")
    return path
