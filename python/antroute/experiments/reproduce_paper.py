"""The sections of `antroute reproduce`'s report that rerun the paper's own tables and figures
(sections 1 to 9), one function each: a section reads the runs of its experiment (made by
:func:`antroute.experiments.reproduce._experiments`) and writes its heading, the paper's claim,
its table, its figure and its verdict to the report.

The report's later sections, beyond the paper's experiments, are in
:mod:`antroute.experiments.reproduce_flight`, :mod:`antroute.experiments.reproduce_terrain` and
:mod:`antroute.experiments.reproduce_dynamics`.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Callable
from typing import Any

from antroute import api
from antroute.experiments.reproduce_report import (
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
from antroute.experiments.stats import fmt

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
#: Table 1's groups: (ants, iterations) -> the paper's verdict, in the paper's order.
PAPER_TABLE1 = {(50, 200): "Good", (100, 200): "Good", (25, 200): "Good", (50, 100): "Good",
                (100, 100): "Bad", (25, 100): "Good", (50, 50): "Bad", (100, 50): "Bad",
                (25, 50): "Bad"}  # fmt: skip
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


def threat_free_section(report: Report, rs: list[dict]) -> None:
    """Section 1: section 4.1 / Figure 2, the threat-free route."""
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


def first_iterations_section(report: Report, rs: list[dict]) -> None:
    """Section 2: Figure 3, the first six iterations without and with pheromone."""
    report.add("## 2. Figure 3: the first six iterations, without and with pheromone", "")
    report.add("**Paper:** in the first round, without pheromone information, the ants take 5.7 "
               "times as long to reach the target as in later rounds with it.", "")  # fmt: skip
    report.add(WALKS_NOTE, "")
    table, curves, ratio, held = _first_iterations_rows(rs)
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
    report.figure("fig-first-iterations.png", lambda ax: _draw_curves(ax, curves), size=(8, 5.5))


def _first_iterations_rows(rs: list[dict]) -> tuple[list, dict, dict, dict]:
    """Section 2's table rows, its curves (steps and arrivals per iteration, by run name), the
    ratio of the first iteration's steps to the later ones' with pheromone and whether the claim
    held, by walk."""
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
    return table, curves, ratio, held


def _draw_curves(ax: Any, curves: dict) -> None:
    """Figure 3: each run's steps per iteration, mean ± sd over seeds."""
    for name, (per, _) in curves.items():
        xs, mean, sd = per_iteration(per)
        ax.errorbar(xs, mean, yerr=sd, marker="o", capsize=3, label=name)
    ax.set_xlabel("iteration")
    ax.set_ylabel("ant steps (mean ± sd over seeds)")
    ax.legend()


def table1_section(report: Report, rs: list[dict]) -> None:
    """Section 3: Table 1 / Figure 4, ants and iterations."""
    report.add("## 3. Table 1 / Figure 4: ants and iterations", "")
    report.add(
        "**Paper:** 50/100/25 ants x 200 iterations good; x 100 good except 100 ants; "
        "x 50 all bad. Pheromone strength grows with the number of ants.",
        "",
        QUALITY,
        "",
    )
    report.add(WALKS_NOTE, "")
    groups = group_by(
        rs, lambda r: (walk_of(r), r["parameters"]["ants"], r["parameters"]["iterations"])
    )
    table, agree = _table1_rows(groups)
    report.table(["group", "ants", "iterations", "max pheromone, tabu", "gap %, tabu",
                  "max pheromone, wander", "gap %, wander", "paper", "tabu", "wander"],
                 table)  # fmt: skip
    report.figure("fig-table1.png", lambda ax: draw_bars(
        ax, [f"{w}: {a} ants x {i}" for w in WALKS for a, i in PAPER_TABLE1],
        [[100 * (r["optimality_gap"] or 0) for r in groups[(w, *k)]] for w in WALKS
         for k in PAPER_TABLE1],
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


def _table1_rows(groups: dict) -> tuple[list, dict]:
    """Table 1's rows, ours beside the paper's verdict, and the number of groups whose verdict
    agrees with the paper's, by walk."""
    table, agree = [], dict.fromkeys(WALKS, 0)
    for i, ((ants, its), paper) in enumerate(PAPER_TABLE1.items(), 1):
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
    return table, agree


def scenarios_section(report: Report, rs: list[dict]) -> None:
    """Section 4: Tables 2 to 6 / Figures 5 to 9, the threat scenarios."""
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


def table7_section(report: Report, rs: list[dict]) -> None:
    """Section 5: Table 7 / Figure 10, the parameter study on the three-threat scenario."""
    report.add("## 5. Table 7 / Figure 10: parameter study on the three-threat scenario", "")
    report.add("52 ants, 80 iterations, the paper's algorithm with radars weighed by the threat "
               "factor (not forbidden), as in the paper, so that constraints can break.", "",
               VERDICTS, "")  # fmt: skip
    report.add(WALKS_NOTE, "")
    keys = ("alpha", "beta", "gamma", "rho")
    groups = group_by(rs, lambda r: (walk_of(r), *(r["parameters"][k] for k in keys)))
    table, agree = _table7_rows(groups)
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


def _table7_rows(groups: dict) -> tuple[list, dict]:
    """Table 7's rows, ours beside the paper's steps and verdict, and the number of rows whose
    verdict agrees with the paper's, by walk."""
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
    return table, agree


def table8_section(report: Report, rs: list[dict]) -> None:
    """Section 6: Table 8 / Figure 13, the original against the improved visibility."""
    report.add("## 6. Table 8 / Figure 13: the original against the improved visibility", "")
    report.add("**Paper:** 50 ants x 200 iterations: total steps 467,409 against 204,573 (56 % "
               "fewer), first iteration 14,100 against 5,300 (62 % fewer).", "")  # fmt: skip
    report.add(WALKS_NOTE, "")
    groups = group_by(rs, lambda r: (walk_of(r), r["parameters"]["heuristic"]))
    table, saving, held = _table8_rows(groups)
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
    report.figure("fig-table8.png", lambda ax: _draw_steps(ax, groups))


def _table8_rows(groups: dict) -> tuple[list, dict, dict]:
    """Table 8's rows, the improved visibility's savings (in total, in the first iteration) and
    whether the claim held, by walk."""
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
    return table, saving, held


def _draw_steps(ax: Any, groups: dict) -> None:
    """Figure 13: ant steps per iteration by walk and visibility, mean ± sd over seeds."""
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


def fine_grid_section(report: Report, rs: list[dict]) -> None:
    """Section 7: section 4.5 / Figures 11 and 12, a grid twice as fine."""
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


def baselines_section(report: Report, rs: list[dict]) -> None:
    """Section 8: section 4.7 / Figures 14 and 15, against A*, RRT and the other baselines."""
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
    report.figure("fig-baselines.png", lambda ax: _draw_baselines(ax, groups), size=(8, 7))


def _draw_baselines(ax: Any, groups: dict) -> None:
    """Figures 14 and 15: each planner's median found route over the four-threat map."""
    from antroute.viz.map import draw_map

    draw_map(ax, api.load_scenario("paper-four-threats").to_dict())
    for name, g in groups.items():
        found = sorted((r for r in g if r["status"] == "found"), key=lambda r: r["length_km"])
        if found:
            w = found[(len(found) - 1) // 2]["result"]["waypoints_km"]
            ax.plot([p[0] for p in w], [p[1] for p in w], lw=1.6, label=name)


def stability_section(report: Report, rs: list[dict]) -> None:
    """Section 9: Figure 16 / section 4.8.2, route stability at 50 and 100 iterations."""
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


#: The report's sections 1 to 9 in order: (the experiment whose runs a section reads, the
#: function that writes it).
SECTIONS: tuple[tuple[str, Callable[[Report, list[dict]], None]], ...] = (
    ("threat-free", threat_free_section),
    ("first-iterations", first_iterations_section),
    ("table1", table1_section),
    ("scenarios", scenarios_section),
    ("table7", table7_section),
    ("table8", table8_section),
    ("fine-grid", fine_grid_section),
    ("baselines", baselines_section),
    ("stability", stability_section),
)
