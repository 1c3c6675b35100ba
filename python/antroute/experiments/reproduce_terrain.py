"""The reproduction's section for the paper's 4.8.1 (flat ground is its first deficiency): each
terrain preset planned on the flat model and over its terrain, with the exposure and length of
each route and the share of each route inside a radar circle of the 2D model, and of that the
share the terrain hides from the radar.

The flat model is the scenario without its `[terrain]` (the paper's 2D radar circles), planned by
`optimal` and flown at one altitude: the lowest altitude clear of all terrain, as a flat planner
must. Its exposure is then measured in the terrain-masked 3D field by the independent 3D checker
(`antroute.api.engine.check_route` with that altitude), as is every terrain route's."""

from __future__ import annotations

import statistics
from typing import Any

import numpy as np

from antroute import api
from antroute.api import engine
from antroute.api.dem import bilinear
from antroute.experiments.stats import fmt, summarize
from antroute.viz.terrain import track

TERRAIN_PRESETS = ("terrain-valley-radar", "terrain-ridge", "terrain-jacksboro")


def flat_model(scenario: Any) -> Any:
    """The scenario without its terrain: the paper's flat 2D model of the same problem."""
    return scenario.flat_twin()


def shares(scenario: Any, waypoints: list, altitudes: list[float]) -> tuple[float, float]:
    """(share of the route's length inside a radar circle of the 2D model, share of the route's
    length inside such a circle where the terrain hides it from that radar), sampled every 1/8
    cell along the route with the masking-altitude surfaces (bilinear between grid points)."""
    d = scenario.to_dict()
    ox, oy = d["map"]["origin"]
    masks = scenario.masking_altitudes()
    samples = track(waypoints)
    flown_alt = np.interp(samples[:, 2], _flown(waypoints), altitudes)
    inside = np.zeros(len(samples), dtype=bool)
    hidden = np.zeros(len(samples), dtype=bool)
    for k, rd in enumerate(d.get("radar", [])):
        cx, cy = rd["center"]
        within = np.hypot(samples[:, 0] - cx, samples[:, 1] - cy) < rd["radius"]
        seen_above = bilinear(masks[k], samples[:, 0] - ox, samples[:, 1] - oy)
        inside |= within
        hidden |= within & (flown_alt < seen_above)
    # each sample stands for the stretch of route up to the next one
    weights = np.diff(samples[:, 2], append=samples[-1, 2])
    total = float(weights.sum()) or 1.0
    return float(weights[inside].sum() / total), float(weights[hidden].sum() / total)


def _flown(waypoints: list) -> np.ndarray:
    pts = np.asarray(waypoints, dtype=float)
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])


def _row(scenario: Any, name: str, how: str, waypoints: list, altitudes: list) -> dict:
    check = engine.check_route(scenario, [tuple(w) for w in waypoints], altitudes)
    inside, hidden = shares(scenario, waypoints, altitudes)
    return {"scenario": name, "route": how, "feasible": check["feasible"],
            "length_km": check["length_km"], "exposure": check["exposure"],
            "mean_agl_m": check["mean_agl_m"], "inside": inside, "hidden": hidden,
            "masked_crossings": check["masked_crossings"]}  # fmt: skip


def terrain_rows(seeds: int) -> list[dict]:
    """The flat model's route at its one altitude, `optimal` over the terrain, and the colony
    over the terrain (one row per seed) for every terrain preset."""
    rows = []
    for name in TERRAIN_PRESETS:
        s = api.load_scenario(name)
        ground = s.ground_heights()
        d = s.to_dict()
        clearance = d["uav"].get("min_clearance_m", 100.0)
        level = float(ground.max()) + clearance
        flat = api.plan(flat_model(s), planner="optimal")
        if flat.status == "found":
            rows.append(_row(s, name, f"flat model at {level:.0f} m", flat.waypoints,
                             [level] * len(flat.waypoints)))  # fmt: skip
        best = api.plan(s, planner="optimal")
        if best.status == "found":
            rows.append(_row(s, name, "`optimal` over terrain", best.waypoints, best.altitudes_m))
        for seed in range(seeds):
            r = api.plan(s, planner="aco", seed=seed)
            if r.status == "found":
                row = _row(s, name, "colony over terrain", r.waypoints, r.altitudes_m)
            else:
                row = {"scenario": name, "route": "colony over terrain", "feasible": False}
            rows.append(row)
    return rows


def terrain_section(report: Any, seeds: int) -> None:
    """Section 11 of the reproduction: the paper's 4.8.1, flat against terrain-masked."""
    rows = terrain_rows(seeds)
    report.add(
        "## 11. Section 4.8.1: flat ground against terrain that masks the radars",
        "",
        "**Paper:** the model plans on flat ground; real penetration flies low, where terrain "
        'hides the UAV from radar ("the lower the flight altitude, the better the penetration '
        'ability"), with mountains modelled by eq. 9. No figures given.',
        "",
        "Each terrain preset is planned on its **flat model** (the same scenario without "
        "`[terrain]`: the paper's 2D radar circles, planned by `optimal` and flown at the "
        "lowest altitude clear of all terrain, as a flat planner must) and **over its terrain** "
        "(the 3D lattice: `optimal`, and the colony at 50 ants x 200 iterations over the "
        "seeds). Every route is measured by the independent 3D checker: its 3D length, its "
        "exposure (the integral of the terrain-masked detection probability, threat-km) and "
        "its mean height above ground; **inside circles** is the share of its length inside a "
        "radar circle of the 2D model, **hidden** the share inside a circle where the terrain "
        "hides it from that radar (sampled every 1/8 cell with the masking surfaces).",
        "",
    )
    table = []
    for name in TERRAIN_PRESETS:
        kinds = list(dict.fromkeys(r["route"] for r in rows if r["scenario"] == name))
        for how in kinds:
            g = [r for r in rows if r["scenario"] == name and r["route"] == how]
            ok = [r for r in g if r["feasible"]]
            if not ok:
                table.append([name, how, f"0/{len(g)}", "-", "-", "-", "-", "-"])
                continue
            table.append([
                name, how, f"{len(ok)}/{len(g)}",
                fmt(summarize([r["length_km"] for r in ok]), 2),
                fmt(summarize([r["exposure"] for r in ok]), 3),
                f"{statistics.mean(r['mean_agl_m'] for r in ok):.0f}",
                f"{100 * statistics.mean(r['inside'] for r in ok):.1f} %",
                f"{100 * statistics.mean(r['hidden'] for r in ok):.1f} %",
            ])  # fmt: skip
    report.table(["scenario", "route", "feasible", "length km", "exposure threat-km",
                  "mean AGL m", "inside circles", "hidden"], table)  # fmt: skip
    verdicts = []
    for name in TERRAIN_PRESETS:
        flat = [r for r in rows if r["scenario"] == name and r["route"].startswith("flat")]
        deep = [r for r in rows if r["scenario"] == name and r["route"].startswith("`optimal`")]
        if flat and deep and flat[0]["feasible"] and deep[0]["feasible"]:
            a, b = flat[0], deep[0]
            shorter = "shorter" if b["length_km"] < a["length_km"] else "longer"
            exposed = (
                "as exposed"
                if abs(b["exposure"] - a["exposure"]) < 1e-6
                else ("less exposed" if b["exposure"] < a["exposure"] else "more exposed")
            )
            verdicts.append(
                f"`{name}`: over terrain {b['length_km']:.1f} km with exposure "
                f"{b['exposure']:.3f} threat-km, against {a['length_km']:.1f} km and "
                f"{a['exposure']:.3f} flat: {shorter} and {exposed}, "
                f"{100 * b['hidden']:.0f} % of it hidden by terrain inside the 2D circles, "
                f"at a mean {b['mean_agl_m']:.0f} m above ground against {a['mean_agl_m']:.0f} m"
            )
    report.add(
        "**Verdict:** " + "; ".join(verdicts) + ". `optimal` minimises the 3D length (the "
        "exposure weight is 0 by default), so a terrain route may trade a little exposure for "
        "length; flying low inside the terrain's shadow is what lets it cut through the 2D "
        "circles at all. The paper's qualitative claim (lower is better for penetration) holds "
        "where the table shows hidden flight; the paper gives no numbers to compare.",
        "",
    )
