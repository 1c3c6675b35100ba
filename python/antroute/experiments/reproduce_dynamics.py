"""The reproduction's section on aircraft (docs/flight-dynamics.md): the paper's scenarios scaled
to real aircraft and flown on JSBSim (`antroute.flight.dynamics`), with the turn radius of eq. 3
and of a level turn, and a safety margin of 0, 50 and 100 m: how far the aircraft strays from the
trajectory and how close it comes to every radar area."""

from __future__ import annotations

import json
import math
from typing import Any

from antroute import api
from antroute.experiments.stats import fmt, summarize

#: (preset, JSBSim aircraft) of the section: the aircraft presets of the core.
AIRCRAFT_PRESETS = (
    ("c172x-four-threats", "c172x"),
    ("c172x-slalom", "c172x"),
    ("f16-four-threats", "f16"),
)
#: The safety margins flown, m.
MARGINS_M = (0.0, 50.0, 100.0)
#: The turn models flown: eq. 3 (the paper's) and a level coordinated turn.
TURN_MODELS = ("paper", "level")


def variant(name: str, turn_model: str, margin_m: float) -> Any:
    """The preset ``name`` with ``uav.turn_model`` and ``threat.margin_km`` set; with ``"paper"``
    a preset's ``max_bank_deg`` becomes the load factor of a level turn at that bank,
    1 / cos(bank), which is what eq. 3 takes."""
    d = api.load_scenario(name).to_dict()
    uav = d["uav"]
    if turn_model == "paper" and uav.get("max_bank_deg") is not None:
        uav["max_load_factor"] = 1.0 / math.cos(math.radians(uav.pop("max_bank_deg")))
    uav["turn_model"] = turn_model
    d.setdefault("threat", {})["margin_km"] = margin_m / 1e3
    return api.Scenario.from_json(json.dumps(d), name)


def dynamics_rows(quick: bool = False) -> list[dict]:
    """One row per (preset, turn model, margin): the lattice optimum planned and flown on
    JSBSim. ``quick`` flies the slalom only."""
    from antroute.flight import Flight

    rows = []
    presets = AIRCRAFT_PRESETS[1:2] if quick else AIRCRAFT_PRESETS
    for name, aircraft in presets:
        for turn_model in TURN_MODELS:
            for margin in MARGINS_M:
                scenario = variant(name, turn_model, margin)
                row = {"scenario": name, "aircraft": aircraft, "turn_model": turn_model,
                       "margin_m": margin, "r_min_km": scenario.r_min_km}  # fmt: skip
                flight = Flight(scenario, planner="optimal")
                flight.advance(1e9)
                report = flight.report
                row["feasible"] = report["feasible"]
                row["length_km"] = report["flown_length_km"]
                if report["feasible"]:
                    # `feasible` stays the route's; whether the flown track kept out is its own
                    flown = flight.fly_dynamics(aircraft)
                    row.update(flown, feasible=True, flown_feasible=flown["feasible"])
                rows.append(row)
    return rows


#: The columns of :func:`table_rows`.
TABLE_HEADER = ["scenario", "turn model", "margin m", "R_min km", "route km",
                "cross-track m (max / p95)", "clearance m", "max bank deg", "reached"]  # fmt: skip


def table_rows(rows: list[dict]) -> list[list[str]]:
    """The table of :func:`dynamics_rows`: one line per flight."""
    table = []
    for r in rows:
        if not r["feasible"]:
            table.append([r["scenario"], r["turn_model"], f"{r['margin_m']:g}",
                          f"{r['r_min_km']:.2f}", "no feasible route", "-", "-", "-",
                          "-"])  # fmt: skip
            continue
        table.append([
            r["scenario"], r["turn_model"], f"{r['margin_m']:g}", f"{r['r_min_km']:.2f}",
            f"{r['length_km']:.2f}",
            f"{r['max_cross_track_m']:.1f} / {r['p95_cross_track_m']:.1f}",
            f"{r['min_clearance_m']:+.1f}", f"{r['max_bank_deg']:.1f}",
            "yes" if r["reached_target"] else "no",
        ])  # fmt: skip
    return table


def dynamics_section(report: Any, quick: bool = False) -> None:
    """Section 12 of the reproduction: the presets flown on JSBSim."""
    report.add("## 12. Flown on a real aircraft model: JSBSim, turn radius and safety margin", "")
    try:
        from antroute.flight.dynamics import aircraft_names

        aircraft_names()
    except ValueError as e:
        report.add(f"Not run: {e}.", "")
        return
    report.add(
        "**Paper:** eq. 3, R = v^2 / (n g), gives the minimum turning radius; the trajectory is "
        "flown exactly. Not tested on an aircraft model.",
        "",
        "Each aircraft preset (the paper's scenario scaled to the aircraft: its speed, the load "
        "factor of its bank, cells its turns fit) is planned by `optimal` with "
        '`turn_model = "paper"` (eq. 3) and `"level"` (v^2 / (g sqrt(n^2 - 1)), a level '
        "coordinated turn) and a `[threat] margin_km` of 0, 50 and 100 m, then flown on JSBSim "
        "(`antroute fly --dynamics jsbsim:AIRCRAFT`): the trajectory of the route, pure pursuit "
        "with a 250 m look-ahead at 10 Hz over the c172x's heading and altitude hold, or over "
        "our bank-angle controller on the f16. **Cross-track** is the flown track's distance "
        "from the trajectory; **clearance** its least distance outside every radar area "
        "(negative: it entered one that deep).",
        "",
    )
    rows = dynamics_rows(quick)
    report.table(TABLE_HEADER, table_rows(rows))
    flown = [r for r in rows if r.get("min_clearance_m") is not None]
    entered = [r for r in flown if r["min_clearance_m"] < 0]
    kept = [r for r in flown if r["margin_m"] >= r["max_cross_track_m"]]
    kept_out = [r for r in kept if r["min_clearance_m"] >= 0]
    worst = max((r["max_cross_track_m"] for r in flown), default=float("nan"))
    by_model = "; ".join(
        f"with `{model}` {fmt(summarize(errors, lower=0.0), 1)} m"
        for model in TURN_MODELS
        if (errors := [r["max_cross_track_m"] for r in flown if r["turn_model"] == model])
    )
    report.add(
        f"The flights' largest cross-track errors (mean ± sd over presets and margins): "
        f"{by_model}.",
        "",
    )
    report.add(
        f"**Verdict:** {len(entered)} of {len(flown)} flights entered a radar area, "
        f"{sum(r['margin_m'] == 0 for r in entered)} of them with no margin (the shortest route "
        "touches the circles, so any tracking error enters them); of the "
        f"{len(kept)} flights whose margin was at least their cross-track error, "
        f"{len(kept_out)} kept out of every area. The worst cross-track error was {worst:.1f} m: "
        "a margin of at least that keeps the aircraft out. The paper gives no flown figures.",
        "",
    )
