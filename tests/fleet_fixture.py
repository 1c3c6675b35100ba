"""A real :class:`antroute.FleetResult` for the tests of a fleet's outputs, built without the
core's fleet planner: each `[[member]]` of a fleet preset planned alone by `optimal` on its own
scenario (the preset without `[fleet]` and `[[member]]`, the member's start, target and `[uav]`
keys laid over), its times shifted by its departure, and the fleet's figures computed here,
crudely (they only need the shape of the core's). The tests use only what `fleet_result`
returns, so that its body can become ``antroute.plan(preset, "prioritised")``."""

from __future__ import annotations

import itertools
import json
import math
import os
import tomllib

import antroute
from antroute.api import FleetResult

#: The keys of a `[[member]]` that are not `[uav]` keys.
_MEMBER_OWN = ("name", "start", "target", "departure_s")
#: Samples per second of the crude least separation.
_SAMPLES_PER_S = 20


def _toml(preset: str | os.PathLike[str]) -> str:
    """The TOML text of a preset (by name) or of a scenario file (by path), as `plan` reads."""
    if os.path.exists(preset):
        with open(preset, encoding="utf-8") as f:
            return f.read()
    return antroute.preset_toml(str(preset))


def member_definitions(preset: str | os.PathLike[str]) -> tuple[dict, list[dict]]:
    """The fleet's definition as read and each member's own scenario (a definition each)."""
    fleet = tomllib.loads(_toml(preset))
    base = {k: v for k, v in fleet.items() if k not in ("fleet", "member")}
    members = []
    for spec in fleet["member"]:
        own = dict(base, name=f"{base['name']}/{spec['name']}")
        own["start"] = spec.get("start", base["start"])
        own["target"] = spec.get("target", base["target"])
        own["uav"] = {**base["uav"], **{k: v for k, v in spec.items() if k not in _MEMBER_OWN}}
        members.append((spec, own))
    return fleet, members


def _position_km(m: dict, t: float) -> tuple[float, float, float] | None:
    """Where member ``m`` is at time ``t`` (km, 3D over terrain), None when not in the air."""
    times = m["time_s"]
    if not times or t < times[0] or t > times[-1]:
        return None
    km = m["cell_km"]
    z = m.get("altitudes_m") or [0.0] * len(times)
    for k in range(1, len(times)):
        if t <= times[k]:
            (x0, y0), (x1, y1) = m["waypoints"][k - 1], m["waypoints"][k]
            span = times[k] - times[k - 1]
            u = 0.0 if span <= 0 else (t - times[k - 1]) / span
            return (
                (x0 + u * (x1 - x0)) * km,
                (y0 + u * (y1 - y0)) * km,
                (z[k - 1] + u * (z[k] - z[k - 1])) / 1e3,
            )
    return None


def _closest(members: list[dict]) -> dict | None:
    """The least distance at equal times between two members in the air, by sampling."""
    best = None
    for a, b in itertools.combinations(members, 2):
        lo = max(a["time_s"][0], b["time_s"][0])
        hi = min(a["time_s"][-1], b["time_s"][-1])
        n = max(1, math.ceil((hi - lo) * _SAMPLES_PER_S))
        for k in range(n + 1) if hi >= lo else ():
            t = lo + (hi - lo) * k / n
            pa, pb = _position_km(a, t), _position_km(b, t)
            if pa is None or pb is None:
                continue
            d = math.dist(pa, pb)
            if best is None or d < best[0]:
                best = (d, a, b, t, pa, pb)
    if best is None:
        return None
    d, a, b, t, pa, pb = best
    closest = {
        "members": [a["name"], b["name"]],
        "time_s": t,
        "points": [[pa[0] / a["cell_km"], pa[1] / a["cell_km"]],
                   [pb[0] / b["cell_km"], pb[1] / b["cell_km"]]],
        "distance_km": d,
    }  # fmt: skip
    if a.get("altitudes_m") is not None:
        closest["altitudes_m"] = [pa[2] * 1e3, pb[2] * 1e3]
    return closest


def fleet_result(preset: str | os.PathLike[str] = "fleet-four-threats") -> FleetResult:
    """The fleet of ``preset`` (a preset's name or a scenario file, as `antroute.plan` takes
    them) as a :class:`FleetResult`, each member planned alone."""
    fleet, specs = member_definitions(preset)
    scenario = antroute.Scenario.from_toml(_toml(preset), str(preset))
    rules = fleet.get("fleet", {})
    members = []
    for spec, own in specs:
        r = antroute.plan(antroute.Scenario.from_json(json.dumps(own), own["name"]), "optimal")
        m = r.to_dict()
        departure = float(spec.get("departure_s", 0.0))
        m.update(
            name=spec["name"],
            departure_s=departure,
            speed_kmh=float(own["uav"]["speed_kmh"]),
            time_s=[departure + t for t in m["time_s"]],
            planner="prioritised",
        )
        members.append(m)
    closest = _closest(members)
    separation = float(rules.get("separation_km", 0.0))
    arrivals = [m["time_s"][-1] for m in members]
    window = rules.get("arrival_window_s")
    late = [t for t in arrivals if window is not None and t - min(arrivals) > window]
    costs = [m["length_km"] for m in members]
    data = {
        "scenario": fleet["name"],
        "planner": "prioritised",
        "seed": 0,
        "parameters": {},
        "status": "found",
        "objective": rules.get("objective", "sum"),
        "cost_km": sum(costs) if rules.get("objective", "sum") == "sum" else max(costs),
        "separation_km": separation,
        **({} if window is None else {"arrival_window_s": float(window)}),
        "min_separation_km": None if closest is None else closest["distance_km"],
        "closest": closest,
        "separation_violations": int(closest is not None and closest["distance_km"] < separation),
        "arrival_spread_s": max(arrivals) - min(arrivals),
        "arrival_violations": len(late),
        "termination": None,
        "elapsed_ms": sum(m["elapsed_ms"] for m in members),
        "warnings": [],
        "members": members,
    }
    data["feasible"] = all(m["feasible"] for m in members) and not (
        data["separation_violations"] or data["arrival_violations"]
    )
    return FleetResult(data, scenario)
