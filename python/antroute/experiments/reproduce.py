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
import statistics
from pathlib import Path
from typing import Any

from antroute import api
from antroute.errors import ParameterError
from antroute.experiments import sweep
from antroute.experiments.reproduce_report import (
    FLAT_PRESETS,
    POP_UP_AT,
    THREAT_PRESETS,
    Report,
    arrived_share,
    draw_bars,
    gap_stats,
    group_by,
    hausdorff,
    holds_on,
    is_straight,
    median_gap,
    nonneg,
    per_iteration,
    routes_figure,
    table7_verdict,
    variant_label,
    walk_of,
)
from antroute.experiments.stats import MIN_RUNS_FOR_INTERVAL, fmt

#: The parameters of the paper's sections 4.1 to 4.3 (alpha, beta, rho).
PAPER_41 = {"variant": "paper", "alpha": 4, "beta": 1, "rho": 0.3}
#: Table 7's rows: (alpha, beta, gamma, rho, the paper's total steps, the paper's verdict).
TABLE7 = [
    (2, 0.5, 5, 0.2, 525135, "Excellent"),
    (4, 0.5, 5, 0.2, 298642, "Break constraints"),
    (1, 0.5, 5, 0.2, 1064116, "No optimal solution"),
    (2, 0.5, 5, 0.2, 525135, "Excellent"),
    (2, 1, 5, 0.2, 468228, "Good"),
    (2, 0.25, 5, 0.2, 497952, "Good"),
    (2, 0.5, 5, 0.2, 525135, "Excellent"),
    (2, 0.5, 10, 0.2, 875172, "Bad"),
    (2, 0.5, 2.5, 0.2, 434537, "Bad"),
    (2, 0.5, 5, 0.2, 525135, "Excellent"),
    (2, 0.5, 5, 0.1, 484755, "Excellent"),
    (2, 0.5, 5, 0.4, 490007, "Common"),
]
#: The two walks of sections 2, 3, 5 and 6, as the parameters that choose them (tabu is the
#: default, so its runs keep the keys of the runs made before the wander walk existed).
WALKS = {"tabu": {}, "wander": {"walk": "wander"}}
WALK_NAMES = {
    "tabu": "tabu (ours: never revisit, die in dead ends)",
    "wander": "wander (the paper's NetLogo turtles)",
}
WALKS_NOTE = (
    "Both walks side by side: **tabu**, antroute's ants, which never revisit a cell and stop in "
    "dead ends, and **wander**, the paper's NetLogo turtles, which may revisit cells and walk "
    "until they reach the target or their step limit (64 x (columns + rows) = 4096 moves here), "
    "turning on the spot where no move within the turn limit is allowed."
)
QUALITY = (
    "A configuration is **good** when its route is feasible for every seed and its median gap "
    "to the proven lattice optimum is at most 2 %, **bad** otherwise."
)
VERDICTS = (
    "Verdicts, from the runs of a row: **Break constraints** if at least a quarter of the "
    "routes enter a radar area; **No optimal solution** if at least a quarter of the runs find no "
    "route; otherwise **Excellent** if every route is feasible and the median gap is at most 2 %, "
    "**Good** if at least 90 % are feasible and the median gap is at most 5 %, **Common** if at "
    "least 75 % are feasible and the median gap is at most 10 %, **Bad** otherwise."
)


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


def fewer_or_more(saving: float) -> str:
    """A relative saving (1 - new / old) in words: ``0.56`` -> ``"56 % fewer"``, ``-0.04`` ->
    ``"4 % more"``, and ``"as many"`` when it rounds to 0 %.

    Examples
    --------
    >>> fewer_or_more(0.56), fewer_or_more(-0.04), fewer_or_more(0.004)
    ('56 % fewer', '4 % more', 'as many')
    """
    percent = round(100 * saving)
    if percent == 0:
        return "as many"
    return f"{abs(percent)} % {'fewer' if percent > 0 else 'more'}"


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
    by_exp = group_by(rows, lambda r: r["experiment"])

    # 1 ------------------------------------------------------------------------------------
    rs = by_exp["threat-free"]
    report.add("## 1. Section 4.1 / Figure 2: the threat-free route", "")
    report.add("**Paper:** with alpha 4, beta 1, rho 0.3 and 200 iterations the optimal route is "
               "the straight line between start and target.", "")  # fmt: skip
    groups = group_by(rs, lambda r: variant_label(r["parameters"]))
    table = []
    for label, g in groups.items():
        straight = sum(is_straight(r) for r in g)
        table.append([label, f"{straight}/{len(g)}", fmt(nonneg(r["length_km"] for r in g)),
                      fmt(gap_stats(g), 2, 100.0)])  # fmt: skip
    report.table(["variant", "straight line", "length km", "gap to optimum %"], table)
    paper_straight = sum(is_straight(r) for r in groups["paper variant"])
    report.add(
        "**Verdict:** "
        + ("agrees" if paper_straight == len(groups["paper variant"]) else "disagrees")
        + f" for the paper's algorithm ({paper_straight} of {len(groups['paper variant'])} seeds "
        "give the straight line). On the 16-heading lattice the straight diagonal is only about "
        "1 % shorter than routes with a (2, 1) + (1, 2) detour, and every arriving ant deposits "
        "nearly the same Q / L, so the paper's colony locks onto an early near-straight route. "
        f"antroute's default gives the straight line in "
        f"{sum(is_straight(r) for r in groups['antroute default (mmas)'])} of "
        f"{len(groups['antroute default (mmas)'])} seeds.",
        "",
    )
    report.figure("fig-threat-free.png", lambda ax: routes_figure(
        ax, api.load_scenario("paper-threat-free"), groups, "threat-free: every seed"))  # fmt: skip

    # 2 ------------------------------------------------------------------------------------
    rs = by_exp["first-iterations"]
    report.add("## 2. Figure 3: the first six iterations, without and with pheromone", "")
    report.add("**Paper:** in the first round, without pheromone information, the ants take 5.7 "
               "times as long to reach the target as in later rounds with it.", "")  # fmt: skip
    report.add(WALKS_NOTE, "")
    table, curves, ratio, held = [], {}, {}, {}
    for walk in WALKS:
        by_alpha = group_by(
            [r for r in rs if walk_of(r) == walk], lambda r: r["parameters"]["alpha"]
        )
        for alpha, g in sorted(by_alpha.items(), reverse=True):
            per = [[it["steps"] for it in r["result"]["per_iteration"]] for r in g]
            arrived = [[it["arrived"] for it in r["result"]["per_iteration"]] for r in g]
            ratios = nonneg(p[0] / statistics.fmean(p[1:]) for p in per)
            name = f"{walk}, " + ("with pheromone (alpha 4)" if alpha else
                                  "pheromone ignored (alpha 0)")  # fmt: skip
            curves[name] = (per, arrived)
            if alpha:
                ratio[walk] = ratios
                # the claim: the first round takes markedly longer (the paper: 5.7 times) than
                # the later ones, with pheromone: the whole 95 % interval of the ratio above 2
                held[walk] = ratios["ci_low"] is not None and ratios["ci_low"] > 2.0
            table.append([name, fmt(nonneg(p[0] for p in per), 0),
                          fmt(nonneg(statistics.fmean(p[1:]) for p in per), 0),
                          fmt(ratios),
                          fmt(nonneg(a[0] for a in arrived), 1),
                          fmt(nonneg(statistics.fmean(a[1:]) for a in arrived), 1)])  # fmt: skip
    report.table(["run", "steps, iteration 1", "steps, iterations 2-6", "ratio 1 : later",
                  "ants arrived, it. 1", "ants arrived, it. 2-6"], table)  # fmt: skip
    report.add(
        f"**Verdict:** {holds_on(held['tabu'], held['wander'])} (the claim counts as holding "
        "when the whole 95 % interval of the ratio lies above 2). With pheromone the first "
        f"iteration takes {ratio['wander']['mean']:.1f} times the steps of the next five on the "
        f"paper's model (wander) and {ratio['tabu']['mean']:.1f} times on ours (tabu); paper: "
        "5.7. A tabu ant that is lost dies in a dead end after a few moves, so it costs little "
        "and pheromone has little to save; a wander ant keeps walking until it finds the target, "
        "which is what pheromone shortens. The paper times the iteration until all ants arrive "
        "(the longest walk); the table counts every ant's moves.",
        "",
    )

    def draw_curves(ax: Any) -> None:
        for name, (per, _) in curves.items():
            xs, mean, sd = per_iteration(per)
            ax.errorbar(xs, mean, yerr=sd, marker="o", capsize=3, label=name)
        ax.set_xlabel("iteration")
        ax.set_ylabel("ant steps (mean ± sd over seeds)")
        ax.legend()

    report.figure("fig-first-iterations.png", draw_curves, size=(8, 5.5))

    # 3 ------------------------------------------------------------------------------------
    rs = by_exp["table1"]
    report.add("## 3. Table 1 / Figure 4: ants and iterations", "")
    report.add(
        "**Paper:** 50/100/25 ants x 200 iterations good; x 100 good except 100 ants; "
        "x 50 all bad. Pheromone strength grows with the number of ants.",
        "",
        QUALITY,
        "",
    )
    paper_t1 = {(50, 200): "Good", (100, 200): "Good", (25, 200): "Good", (50, 100): "Good",
                (100, 100): "Bad", (25, 100): "Good", (50, 50): "Bad", (100, 50): "Bad",
                (25, 50): "Bad"}  # fmt: skip
    report.add(WALKS_NOTE, "")
    table, agree = [], dict.fromkeys(WALKS, 0)
    groups = group_by(
        rs, lambda r: (walk_of(r), r["parameters"]["ants"], r["parameters"]["iterations"])
    )
    for i, ((ants, its), paper) in enumerate(paper_t1.items(), 1):
        row = [i, ants, its]
        verdicts = []
        for walk in WALKS:
            g = groups[(walk, ants, its)]
            good = all(r["feasible"] for r in g) and median_gap(g) <= 0.02
            ours = "Good" if good else "Bad"
            agree[walk] += ours == paper
            verdicts.append(ours)
            row += [fmt(nonneg(r["result"]["pheromone_max"] for r in g)),
                    fmt(gap_stats(g), 2, 100.0)]  # fmt: skip
        table.append([*row, paper, *verdicts])
    report.table(["group", "ants", "iterations", "max pheromone, tabu", "gap %, tabu",
                  "max pheromone, wander", "gap %, wander", "paper", "tabu", "wander"],
                 table)  # fmt: skip
    report.figure("fig-table1.png", lambda ax: draw_bars(
        ax, [f"{w}: {a} ants x {i}" for w in WALKS for a, i in paper_t1],
        [[100 * (r["optimality_gap"] or 0) for r in groups[(w, *k)]] for w in WALKS
         for k in paper_t1],
        "gap to the lattice optimum, % (mean, 95 % CI, runs)"), size=(9, 5.5))  # fmt: skip
    grows = {
        walk: [statistics.fmean(r["result"]["pheromone_max"] for r in groups[(walk, n, 200)])
               for n in (25, 50, 100)]
        for walk in WALKS
    }  # fmt: skip
    strength = {w: v[0] < v[1] < v[2] for w, v in grows.items()}
    report.add(
        f"**Verdict:** the good/bad verdicts agree in {agree['tabu']} of 9 groups on ours (tabu) "
        f"and {agree['wander']} of 9 on the paper's model (wander), so the paper's verdicts: "
        f"{holds_on(agree['tabu'] >= 8, agree['wander'] >= 8)} (counted as holding with at most "
        "one group different). That pheromone strength grows with the number of ants "
        f"{holds_on(strength['tabu'], strength['wander'])} (every arriving ant deposits; mean "
        "maximum pheromone at 25 / 50 / 100 ants x 200 iterations: tabu "
        + " / ".join(f"{v:.2f}" for v in grows["tabu"])
        + ", wander "
        + " / ".join(f"{v:.2f}" for v in grows["wander"])
        + "). Where routes are 'bad', the paper's algorithm has stagnated on a near-straight "
        "detour; the threshold of 2 % is strict on purpose.",
        "",
    )

    # 4 ------------------------------------------------------------------------------------
    rs = by_exp["scenarios"]
    report.add("## 4. Tables 2 to 6 / Figures 5 to 9: the threat scenarios", "")
    report.add("**Paper:** 52 ants, 80 iterations, alpha 4, beta 1, rho 0.3: the route meets the "
               "threat constraints and is the shortest.", "")  # fmt: skip
    table = []
    for name, where in THREAT_PRESETS:
        g = [r for r in rs if r["scenario"] == name]
        for label, gg in group_by(g, lambda r: variant_label(r["parameters"])).items():
            table.append([f"{where} ({name})", label, f"{sum(r['feasible'] for r in gg)}/{len(gg)}",
                          fmt(nonneg(r["length_km"] for r in gg)),
                          fmt(gap_stats(gg), 2, 100.0),
                          sum(r["threat_violations"] or 0 for r in gg)])  # fmt: skip
    report.table(["scenario", "variant", "feasible", "length km", "gap %", "radar violations"],
                 table)  # fmt: skip
    paper_rows = [r for r in rs if r["parameters"].get("variant") == "paper"]
    report.add(
        "**Verdict:** the constraint part agrees (radar areas are forbidden moves, so every route "
        f"keeps out: {sum(r['feasible'] for r in paper_rows)}/{len(paper_rows)} feasible). The "
        "'shortest' part does not for the paper's algorithm: its median gap to the proven optimum "
        f"is {100 * median_gap(paper_rows):.1f} %. antroute's default reaches the optimum.",
        "",
    )
    for name, where in THREAT_PRESETS:
        g = group_by(
            [r for r in rs if r["scenario"] == name], lambda r: variant_label(r["parameters"])
        )
        report.figure(f"fig-{name}.png", lambda ax, name=name, g=g, where=where: routes_figure(
            ax, api.load_scenario(name), g, f"{where}: {name}"))  # fmt: skip

    # 5 ------------------------------------------------------------------------------------
    rs = by_exp["table7"]
    report.add("## 5. Table 7 / Figure 10: parameter study on the three-threat scenario", "")
    report.add("52 ants, 80 iterations, the paper's algorithm with radars weighed by the threat "
               "factor (not forbidden), as in the paper, so that constraints can break.", "",
               VERDICTS, "")  # fmt: skip
    report.add(WALKS_NOTE, "")
    keys = ("alpha", "beta", "gamma", "rho")
    groups = group_by(rs, lambda r: (walk_of(r), *(r["parameters"][k] for k in keys)))
    table, agree = [], dict.fromkeys(WALKS, 0)
    for i, (a, b, g_, rho, steps, paper) in enumerate(TABLE7, 1):
        row, verdicts = [(i + 2) // 3, a, b, g_, rho, f"{steps:,}"], []
        for walk in WALKS:
            g = groups[(walk, a, b, g_, rho)]
            ours = table7_verdict(g)
            agree[walk] += ours == paper
            verdicts.append(ours)
            breaks = sum((r["threat_violations"] or 0) > 0 for r in g)
            row += [fmt(nonneg(r["steps_total"] for r in g), 0), f"{breaks}/{len(g)}",
                    fmt(gap_stats(g), 1, 100.0)]  # fmt: skip
        table.append([*row, paper, *verdicts])
    report.table(["group", "alpha", "beta", "gamma", "rho", "paper steps", "steps, tabu",
                  "breaks radar, tabu", "gap %, tabu", "steps, wander", "breaks radar, wander",
                  "gap %, wander", "paper", "tabu", "wander"], table)  # fmt: skip
    report.figure("fig-table7.png", lambda ax: draw_bars(
        ax, [f"{w}: a={a} b={b} g={g_} r={rho}" for w in WALKS for a, b, g_, rho, _, _ in TABLE7],
        [[r["steps_total"] for r in groups[(w, a, b, g_, rho)]] for w in WALKS
         for a, b, g_, rho, _, _ in TABLE7],
        "total ant steps (mean, 95 % CI, runs)"), size=(10, 5.5))  # fmt: skip
    fewer = {
        walk: statistics.fmean(r["steps_total"] for r in groups[(walk, 4, 0.5, 5, 0.2)])
        < statistics.fmean(r["steps_total"] for r in groups[(walk, 2, 0.5, 5, 0.2)])
        < statistics.fmean(r["steps_total"] for r in groups[(walk, 1, 0.5, 5, 0.2)])
        for walk in WALKS
    }
    report.add(
        f"**Verdict:** the row verdicts agree in {agree['tabu']} of 12 rows on ours (tabu) and "
        f"{agree['wander']} of 12 on the paper's model (wander), so the paper's verdicts: "
        f"{holds_on(agree['tabu'] >= 10, agree['wander'] >= 10)} (counted as holding with at "
        "most two rows different). That a larger alpha means fewer steps (group 1: alpha 4 < 2 "
        f"< 1) {holds_on(fewer['tabu'], fewer['wander'])}. Step counts are lattice moves; the "
        "wander walk's are of the paper's kind (one move per NetLogo tick), the tabu walk's are "
        "not comparable in size.",
        "",
    )

    # 6 ------------------------------------------------------------------------------------
    rs = by_exp["table8"]
    report.add("## 6. Table 8 / Figure 13: the original against the improved visibility", "")
    report.add("**Paper:** 50 ants x 200 iterations: total steps 467,409 against 204,573 (56 % "
               "fewer), first iteration 14,100 against 5,300 (62 % fewer).", "")  # fmt: skip
    report.add(WALKS_NOTE, "")
    groups = group_by(rs, lambda r: (walk_of(r), r["parameters"]["heuristic"]))
    table, saving, held = [], {}, {}
    for walk in WALKS:
        tot = {h: nonneg(r["steps_total"] for r in groups[(walk, h)])
               for h in ("original", "improved")}  # fmt: skip
        first = {h: nonneg(r["steps_first_iteration"] for r in groups[(walk, h)])
                 for h in ("original", "improved")}  # fmt: skip
        arrived = {h: nonneg(arrived_share(r) for r in groups[(walk, h)])
                   for h in ("original", "improved")}  # fmt: skip
        table += [[walk, "original", fmt(tot["original"], 0), fmt(first["original"], 0),
                   fmt(arrived["original"], 3), "467,409", "14,100"],
                  [walk, "improved (eq. 8)", fmt(tot["improved"], 0), fmt(first["improved"], 0),
                   fmt(arrived["improved"], 3), "204,573", "5,300"]]  # fmt: skip
        saving[walk] = (1 - tot["improved"]["mean"] / tot["original"]["mean"],
                        1 - first["improved"]["mean"] / first["original"]["mean"])  # fmt: skip
        # the claim: the improved visibility needs fewer steps, in total and in the first
        # iteration, beyond the noise (the 95 % intervals of the means do not overlap)
        held[walk] = all(
            m["improved"]["ci_high"] is not None
            and m["improved"]["ci_high"] < m["original"]["ci_low"]
            for m in (tot, first)
        )  # fmt: skip
    wander_runs = [r for r in rs if walk_of(r) == "wander"]
    trapped = sum(arrived_share(r) < 0.5 for r in wander_runs)
    report.table(["walk", "visibility", "total steps", "first iteration steps",
                  "share of ants arrived", "paper total", "paper first"], table)  # fmt: skip
    report.add(
        f"**Verdict:** {holds_on(held['tabu'], held['wander'])} (counted as holding when the "
        "improved visibility's 95 % intervals of total and first-iteration steps both lie below "
        "the original's). The improved visibility needs "
        + "; ".join(
            f"{fewer_or_more(saving[w][0])} steps in total and {fewer_or_more(saving[w][1])} in "
            f"the first iteration on {where}"
            for w, where in (("wander", "the paper's model (wander)"), ("tabu", "ours (tabu)"))
        )
        + " (paper: 56 % and 62 % fewer). "
        + f"{trapped} of {len(wander_runs)} wander runs end with fewer than half of their ants "
        "arriving in its later iterations: their ants reach the step limit instead, which is "
        "what spreads the wander totals (likely cause, not verified here: every visit of a "
        "wander ant to a cell deposits, so the trail can reinforce a loop). "
        "On a lattice whose ants die in dead ends (tabu), the "
        "original visibility (0 at the farthest cell) mainly changes how far ants wander before "
        "they die.",
        "",
    )

    def draw_steps(ax: Any) -> None:
        for (w, h), g in groups.items():
            per = [[it["steps"] for it in r["result"]["per_iteration"]] for r in g]
            xs, mean, sd = per_iteration(per)
            ax.plot(xs, mean, label=f"{w}, {h}")
            ax.fill_between(xs, [m - s for m, s in zip(mean, sd, strict=True)],
                            [m + s for m, s in zip(mean, sd, strict=True)], alpha=0.25)  # fmt: skip
        ax.set_xlabel("iteration")
        ax.set_ylabel("ant steps per iteration (mean ± sd)")
        ax.set_yscale("log")
        ax.legend()

    report.figure("fig-table8.png", draw_steps)

    # 7 ------------------------------------------------------------------------------------
    rs = by_exp["fine-grid"]
    report.add("## 7. Section 4.5 / Figures 11 and 12: a grid twice as fine", "")
    report.add("**Paper:** on 64 x 64 cells of 1.5 km the routes are almost the same as on "
               "32 x 32 cells of 3 km, and clearer.", "")  # fmt: skip
    table, distances = [], []
    for base in ("paper-three-threats", "paper-four-threats"):
        coarse = [r for r in rs if r["scenario"] == base]
        fine = [r for r in rs if r["scenario"] == base + "-fine"]
        cm = sorted(coarse, key=lambda r: r["length_km"])[(len(coarse) - 1) // 2]
        fm = sorted(fine, key=lambda r: r["length_km"])[(len(fine) - 1) // 2]
        distances.append(hausdorff(cm["result"]["waypoints_km"], fm["result"]["waypoints_km"]))
        table.append([base, fmt(nonneg(r["length_km"] for r in coarse)),
                      fmt(nonneg(r["length_km"] for r in fine)),
                      f"{distances[-1]:.2f}",
                      f"{sum(r['feasible'] for r in fine)}/{len(fine)}"])  # fmt: skip
    report.table(["scenario", "length km, 32 x 32", "length km, 64 x 64",
                  "distance between median routes km", "feasible, fine"], table)  # fmt: skip
    near = max(distances) <= 6.0
    report.add(
        f"**Verdict:** {'agrees' if near else 'disagrees'}: the median routes of the two grids "
        f"lie at most {max(distances):.2f} km apart (two coarse cells are 6 km). Note that 1.5 km "
        "cells break the paper's own rule of cells of at least R_min / 3 = 2.27 km; antroute "
        "warns about it.",
        "",
    )

    # 8 ------------------------------------------------------------------------------------
    rs = by_exp["baselines"]
    report.add("## 8. Section 4.7 / Figures 14 and 15: against A*, RRT and the other baselines",
               "")  # fmt: skip
    report.add("**Paper:** the ant colony's route is smoother and shorter than A*'s and RRT's, "
               "and the shortest route satisfying the constraints.", "")  # fmt: skip
    groups = group_by(rs, lambda r: r["planner"] + (" (paper variant)" if r["parameters"].get(
        "variant") == "paper" else ""))  # fmt: skip
    table = []
    for name, g in groups.items():
        table.append([name, len(g), f"{sum(bool(r['feasible']) for r in g)}/{len(g)}",
                      fmt(nonneg(r["length_km"] for r in g if r["length_km"])),
                      fmt(gap_stats(g, None), 2, 100.0),
                      fmt(nonneg(r["max_turn_deg"] or 0 for r in g), 1),
                      fmt(nonneg(r["turn_violations"] or 0 for r in g), 1)])  # fmt: skip
    report.table(["planner", "runs", "feasible", "length km", "gap %", "max turn deg",
                  "turn violations"], table)  # fmt: skip
    report.add("**Verdict:** partly agrees. A* (heading-free) turns 45 deg where 30 deg is the "
               "limit and RRT's routes are jagged and long, as the paper says; but the paper's own "
               "colony is not the shortest: antroute's default and the exact lattice optimum are, "
               "and continuous planners (Theta*, Hybrid A*, RRT*) that leave the lattice are "
               "shorter still by about 1 %.", "")  # fmt: skip

    def draw_baselines(ax: Any) -> None:
        from antroute.viz.map import draw_map

        draw_map(ax, api.load_scenario("paper-four-threats").to_dict())
        for name, g in groups.items():
            found = sorted((r for r in g if r["status"] == "found"), key=lambda r: r["length_km"])
            if found:
                w = found[(len(found) - 1) // 2]["result"]["waypoints_km"]
                ax.plot([p[0] for p in w], [p[1] for p in w], lw=1.6, label=name)

    report.figure("fig-baselines.png", draw_baselines, size=(8, 7))

    # 9 ------------------------------------------------------------------------------------
    rs = by_exp["stability"]
    report.add("## 9. Figure 16 / section 4.8.2: route stability at 50 and 100 iterations", "")
    report.add("**Paper:** with few constraints several routes are almost equally good and the "
               "result may not converge; more iterations stabilise it.", "")  # fmt: skip
    table = []
    stability = sorted(group_by(rs, lambda r: r["parameters"]["iterations"]).items())
    report.figure("fig-stability.png", lambda ax: draw_bars(
        ax, [f"{its} iterations" for its, _ in stability],
        [[r["length_km"] for r in g] for _, g in stability], "route length, km"))  # fmt: skip
    for its, g in stability:
        distinct = len({json.dumps(r["result"]["waypoints"]) for r in g})
        table.append([its, fmt(nonneg(r["length_km"] for r in g)), f"{distinct}/{len(g)}",
                      f"{sum(is_straight(r) for r in g)}/{len(g)}"])  # fmt: skip
    report.table(["iterations", "length km", "distinct routes", "straight line"], table)
    report.add(
        "**Verdict:** agrees that several near-equal routes appear; the spread over seeds "
        "(sd and distinct routes above) measures it. More iterations do not remove it for "
        "the paper's algorithm here, because it stagnates within about 20 iterations.",
        "",
    )

    # 10 -----------------------------------------------------------------------------------
    from antroute.experiments.reproduce_flight import replanning_section

    replanning_section(report, by_exp["replanning"])

    # 11 -----------------------------------------------------------------------------------
    from antroute.experiments.reproduce_terrain import terrain_section

    terrain_section(report, seeds)

    # 12 -----------------------------------------------------------------------------------
    from antroute.experiments.reproduce_dynamics import dynamics_section

    dynamics_section(report, quick)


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
