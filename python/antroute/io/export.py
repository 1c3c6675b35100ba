"""Exports of a planned route to the formats ground-control software loads: QGroundControl
`.plan`, the `QGC WPL 110` text mission (Mission Planner, pymavlink), KML, GeoJSON (RFC 7946) and
CSV (a fleet's: `antroute.io.fleet_export`).

Nothing of a result is trusted as it is flown: its scenario is rebuilt from its own
`scenario_definition` through the engine (validated as `plan` validates a scenario), its headings
are recomputed from its waypoints, and the route and the path to export are re-checked by the
engine's independent checker. An infeasible route is refused unless `allow_infeasible`, and then
the mission says so. The path is the lattice route (its turn points, or every point) or the
flyable trajectory, whose arcs become waypoints that keep an autopilot flying straight legs
within `max_deviation_m` of the arcs."""

from __future__ import annotations

import itertools
import json
import math
import os
from collections.abc import Sequence
from typing import Any

from antroute.api import FLEET_PLANNERS, PLANNERS, Scenario, engine, ompl_planners
from antroute.api.geo import GeoFrame
from antroute.errors import LimitError, ParameterError, ScenarioError
from antroute.io.writers import (  # noqa: F401 (the writers and their constants, re-exported)
    CSV_COLUMNS,
    FIXED_WING,
    FRAME_GLOBAL,
    FRAME_RELATIVE,
    FRAME_TERRAIN,
    MISSION_ENDS,
    NAV_LAND,
    NAV_LOITER_UNLIM,
    NAV_RTL,
    NAV_TAKEOFF,
    NAV_WAYPOINT,
    PX4,
    WRITERS,
    Mission,
    escape_controls,
    to_csv,
    to_geojson,
    to_kml,
    to_qgc_plan,
    to_wpl,
)

FORMATS = ("qgc-plan", "wpl", "kml", "geojson", "csv")
PATHS = ("lattice", "trajectory")
#: Farthest a trajectory waypoint may lie from its arc, metres (`--max-deviation-m`).
DEFAULT_MAX_DEVIATION_M = 10.0
#: The range `--max-deviation-m` accepts, metres.
MAX_DEVIATION_RANGE_M = (0.1, 10_000.0)
#: A heading in the file may differ from the one its waypoints give by this much, degrees.
HEADING_TOLERANCE_DEG = 1e-6


class ExportError(ScenarioError):
    """The result cannot be exported: it is broken, tampered with, or its route is infeasible."""


def result_dict(result: Any) -> Any:
    """A result's JSON dict (a result object's ``to_dict()``; a dict as it is)."""
    return result.to_dict() if hasattr(result, "to_dict") else result


def fail(source: str, fieldname: str, message: str) -> ExportError:
    """The ExportError naming the file (``source``), the field and what is wrong."""
    return ExportError(f"{source}: {fieldname}: {message}" if fieldname else f"{source}: {message}")


def is_number(v: Any) -> bool:
    """A JSON number (an int or a float, not a bool)."""
    return isinstance(v, int | float) and not isinstance(v, bool)


def _first_non_finite(value: Any, where: str) -> str | None:
    """The key path of the first NaN or infinite number inside ``value`` (JSON allows neither,
    Python's reader accepts both)."""
    stack = [(value, where)]
    while stack:
        v, at = stack.pop()
        if isinstance(v, float) and not math.isfinite(v):
            return f"{at} = {v}"
        if isinstance(v, dict):
            stack.extend((x, f"{at}.{k}") for k, x in reversed(list(v.items())))
        elif isinstance(v, list):
            stack.extend((x, f"{at}[{i}]") for i, x in reversed(list(enumerate(v))))
    return None


def shown(v: Any) -> str:
    """A value as a message shows it: its repr, cut to 40 characters."""
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _waypoints(
    r: dict[str, Any], source: str, key: str = "waypoints", name: str | None = None
) -> list[tuple[float, float]]:
    """The points of ``r[key]``, checked; errors name the field ``name`` (default ``key``)."""
    name = name or key
    w = r.get(key)
    if not isinstance(w, list):
        got = "missing" if w is None else f"got {shown(w)}"
        raise fail(source, name, f"must be a list of [x, y] in cells; {got}")
    if len(w) < 2:
        raise fail(source, name, f"a route needs at least 2 waypoints, got {len(w)}")
    out = []
    for i, p in enumerate(w):
        if not (isinstance(p, list) and len(p) == 2 and all(map(is_number, p))):
            raise fail(source, f"{name}[{i}]", f"must be [x, y], two numbers; got {shown(p)}")
        x, y = float(p[0]), float(p[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise fail(source, f"{name}[{i}]", f"must be finite, got {shown(p)}")
        out.append((x, y))
    return out


#: The keys of an event (`[[event]]`) and what each adds to or takes from the world.
EVENT_CHANGES = ("radar", "remove_radar", "no_fly")


def final_world(r: dict[str, Any], source: str) -> dict[str, Any]:
    """The world at the end of a flight (a result of `antroute fly --json`): its scenario with
    every event of the flight applied, whenever it happened (pop-up radars and no-fly zones
    added, radars switched off removed) and no events left. The flown path is re-checked against
    it: what a UAV flying that mission again would meet."""
    f, sd = r["flight"], r.get("scenario_definition")
    if not isinstance(sd, dict):
        got = "missing" if sd is None else f"got {type(sd).__name__} {shown(sd)}"
        raise fail(source, "scenario_definition", f"must be the scenario as a JSON object; {got}")
    events = f.get("events")
    if not isinstance(events, list):
        raise fail(source, "flight.events", f"must be the list of the flight's events; got "
                    f"{shown(events)}")  # fmt: skip
    radars, zones = sd.get("radar", []), sd.get("no_fly", [])
    for name, items in (("radar", radars), ("no_fly", zones), ("event", sd.get("event", []))):
        if not isinstance(items, list):
            raise fail(source, f"scenario_definition.{name}", f"must be a list; got "
                        f"{shown(items)}")  # fmt: skip
    taken = []
    added_radars, added_zones, removed = [], [], set()
    for i, record in enumerate(events):
        event = record.get("event") if isinstance(record, dict) else None
        at = f"flight.events[{i}].event"
        changes = [k for k in EVENT_CHANGES if isinstance(event, dict) and k in event]
        if len(changes) != 1:
            raise fail(source, at, "must be the event as a JSON object with one of radar, "
                        f"remove_radar and no_fly; got {shown(event)}")  # fmt: skip
        taken.append(event)
        change = changes[0]
        if change == "radar":
            added_radars.append(event["radar"])
        elif change == "no_fly":
            added_zones.append(event["no_fly"])
        else:
            k = event["remove_radar"]
            if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < len(radars):
                raise fail(source, f"{at}.remove_radar", f"must name a radar of the scenario "
                            f"(0 to {len(radars) - 1}), got {shown(k)}")  # fmt: skip
            removed.add(k)
    # the scenario's own events happened in the flight too: a file without one was changed
    for i, event in enumerate(sd.get("event", [])):
        if event not in taken:
            raise fail(source, "flight.events", f"does not hold the scenario's event[{i}] "
                        f"({shown(event)}); the file was changed")  # fmt: skip
    final = {k: v for k, v in sd.items() if k != "event"}
    final["radar"] = [x for k, x in enumerate(radars) if k not in removed] + added_radars
    final["no_fly"] = zones + added_zones
    return final


def _flight_result(r: dict[str, Any], source: str) -> dict[str, Any]:
    """A result of `antroute fly --json` as the plan result `prepare` exports: the flown path in
    the world at the end of the flight (`final_world`)."""
    f = r["flight"]
    if not isinstance(f, dict):
        raise fail(source, "flight", f"must be the flight's record as a JSON object; got "
                    f"{shown(f)}")  # fmt: skip
    status = f.get("status")
    if status not in ("arrived", "unavoidable"):
        raise fail(source, "flight.status", f"the flight did not reach its target "
                    f"({shown(status)}); only a flown mission is exported")  # fmt: skip
    flown = _waypoints(f, source, "flown_waypoints", "flight.flown_waypoints")
    # over terrain, the flown path's altitudes (checked with it, as a plan's)
    z = f.get("flown_altitudes_m")
    return {
        "status": "found",
        "planner": r.get("planner"),
        "scenario": r.get("scenario"),
        "scenario_definition": final_world(r, source),
        "waypoints": [list(p) for p in flown],
        "headings_deg": _headings(flown),
        **({} if z is None else {"altitudes_m": z}),
        "flown": True,
    }


def _check_headings(r: dict[str, Any], source: str, headings: list[float]) -> None:
    """The file's `headings_deg` must be the headings of its own legs: a file whose headings were
    changed is refused (headings chose the exported turn points; they are recomputed now)."""
    h = r.get("headings_deg")
    if not isinstance(h, list) or len(h) != len(headings):
        got = "missing" if h is None else (f"{len(h)} values" if isinstance(h, list) else shown(h))
        raise fail(source, "headings_deg", f"must list one heading per leg ({len(headings)}); "
                    f"got {got}")  # fmt: skip
    for k, (given, actual) in enumerate(zip(h, headings, strict=True)):
        if not is_number(given) or not math.isfinite(given):
            raise fail(source, f"headings_deg[{k}]", f"must be a finite number, got {shown(given)}")
        off = abs((given - actual + 180.0) % 360.0 - 180.0)
        if off > HEADING_TOLERANCE_DEG:
            raise fail(source, f"headings_deg[{k}]", f"{given:g} is not the heading of leg {k} "
                        f"from its waypoints ({actual:g}); the file was changed")  # fmt: skip


def _scenario(r: dict[str, Any], source: str) -> tuple[Any, dict[str, Any]]:
    """The result's scenario, rebuilt and validated by the engine, and its canonical JSON."""
    sd = r.get("scenario_definition")
    if not isinstance(sd, dict):
        got = "missing" if sd is None else f"got {type(sd).__name__} {shown(sd)}"
        raise fail(source, "scenario_definition", f"must be the scenario as a JSON object; {got}")
    bad = _first_non_finite(sd, "scenario_definition")
    if bad is not None:
        raise fail(
            source, bad.split(" = ")[0], f"must be a finite number, got {bad.split(' = ')[1]}"
        )
    scenario = Scenario.from_json(json.dumps(sd), f"{source}: scenario_definition")
    return scenario, scenario.to_dict()


def _placed(r: dict[str, Any], source: str, geo_origin: Sequence[float]) -> dict[str, Any]:
    """``r`` with its scenario placed at ``geo_origin``, validated as the scenario's own key."""
    origin = list(geo_origin)
    if len(origin) != 2 or not all(is_number(v) and math.isfinite(v) for v in origin):
        raise fail(
            source, "parameter `geo_origin`", f"must be LAT,LON, two numbers, got {shown(origin)}"
        )
    sd = r.get("scenario_definition")
    if not isinstance(sd, dict) or not isinstance(sd.get("map"), dict):
        return r  # _scenario names what is wrong with the definition
    own = sd["map"].get("geo_origin")
    if own is not None and [float(v) for v in own] != [float(v) for v in origin]:
        raise fail(source, "parameter `geo_origin`", "the result's scenario is placed at "
                    f"map.geo_origin = {shown(own)} already; give none or the same")  # fmt: skip
    placed = {**r, "scenario_definition": {**sd, "map": {**sd["map"], "geo_origin": origin}}}
    try:
        Scenario.from_json(json.dumps(placed["scenario_definition"]), "parameter `geo_origin`")
    except ValueError as e:
        raise fail(
            source, "parameter `geo_origin`", str(e).removeprefix("parameter `geo_origin`: ")
        ) from None
    return placed


def _headings(points: list[tuple[float, float]]) -> list[float]:
    return [
        math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 360.0
        for a, b in itertools.pairwise(points)
    ]


def _check(
    scenario: Any, points: list[tuple[float, float]], altitudes: list[float] | None = None
) -> dict[str, Any]:
    return engine.check_route(scenario, points, altitudes)


def waypoint_indices(result: dict[str, Any], every_point: bool = False) -> list[int]:
    """Indices of the exported lattice waypoints: start, every heading change (the headings
    recomputed from the waypoints), target; or every point."""
    pts = [tuple(p) for p in result["waypoints"]]
    n = len(pts)
    if every_point or n <= 2:
        return list(range(n))
    h = _headings(pts)
    return [0] + [i for i in range(1, n - 1) if abs(h[i] - h[i - 1]) > 1e-9] + [n - 1]


def waypoint_indices_3d(
    route: list[tuple[float, float]], altitudes: list[float], cell_km: float
) -> list[int]:
    """Indices of the exported waypoints of a 3D route: start, every change of heading or of
    climb rate (so that the straight 3D legs between them are the route's own), target."""

    def leg(i: int) -> tuple[float, float, float]:
        (x0, y0), (x1, y1) = route[i], route[i + 1]
        dx, dy = (x1 - x0) * cell_km * 1e3, (y1 - y0) * cell_km * 1e3
        dz = altitudes[i + 1] - altitudes[i]
        n = math.sqrt(dx * dx + dy * dy + dz * dz) or 1.0
        return dx / n, dy / n, dz / n

    n = len(route)
    if n <= 2:
        return list(range(n))
    keep = [0]
    for i in range(1, n - 1):
        a, b = leg(i - 1), leg(i)
        if max(abs(u - v) for u, v in zip(a, b, strict=True)) > 1e-9:
            keep.append(i)
    keep.append(n - 1)
    return keep


def is_risk_mode(definition: dict[str, Any]) -> bool:
    """Whether the scenario is in risk mode (``[threat] mode = "risk"``): its radar areas are
    open, and the route is the least risk within a budget."""
    return definition.get("threat", {}).get("mode") == "risk"


def margin_text(definition: dict[str, Any]) -> str:
    """The safety margin the route was checked with, as every exported mission states it:
    ``threat.margin_km`` and each radar's or zone's own ``margin_km``. In risk mode the radar
    areas are no constraint, so the margin is kept outside the no-fly zones only."""
    risk = is_risk_mode(definition)
    default = definition.get("threat", {}).get("margin_km", 0.0)
    own = [
        f"{kind}[{i}] {item['margin_km']:g} km"
        for kind in (("no_fly",) if risk else ("radar", "no_fly"))
        for i, item in enumerate(definition.get(kind, []))
        if item.get("margin_km") is not None
    ]
    if risk:
        where = "no-fly zone (risk mode: the radar areas are open)"
    else:
        where = "radar area and no-fly zone"
    text = f"safety margin {default:g} km outside every {where}"
    return text + (f" ({', '.join(own)})" if own else "")


#: The budget keys of risk mode (`[threat]`), one at most.
BUDGET_KEYS = ("max_length_km", "max_length_factor", "max_detection")


def risk_budget(definition: dict[str, Any]) -> dict[str, float]:
    """The risk-mode budget the scenario sets (one of :data:`BUDGET_KEYS` and its value), or
    an empty dict: no budget (the least-risk route of any length)."""
    threat = definition.get("threat", {})
    return {k: threat[k] for k in BUDGET_KEYS if threat.get(k) is not None}


def detection_text(m: Mission) -> str:
    """What a mission's note says of its risk: the checker's detection probability of the
    mission's line, and in risk mode the budget and how many times the line breaks it. Nothing
    where the detection is not computed (no figure is better than a wrong one)."""
    parts = []
    if m.detection is not None:
        parts.append(f"detection probability {m.detection:.6g}")
    if m.risk is not None:
        budget = m.risk["budget"]
        said = ", ".join(f"{k} = {v:g}" for k, v in budget.items()) or "none (the least risk)"
        parts.append(f"risk mode, budget {said}, {m.risk['budget_violations']} budget "
                     "violations")  # fmt: skip
    return "; ".join(parts)


def _refuse(source: str, violations: list[str]) -> None:
    more = f" (and {len(violations) - 1} more)" if len(violations) > 1 else ""
    raise ExportError(
        f"{source}: {violations[0]}{more}; refusing to export an infeasible route "
        "(parameter `allow_infeasible` exports it, marked as infeasible in the mission)"
    )


def prepare(
    result: Any,
    *,
    source: str | None = None,
    path: str | None = None,
    every_point: bool = False,
    max_deviation_m: float = DEFAULT_MAX_DEVIATION_M,
    allow_infeasible: bool = False,
    geo_origin: Sequence[float] | None = None,
) -> Mission:
    """Validate and re-check ``result`` (a PlanResult or its JSON dict) and choose the points to
    export; raises :class:`ExportError` naming ``source`` (the file) and the field.

    ``geo_origin`` (latitude, longitude) places a scenario without ``map.geo_origin`` on the
    earth for this export: the WGS-84 position of cell (0, 0)."""
    r = result_dict(result)
    if not isinstance(r, dict):
        raise fail(
            source or "<result>", "", "not a result of `antroute plan --json` (not an object)"
        )
    source = source or str(r.get("scenario", "<result>"))
    if geo_origin is not None:
        r = _placed(r, source, geo_origin)
    if "flight" in r:
        r = _flight_result(r, source)
    flown = r.get("flown") is True
    if path is None:
        # the trajectory is the default only where it is the path to fly: clear (as the result
        # says; the exported path is re-checked whatever it says) and in the plane (a 3D route
        # exports its lattice path)
        t = r.get("trajectory")
        clear = isinstance(t, dict) and t.get("clear") is True
        path = "trajectory" if clear and r.get("altitudes_m") is None else "lattice"
    if path not in PATHS:
        raise fail(source, "parameter `path`", f"must be lattice or trajectory, got {path!r}")
    lo, hi = MAX_DEVIATION_RANGE_M
    if not (is_number(max_deviation_m) and lo <= max_deviation_m <= hi):
        raise fail(source, "parameter `max_deviation_m`", f"must be in [{lo:g}, {hi:g}] metres, "
                    f"got {max_deviation_m!r}")  # fmt: skip
    status = r.get("status")
    if status != "found":
        got = "no_path" if status == "no_path" else shown(status)
        raise fail(source, "status", f"the result has no route to export ({got})")
    planner = r.get("planner")
    # a fleet member's route is one route too, whichever planner coordinated it
    known = [*PLANNERS, *FLEET_PLANNERS, *ompl_planners.PLANNERS]
    if planner not in known:
        raise fail(source, "planner", f"must be one of {', '.join(known)}, got "
                    f"{shown(planner)}")  # fmt: skip
    try:
        scenario, definition = _scenario(r, source)
    except ExportError:
        raise
    except ValueError as e:
        if not flown:
            raise
        raise fail(
            source,
            "flight",
            f"the world at the end of the flight is no valid scenario ({e}), so the flown path "
            "cannot be re-checked against it; not exported",
        ) from None
    route = _waypoints(r, source)
    _check_headings(r, source, _headings(route))
    altitudes = r.get("altitudes_m")
    try:
        checked = _check(scenario, route, altitudes)
    except ParameterError as e:
        raise fail(source, "altitudes_m", str(e)) from None
    whose = "the flown path's" if flown else "the route's"
    violations = [f"{whose} {v['message']}" for v in checked["violations"]]
    if violations and not allow_infeasible:
        _refuse(source, violations)
    km = definition["map"]["cell_km"]
    geo = definition["map"].get("geo_origin") is not None
    frame = GeoFrame(definition) if geo else None
    deviation = None
    kept_altitudes = None
    if path == "trajectory" and altitudes is not None:
        raise fail(source, "parameter `path` trajectory", "a 3D route (over [terrain]) exports "
                    "its lattice path only: choose lattice")  # fmt: skip
    if path == "lattice":
        if altitudes is not None and not every_point:
            keep = waypoint_indices_3d(route, altitudes, km)
        else:
            keep = waypoint_indices({"waypoints": route}, every_point)
        pts = [route[i] for i in keep]
        if altitudes is not None:
            kept_altitudes = [altitudes[i] for i in keep]
        points = [
            {"index": i, "x": route[i][0], "y": route[i][1], "turn_radius": None} for i in keep
        ]
        what = ("the flown path" if flown else "the lattice route") + (
            ", every point" if every_point else ", its turn points"
        )
    else:
        deviation = float(max_deviation_m)
        try:
            flyable = engine.trajectory_waypoints(scenario, route, deviation / (km * 1e3))
        except LimitError as e:
            raise fail(
                source, "parameter `max_deviation_m`", f"{max_deviation_m:g} m: {e}"
            ) from None
        except ParameterError as e:
            raise fail(source, "parameter `path` trajectory", str(e)) from None
        t = flyable["trajectory"]
        if every_point:
            fps = [{"point": p, "turn_radius": None} for p in t["points"]]
        else:
            fps = flyable["waypoints"]
        pts = [tuple(f["point"]) for f in fps]
        points = [{"index": k, "x": x, "y": y, "turn_radius": f["turn_radius"]}
                  for k, (f, (x, y)) in enumerate(zip(fps, pts, strict=True))]  # fmt: skip
        r_min = scenario.r_min_km / km
        violations += [
            f"the trajectory's waypoint {p['index']} rounds an arc of radius "
            f"{p['turn_radius'] * km:.3f} km, below R_min {scenario.r_min_km:.3f} km"
            for p in points
            if p["turn_radius"] is not None and p["turn_radius"] < r_min - 1e-9
        ]
        what = (f"the flyable trajectory ({t['source']}, arcs of at least R_min = "
                f"{scenario.r_min_km:.2f} km), " + ("every sampled point" if every_point else
                f"its arcs as waypoints at most {deviation:g} m outside them"))  # fmt: skip
        if t["kept_vertices"]:
            what += f"; lattice corners kept at waypoints {t['kept_vertices']}"
    exported = checked if pts == route else _check(scenario, pts, kept_altitudes)
    if path == "trajectory" or not violations:
        label = "the exported trajectory's" if path == "trajectory" else "the exported"
        violations += [f"{label} {v['message']}" for v in exported["violations"] if pts != route]
    headings = _headings(pts)
    for k, p in enumerate(points):
        p["heading_deg"] = headings[min(k, len(headings) - 1)]
    if kept_altitudes is not None:
        # the independent checker's heights above ground of the exported points
        for p, alt, agl in zip(points, kept_altitudes, exported["agl_m"], strict=True):
            p["alt_m"], p["agl_m"] = float(alt), float(agl)
    feasible = not violations
    if not feasible and not allow_infeasible:
        _refuse(source, violations)
    if feasible:
        verdict = "checked feasible against " + (
            "the world at the end of the flight" if flown else "its scenario"
        )
    else:
        more = f" (and {len(violations) - 1} more)" if len(violations) > 1 else ""
        verdict = f"NOT FEASIBLE, exported with --allow-infeasible: {violations[0]}{more}"
    margin = margin_text(definition)
    # the risk of the mission's line: the lattice route itself (its turn points lie on it), or
    # the exported trajectory
    measured = checked if path == "lattice" else exported
    risk = None
    if is_risk_mode(definition):
        risk = {"budget": risk_budget(definition),
                "budget_violations": measured["budget_violations"]}  # fmt: skip
    mission = Mission(
        scenario=definition, planner=planner, path=path, points=points,
        length_km=exported["length_km"], feasible=feasible, violations=violations,
        line=route if path == "lattice" else pts, max_deviation_m=deviation, note="",
        frame=frame, line_alt_m=altitudes if path == "lattice" else None,
        r_min_km=scenario.r_min_km, detection=measured["detection"],
        detection_by_radar=measured["detection_by_radar"], risk=risk,
    )  # fmt: skip
    said = detection_text(mission)
    mission.note = (f"antroute: {definition['name']} ({planner}), {what}; {margin}; "
                    + (f"{said}; " if said else "") + verdict)  # fmt: skip
    if frame is not None:
        for p in points:
            p["lat"], p["lon"] = _latlon(frame, p["x"], p["y"], source)
    return mission


def _latlon(frame: GeoFrame, x: float, y: float, source: str) -> tuple[float, float]:
    lat, lon = frame.to_latlon(x, y)
    if not (math.isfinite(lat) and math.isfinite(lon) and -90 <= lat <= 90 and -180 <= lon <= 180):
        raise fail(source, "waypoints", f"({x}, {y}) has no latitude and longitude ({lat}, {lon})")
    return lat, lon


def export(
    result: Any,
    fmt: str,
    out: str | os.PathLike[str],
    every_point: bool = False,
    *,
    path: str | None = None,
    max_deviation_m: float = DEFAULT_MAX_DEVIATION_M,
    allow_infeasible: bool = False,
    source: str | None = None,
    geo_origin: Sequence[float] | None = None,
    takeoff: bool = True,
    mission_end: str = "land",
) -> Mission:
    """Write ``result`` (a PlanResult or its JSON dict) in format ``fmt`` to ``out``.

    ``path`` is ``"lattice"`` or ``"trajectory"`` (default: the trajectory when the result has
    one that is clear, on a 2D route; else the lattice route); ``max_deviation_m`` bounds how
    far a trajectory waypoint lies outside its arc; ``allow_infeasible`` exports a route the
    checker refuses, marked so. ``source`` names the result in messages; ``geo_origin``
    (latitude, longitude) places a scenario that has no ``map.geo_origin`` for this export. The
    mission formats (``qgc-plan``, ``wpl``) start with a take-off item unless ``takeoff`` is
    false and end as ``mission_end`` says (one of :data:`MISSION_ENDS`: ``land`` at the target,
    ``rtl``, ``loiter`` over it, ``none``). Returns the exported :class:`Mission`.

    Examples
    --------
    >>> import antroute, tempfile, os
    >>> s = antroute.Scenario.from_toml(antroute.preset_toml("paper-threat-free").replace(
    ...     "[map]", "[map]\\ngeo_origin = [47.0, 8.0]"))
    >>> r = antroute.plan(s, seed=1, iterations=20, trajectory=True)
    >>> m = export(r, "wpl", os.path.join(tempfile.mkdtemp(), "m.waypoints"))
    >>> m.path, m.feasible
    ('trajectory', True)
    """
    check_options(fmt, mission_end)
    mission = prepare(
        result,
        source=source,
        path=path,
        every_point=every_point,
        max_deviation_m=max_deviation_m,
        allow_infeasible=allow_infeasible,
        geo_origin=geo_origin,
    )
    mission.takeoff, mission.end = bool(takeoff), mission_end
    text = WRITERS[fmt](mission)
    from antroute.io import atomic

    atomic.write_text(out, text)  # whole or not at all: a failed write keeps the old file
    return mission


def check_options(fmt: str, mission_end: str) -> None:
    """Refuse an unknown format or mission end, naming the parameter."""
    if fmt not in WRITERS:
        raise ExportError(
            f"parameter `fmt`: unknown format `{fmt}`; choose one of {', '.join(FORMATS)}"
        )
    if mission_end not in MISSION_ENDS:
        raise ExportError(
            f"parameter `mission_end`: must be one of {', '.join(MISSION_ENDS)}, "
            f"got {mission_end!r}"
        )
