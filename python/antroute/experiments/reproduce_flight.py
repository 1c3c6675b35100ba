"""The reproduction's section for the paper's 4.8.3: a threat that suddenly appears on the
route, replanned in flight (`antroute.Flight`), against the optimum known in hindsight. Its runs
are the `replanning` experiment of `antroute.experiments.reproduce`."""

from __future__ import annotations

import statistics
from typing import Any

from antroute.experiments import sweep
from antroute.experiments.reproduce_report import (
    FLAT_PRESETS,
    POP_UP_AT,
    gap_stats,
    median_gap,
    nonneg,
)
from antroute.experiments.stats import fmt


def replanning_section(report: Any, rs: list[dict]) -> None:
    """Section 10 of the reproduction: the paper's 4.8.3, a threat that pops up in flight."""
    from antroute.flight import DEFAULT_REACTION_S

    radius, lead = sweep.POP_UP_RADIUS_CELLS, sweep.POP_UP_LEAD_CELLS
    report.add("## 10. Section 4.8.3: a threat that suddenly appears on the route", "")
    report.add(
        "**Paper:** intelligence gathered before take-off may differ from what the UAV meets: "
        "a threat point suddenly appears on the selected optimal route, and the planner's "
        "ability to replan has to be investigated (no figures given).",
        "",
        "The runs are on the flat presets (the section stays 2D; over terrain `antroute fly` "
        'replans in 3D, measured in docs/benchmarks.md, "Replanning"). '
        "Each run (`antroute.experiments.sweep.pop_up_flight`) plans before take-off, then "
        "flies that route "
        f"(`antroute.Flight`); a radar of radius {radius:g} cells pops up centred on the route "
        f"planned before take-off, 25, 50 or 75 % of the way along it, when the UAV is "
        f"{lead:g} cells of route before its edge. The colony (50 ants x 200 iterations before "
        "take-off) replans warm with 40 iterations, over the seeds; `optimal` (the lattice "
        "optimum from the commit state) once. **Replan** is the engine time from the event to "
        "the committed new route, the world's update included, against the reaction time of "
        f"{DEFAULT_REACTION_S:g} s. **Optimum in hindsight**: the best lattice route from the "
        "same start, with the same start heading rules, of the scenario with the pop-up "
        "present from take-off (what a planner that knew of it before take-off would fly). "
        "A flight that keeps out of the pop-up once it is known flies a route of that "
        "scenario, so its **gap** (flown / hindsight - 1) is at least 0; it measures what "
        "learning of the threat late costs.",
        "",
    )
    table, all_aco = [], []
    for name in FLAT_PRESETS:
        for at in POP_UP_AT:
            g = [r for r in rs if r["scenario"] == name and r["result"]["at"] == at]
            aco = [r for r in g if r["planner"] == "aco"]
            opt = [r for r in g if r["planner"] == "optimal"]
            all_aco += aco
            times = [r["elapsed_ms"] for r in aco if r["elapsed_ms"] is not None]
            hindsight = [r["optimal_length_km"] for r in aco if r["optimal_length_km"]]
            table.append([
                name, f"{round(100 * at)} %",
                f"{sum(bool(r['feasible']) for r in aco)}/{len(aco)}",
                f"{statistics.median(times):.2f} / {max(times):.2f}" if times else "-",
                fmt(nonneg(r["length_km"] for r in aco)),
                f"{statistics.median(hindsight):.2f}" if hindsight else "-",
                fmt(gap_stats(aco), 2, 100.0),
                ", ".join(f"{100 * r['optimality_gap']:.2f} %" if r["optimality_gap"] is not None
                          else "-" for r in opt) or "-",
                ", ".join(f"{r['elapsed_ms']:.2f}" for r in opt if r["elapsed_ms"] is not None)
                or "-",
            ])  # fmt: skip
    report.table(["scenario", "pop-up at", "colony feasible", "colony replan ms (median / worst)",
                  "flown km", "optimum in hindsight km", "gap to hindsight %",
                  "`optimal`'s gap", "`optimal` replan ms"], table)  # fmt: skip
    feasible = sum(bool(r["feasible"]) for r in all_aco)
    times = [r["elapsed_ms"] for r in all_aco if r["elapsed_ms"] is not None]
    late = sum(t > DEFAULT_REACTION_S * 1e3 for t in times)
    unavoidable = sum(r["status"] == "unavoidable" for r in all_aco)
    early = sum(r["status"] == "unavoidable" and r["result"]["at"] == POP_UP_AT[0] for r in all_aco)
    report.add(
        f"**Verdict:** the colony replanned {feasible} of {len(all_aco)} flights to a feasible "
        f"end ({unavoidable} unavoidable, {early} of them with the pop-up at "
        f"{round(100 * POP_UP_AT[0])} %, which on the shorter routes appears at take-off fewer "
        f"than {lead:g} cells ahead, too close for the turn limit once the UAV flies); its "
        "replans took at most "
        f"{max(times) if times else float('nan'):.2f} ms, {late} over the {DEFAULT_REACTION_S:g} "
        f"s reaction time; its median gap to the optimum in hindsight is "
        f"{100 * median_gap(all_aco):.2f} %. The paper states the need and gives no figures to "
        "compare; antroute replans within one autopilot cycle.",
        "",
    )
