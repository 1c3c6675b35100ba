"""Exports of a planned route to the formats ground-control software loads: QGroundControl
`.plan`, the `QGC WPL 110` text mission (Mission Planner, pymavlink), KML, GeoJSON (RFC 7946) and
CSV.

Nothing of a result is trusted as it is flown: its scenario is rebuilt from its own
`scenario_definition` through the engine (validated as `plan` validates a scenario), its headings
are recomputed from its waypoints, and the route and the path to export are re-checked by the
engine's independent checker. An infeasible route is refused unless `allow_infeasible`, and then
the mission says so. The path is the lattice route (its turn points, or every point) or the
flyable trajectory, whose arcs become waypoints that keep an autopilot flying straight legs
within `max_deviation_m` of the arcs."""

from __future__ import annotations

import csv
import io
import itertools
import json
import math
import os
import re
from dataclasses import dataclass, field
from typing import Any
from xml.sax.saxutils import escape

from antroute import _core
from antroute.geo import GeoFrame

FORMATS = ("qgc-plan", "wpl", "kml", "geojson", "csv")
PATHS = ("lattice", "trajectory")
#: Farthest a trajectory waypoint may lie from its arc, metres (`--max-deviation-m`).
DEFAULT_MAX_DEVIATION_M = 10.0
#: The range `--max-deviation-m` accepts, metres.
MAX_DEVIATION_RANGE_M = (0.1, 10_000.0)
#: MAVLink: MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_RELATIVE_ALT, fixed wing, PX4
NAV_WAYPOINT, FRAME_GLOBAL, FRAME_RELATIVE, FIXED_WING, PX4 = 16, 0, 3, 1, 12
#: MAVLink: MAV_FRAME_GLOBAL_TERRAIN_ALT (altitude above the terrain)
FRAME_TERRAIN = 10
#: A heading in the file may differ from the one its waypoints give by this much, degrees.
HEADING_TOLERANCE_DEG = 1e-6


class ExportError(ValueError):
    """The result cannot be exported: it is broken, tampered with, or its route is infeasible."""


@dataclass
class Mission:
    """What a writer writes: checked points in cell units, the scenario they were checked
    against, and the one line that says which path it is and whether it is feasible."""

    scenario: dict[str, Any]
    planner: str
    path: str
    #: index, x, y (cells), heading_deg, turn_radius (cells, None on straight segments)
    points: list[dict[str, Any]]
    #: the polyline drawn as the route (KML, GeoJSON): every lattice point, or every trajectory
    #: waypoint
    line: list[tuple[float, float]]
    length_km: float
    feasible: bool
    violations: list[str]
    max_deviation_m: float | None
    note: str
    frame: GeoFrame | None = field(default=None, repr=False)
    #: 3D routes: the altitude (m above sea level) of every point of `line`; each of `points`
    #: then also has `alt_m` and `agl_m` (m above the ground, by the independent checker)
    line_alt_m: list[float] | None = None


def _result_dict(result: Any) -> Any:
    return result.to_dict() if hasattr(result, "to_dict") else result


def _fail(source: str, fieldname: str, message: str) -> ExportError:
    return ExportError(f"{source}: {fieldname}: {message}" if fieldname else f"{source}: {message}")


def _is_number(v: Any) -> bool:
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


def _shown(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _waypoints(
    r: dict[str, Any], source: str, key: str = "waypoints", name: str | None = None
) -> list[tuple[float, float]]:
    """The points of ``r[key]``, checked; errors name the field ``name`` (default ``key``)."""
    name = name or key
    w = r.get(key)
    if not isinstance(w, list):
        got = "missing" if w is None else f"got {_shown(w)}"
        raise _fail(source, name, f"must be a list of [x, y] in cells; {got}")
    if len(w) < 2:
        raise _fail(source, name, f"a route needs at least 2 waypoints, got {len(w)}")
    out = []
    for i, p in enumerate(w):
        if not (isinstance(p, list) and len(p) == 2 and all(map(_is_number, p))):
            raise _fail(source, f"{name}[{i}]", f"must be [x, y], two numbers; got {_shown(p)}")
        x, y = float(p[0]), float(p[1])
        if not (math.isfinite(x) and math.isfinite(y)):
            raise _fail(source, f"{name}[{i}]", f"must be finite, got {_shown(p)}")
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
        got = "missing" if sd is None else f"got {type(sd).__name__} {_shown(sd)}"
        raise _fail(source, "scenario_definition", f"must be the scenario as a JSON object; {got}")
    events = f.get("events")
    if not isinstance(events, list):
        raise _fail(source, "flight.events", f"must be the list of the flight's events; got "
                    f"{_shown(events)}")  # fmt: skip
    radars, zones = sd.get("radar", []), sd.get("no_fly", [])
    for name, items in (("radar", radars), ("no_fly", zones), ("event", sd.get("event", []))):
        if not isinstance(items, list):
            raise _fail(source, f"scenario_definition.{name}", f"must be a list; got "
                        f"{_shown(items)}")  # fmt: skip
    taken = []
    added_radars, added_zones, removed = [], [], set()
    for i, record in enumerate(events):
        event = record.get("event") if isinstance(record, dict) else None
        at = f"flight.events[{i}].event"
        changes = [k for k in EVENT_CHANGES if isinstance(event, dict) and k in event]
        if len(changes) != 1:
            raise _fail(source, at, "must be the event as a JSON object with one of radar, "
                        f"remove_radar and no_fly; got {_shown(event)}")  # fmt: skip
        taken.append(event)
        change = changes[0]
        if change == "radar":
            added_radars.append(event["radar"])
        elif change == "no_fly":
            added_zones.append(event["no_fly"])
        else:
            k = event["remove_radar"]
            if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < len(radars):
                raise _fail(source, f"{at}.remove_radar", f"must name a radar of the scenario "
                            f"(0 to {len(radars) - 1}), got {_shown(k)}")  # fmt: skip
            removed.add(k)
    # the scenario's own events happened in the flight too: a file without one was changed
    for i, event in enumerate(sd.get("event", [])):
        if event not in taken:
            raise _fail(source, "flight.events", f"does not hold the scenario's event[{i}] "
                        f"({_shown(event)}); the file was changed")  # fmt: skip
    final = {k: v for k, v in sd.items() if k != "event"}
    final["radar"] = [x for k, x in enumerate(radars) if k not in removed] + added_radars
    final["no_fly"] = zones + added_zones
    return final


def _flight_result(r: dict[str, Any], source: str) -> dict[str, Any]:
    """A result of `antroute fly --json` as the plan result `prepare` exports: the flown path in
    the world at the end of the flight (`final_world`)."""
    f = r["flight"]
    if not isinstance(f, dict):
        raise _fail(source, "flight", f"must be the flight's record as a JSON object; got "
                    f"{_shown(f)}")  # fmt: skip
    status = f.get("status")
    if status not in ("arrived", "unavoidable"):
        raise _fail(source, "flight.status", f"the flight did not reach its target "
                    f"({_shown(status)}); only a flown mission is exported")  # fmt: skip
    flown = _waypoints(f, source, "flown_waypoints", "flight.flown_waypoints")
    return {
        "status": "found",
        "planner": r.get("planner"),
        "scenario": r.get("scenario"),
        "scenario_definition": final_world(r, source),
        "waypoints": [list(p) for p in flown],
        "headings_deg": _headings(flown),
        "flown": True,
    }


def _check_headings(r: dict[str, Any], source: str, headings: list[float]) -> None:
    """The file's `headings_deg` must be the headings of its own legs: a file whose headings were
    changed is refused (headings chose the exported turn points; they are recomputed now)."""
    h = r.get("headings_deg")
    if not isinstance(h, list) or len(h) != len(headings):
        got = "missing" if h is None else (f"{len(h)} values" if isinstance(h, list) else _shown(h))
        raise _fail(source, "headings_deg", f"must list one heading per leg ({len(headings)}); "
                    f"got {got}")  # fmt: skip
    for k, (given, actual) in enumerate(zip(h, headings, strict=True)):
        if not _is_number(given) or not math.isfinite(given):
            raise _fail(
                source, f"headings_deg[{k}]", f"must be a finite number, got {_shown(given)}"
            )
        off = abs((given - actual + 180.0) % 360.0 - 180.0)
        if off > HEADING_TOLERANCE_DEG:
            raise _fail(source, f"headings_deg[{k}]", f"{given:g} is not the heading of leg {k} "
                        f"from its waypoints ({actual:g}); the file was changed")  # fmt: skip


def _scenario(r: dict[str, Any], source: str) -> tuple[Any, dict[str, Any]]:
    """The result's scenario, rebuilt and validated by the engine, and its canonical JSON."""
    sd = r.get("scenario_definition")
    if not isinstance(sd, dict):
        got = "missing" if sd is None else f"got {type(sd).__name__} {_shown(sd)}"
        raise _fail(source, "scenario_definition", f"must be the scenario as a JSON object; {got}")
    bad = _first_non_finite(sd, "scenario_definition")
    if bad is not None:
        raise _fail(
            source, bad.split(" = ")[0], f"must be a finite number, got {bad.split(' = ')[1]}"
        )
    scenario = _core.Scenario.from_json(json.dumps(sd), f"{source}: scenario_definition")
    return scenario, json.loads(scenario.to_json())


def _headings(points: list[tuple[float, float]]) -> list[float]:
    return [
        math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 360.0
        for a, b in itertools.pairwise(points)
    ]


def _check(
    scenario: Any, points: list[tuple[float, float]], altitudes: list[float] | None = None
) -> dict[str, Any]:
    return json.loads(_core.check_route(scenario, points, altitudes))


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


def _escape_controls(text: str) -> str:
    """Control characters (and others no XML 1.0 document may hold) as visible \\x.. escapes."""
    return re.sub(
        "[\x00-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff]", lambda m: f"\\x{ord(m.group()):02x}", text
    )


def _refuse(source: str, violations: list[str]) -> None:
    more = f" (and {len(violations) - 1} more)" if len(violations) > 1 else ""
    raise ExportError(
        f"{source}: {violations[0]}{more}; refusing to export an infeasible route "
        "(--allow-infeasible exports it, marked as infeasible in the mission)"
    )


def prepare(
    result: Any,
    *,
    source: str | None = None,
    path: str | None = None,
    every_point: bool = False,
    max_deviation_m: float = DEFAULT_MAX_DEVIATION_M,
    allow_infeasible: bool = False,
) -> Mission:
    """Validate and re-check ``result`` (a PlanResult or its JSON dict) and choose the points to
    export; raises :class:`ExportError` naming ``source`` (the file) and the field."""
    r = _result_dict(result)
    if not isinstance(r, dict):
        raise _fail(
            source or "<result>", "", "not a result of `antroute plan --json` (not an object)"
        )
    source = source or str(r.get("scenario", "<result>"))
    if "flight" in r:
        r = _flight_result(r, source)
    flown = r.get("flown") is True
    if path is None:
        path = "trajectory" if r.get("trajectory") is not None else "lattice"
    if path not in PATHS:
        raise _fail(source, "--path", f"must be lattice or trajectory, got {path!r}")
    lo, hi = MAX_DEVIATION_RANGE_M
    if not (_is_number(max_deviation_m) and lo <= max_deviation_m <= hi):
        raise _fail(source, "--max-deviation-m", f"must be in [{lo:g}, {hi:g}] metres, got "
                    f"{max_deviation_m!r}")  # fmt: skip
    status = r.get("status")
    if status != "found":
        shown = "no_path" if status == "no_path" else _shown(status)
        raise _fail(source, "status", f"the result has no route to export ({shown})")
    planner = r.get("planner")
    if planner not in _core.PLANNERS:
        raise _fail(source, "planner", f"must be one of {', '.join(_core.PLANNERS)}, got "
                    f"{_shown(planner)}")  # fmt: skip
    try:
        scenario, definition = _scenario(r, source)
    except ExportError:
        raise
    except ValueError as e:
        if not flown:
            raise
        raise _fail(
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
    except _core.ParameterError as e:
        raise _fail(source, "altitudes_m", str(e)) from None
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
        raise _fail(source, "--path trajectory", "a 3D route (over [terrain]) exports its lattice "
                    "path only: use --path lattice")  # fmt: skip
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
            flown = json.loads(_core.trajectory_waypoints(scenario, route, deviation / (km * 1e3)))
        except _core.LimitError as e:
            raise _fail(source, "--max-deviation-m", f"{max_deviation_m:g} m: {e}") from None
        except _core.ParameterError as e:
            raise _fail(source, "--path trajectory", str(e)) from None
        t = flown["trajectory"]
        if every_point:
            fps = [{"point": p, "turn_radius": None} for p in t["points"]]
        else:
            fps = flown["waypoints"]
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
    note = f"antroute: {definition['name']} ({planner}), {what}; {verdict}"
    mission = Mission(
        scenario=definition, planner=planner, path=path, points=points,
        length_km=exported["length_km"], feasible=feasible, violations=violations,
        line=route if path == "lattice" else pts, max_deviation_m=deviation, note=note,
        frame=frame, line_alt_m=altitudes if path == "lattice" else None,
    )  # fmt: skip
    if frame is not None:
        for p in points:
            p["lat"], p["lon"] = _latlon(frame, p["x"], p["y"], source)
    return mission


def _latlon(frame: GeoFrame, x: float, y: float, source: str) -> tuple[float, float]:
    lat, lon = frame.to_latlon(x, y)
    if not (math.isfinite(lat) and math.isfinite(lon) and -90 <= lat <= 90 and -180 <= lon <= 180):
        raise _fail(source, "waypoints", f"({x}, {y}) has no latitude and longitude ({lat}, {lon})")
    return lat, lon


def _need_frame(m: Mission) -> GeoFrame:
    # without a geo origin, GeoFrame raises the message that names map.geo_origin
    return m.frame or GeoFrame(m.scenario)


def _acceptance_m(m: Mission) -> float:
    """MAVLink param 2, the acceptance radius: the deviation bound on a trajectory (an autopilot
    counting a waypoint reached a turn radius early would cut the arc), 0 (its default) else."""
    return m.max_deviation_m if m.max_deviation_m is not None else 0.0


def _radius_km(m: Mission, p: dict[str, Any]) -> float | None:
    r = p["turn_radius"]
    return None if r is None else r * m.scenario["map"]["cell_km"]


def _mav_frame(m: Mission, frame: GeoFrame) -> int:
    """The MAVLink frame of the mission's altitudes: a 3D route's are above sea level (frame 0),
    or above the terrain (frame 10) with `map.alt_reference = "terrain"`; a 2D route flies the
    cruise altitude in the frame `map.alt_reference` names."""
    if frame.alt_reference == "terrain":
        return FRAME_TERRAIN
    if m.line_alt_m is not None or frame.alt_reference == "amsl":
        return FRAME_GLOBAL
    return FRAME_RELATIVE


def _altitude(m: Mission, frame: GeoFrame, p: dict[str, Any]) -> float:
    """A waypoint's altitude in the mission's frame (`_mav_frame`)."""
    if "alt_m" not in p:
        return frame.cruise_alt_m
    return p["agl_m"] if frame.alt_reference == "terrain" else p["alt_m"]


def to_qgc_plan(m: Mission) -> str:
    """A QGroundControl `.plan` file: the mission, radar areas as exclusion circles and no-fly
    zones as exclusion polygons of its geofence; an `antroute` member says which path it is,
    whether it is feasible, and the turn radius at each item."""
    frame = _need_frame(m)
    s = m.scenario
    mav_frame = _mav_frame(m, frame)
    # QGroundControl's AltitudeMode: 1 relative, 2 AMSL, 4 terrain frame
    qgc_mode = {FRAME_RELATIVE: 1, FRAME_GLOBAL: 2, FRAME_TERRAIN: 4}[mav_frame]
    items = []
    for k, p in enumerate(m.points):
        alt = _altitude(m, frame, p)
        items.append(
            {"type": "SimpleItem", "command": NAV_WAYPOINT, "frame": mav_frame,
             "params": [0, _acceptance_m(m), 0, None, p["lat"], p["lon"], alt], "doJumpId": k + 1,
             "autoContinue": True, "Altitude": alt, "AltitudeMode": qgc_mode,
             "AMSLAltAboveTerrain": p.get("alt_m") if mav_frame == FRAME_TERRAIN else None}
        )  # fmt: skip
    circles = [
        {"circle": {"center": list(frame.to_latlon(*rd["center"])),
                    "radius": rd["radius"] * frame.cell_km * 1e3},
         "inclusion": False, "version": 1}
        for rd in s.get("radar", [])
    ]  # fmt: skip
    polygons = [
        {"polygon": [list(frame.to_latlon(x, y)) for x, y in z["polygon"]], "inclusion": False,
         "version": 1}
        for z in [*s.get("no_fly", []), *_raster_zones(s)]
    ]  # fmt: skip
    plan = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "antroute",
        "mission": {
            "version": 2,
            "firmwareType": PX4,
            "vehicleType": FIXED_WING,
            "cruiseSpeed": s["uav"]["speed_kmh"] / 3.6,
            "hoverSpeed": 0,
            "plannedHomePosition": [m.points[0]["lat"], m.points[0]["lon"], 0],
            "items": items,
        },
        "geoFence": {"version": 2, "circles": circles, "polygons": polygons},
        "rallyPoints": {"version": 2, "points": []},
        "antroute": {
            "path": m.path,
            "feasible": m.feasible,
            "note": m.note,
            "violations": m.violations,
            "max_deviation_m": m.max_deviation_m,
            "turn_radius_km": [_radius_km(m, p) for p in m.points],
        },
    }
    return json.dumps(plan, indent=2, allow_nan=False) + "\n"


def to_wpl(m: Mission) -> str:
    """The `QGC WPL 110` text mission: a `#` comment line (pymavlink reads it as the home item's
    comment) with the mission's note, home as item 0, then one waypoint per line, 12
    tab-separated fields (index, current, frame, command, p1-p4, lat, lon, alt, autocontinue)."""
    frame = _need_frame(m)
    mav_frame = _mav_frame(m, frame)
    lines = ["QGC WPL 110", "# " + _escape_controls(m.note)]
    home = m.points[0]
    fields = [0, 1, FRAME_GLOBAL, NAV_WAYPOINT, 0, 0, 0, 0]
    lines.append("\t".join(map(str, [*fields, f"{home['lat']:.8f}", f"{home['lon']:.8f}", 0, 1])))
    accept = f"{_acceptance_m(m):g}"
    for k, p in enumerate(m.points, 1):
        lines.append("\t".join(map(str, [k, 0, mav_frame, NAV_WAYPOINT, 0, accept, 0, 0,
                                         f"{p['lat']:.8f}", f"{p['lon']:.8f}",
                                         f"{_altitude(m, frame, p):g}", 1])))  # fmt: skip
    return "\n".join(lines) + "\n"


def _features(m: Mission, frame: GeoFrame) -> list[dict]:
    s = m.scenario
    route = [[lon, lat] for lat, lon in (frame.to_latlon(x, y) for x, y in m.line)]
    if m.line_alt_m is not None:  # RFC 7946 positions with a third element: metres AMSL
        route = [[*pos, alt] for pos, alt in zip(route, m.line_alt_m, strict=True)]
    feats = [{"type": "Feature", "geometry": {"type": "LineString", "coordinates": route},
              "properties": {"kind": "route", "path": m.path, "planner": m.planner,
                             "length_km": m.length_km, "feasible": m.feasible, "note": m.note,
                             "violations": m.violations,
                             "max_deviation_m": m.max_deviation_m}}]  # fmt: skip
    for p in m.points:
        position = [p["lon"], p["lat"]] + ([p["alt_m"]] if "alt_m" in p else [])
        props = {"kind": "waypoint", "index": p["index"], "heading_deg": p["heading_deg"],
                 "turn_radius_km": _radius_km(m, p)}  # fmt: skip
        if "agl_m" in p:
            props["agl_m"] = p["agl_m"]
        feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": position},
                      "properties": props})  # fmt: skip
    for i, rd in enumerate(s.get("radar", [])):
        ring = [[lon, lat] for lat, lon in frame.circle(*rd["center"], rd["radius"])]
        # RFC 7946: exterior rings counter-clockwise (the circle is drawn so)
        feats.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                      "properties": {"kind": "radar", "index": i,
                                     "radius_km": rd["radius"] * frame.cell_km}})  # fmt: skip
    for i, z in enumerate(s.get("no_fly", [])):
        ring = [[lon, lat] for lat, lon in (frame.to_latlon(x, y) for x, y in z["polygon"])]
        ring.append(ring[0])
        feats.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                      "properties": {"kind": "no_fly", "index": i}})  # fmt: skip
    for z in _raster_zones(s):
        ring = [[lon, lat] for lat, lon in (frame.to_latlon(x, y) for x, y in z["polygon"])]
        ring.append(ring[0])
        feats.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                      "properties": {"kind": "obstacles", "index": z["index"]}})  # fmt: skip
    return feats


def _raster_zones(s: dict[str, Any]) -> list[dict[str, Any]]:
    """The blocked cells of the `[[obstacles]]` layers as merged polygons (one per connected
    region, not per cell), each `{"polygon": [[x, y], ...], "index": layer}`."""
    if not s.get("obstacles"):
        return []
    from antroute.obstacles import obstacle_polygons

    return [{"polygon": ring, "index": k} for k, ring in obstacle_polygons(s)]


def to_geojson(m: Mission) -> str:
    """An RFC 7946 FeatureCollection ([longitude, latitude]) of the route, waypoints and threats;
    the route's properties (and a foreign member `antroute`) say which path it is and whether
    it is feasible, the waypoints' `turn_radius_km` the arc each rounds."""
    frame = _need_frame(m)
    fc = {"type": "FeatureCollection", "features": _features(m, frame),
          "antroute": {"path": m.path, "feasible": m.feasible, "note": m.note}}  # fmt: skip
    return json.dumps(fc, indent=1, allow_nan=False) + "\n"


def _xml(text: str) -> str:
    return escape(_escape_controls(text))


def to_kml(m: Mission) -> str:
    """KML: the route as a LineString (lon,lat,alt), the waypoints (with `turn_radius_km` as
    extended data), the radar areas and zones as polygons; the document's description is the
    mission's note."""
    frame = _need_frame(m)
    alt = frame.cruise_alt_m
    three_d = m.line_alt_m is not None
    # a 3D route's altitudes are above sea level: KML's absolute mode
    mode = "absolute" if three_d or frame.alt_reference == "amsl" else "relativeToGround"

    def coords(points: list) -> str:
        return " ".join(f"{lon:.8f},{lat:.8f},{a:g}" for lat, lon, a in points)

    line_alt = m.line_alt_m if m.line_alt_m is not None else [alt] * len(m.line)
    route = [(*frame.to_latlon(x, y), a) for (x, y), a in zip(m.line, line_alt, strict=True)]
    name = m.path + ("" if m.feasible else " (NOT FEASIBLE)")
    parts = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<kml xmlns="http://www.opengis.net/kml/2.2"><Document>',
        f"<name>{_xml(m.scenario['name'])} ({_xml(m.planner)})</name>",
        f"<description>{_xml(m.note)}</description>",
        '<Style id="threat"><LineStyle><color>ff555555</color></LineStyle>'
        "<PolyStyle><color>80888888</color></PolyStyle></Style>",
        '<Style id="route"><LineStyle><color>ffff7f00</color><width>3</width></LineStyle></Style>',
        f"<Placemark><name>{name}</name><styleUrl>#route</styleUrl><LineString>"
        f"<altitudeMode>{mode}</altitudeMode><coordinates>{coords(route)}</coordinates>"
        "</LineString></Placemark>",
    ]
    for p in m.points:
        radius = _radius_km(m, p)
        data = ("" if radius is None else '<ExtendedData><Data name="turn_radius_km"><value>'
                f"{radius:.6f}</value></Data></ExtendedData>")  # fmt: skip
        parts.append(f"<Placemark><name>WP {p['index']}</name>{data}<Point><altitudeMode>{mode}"
                     f"</altitudeMode><coordinates>{p['lon']:.8f},{p['lat']:.8f},"
                     f"{p.get('alt_m', alt):g}"
                     "</coordinates></Point></Placemark>")  # fmt: skip
    s = m.scenario
    zones = [(f"radar {i}", frame.circle(*rd["center"], rd["radius"]))
             for i, rd in enumerate(s.get("radar", []))]  # fmt: skip
    zones += [
        (f"no-fly {i}", [frame.to_latlon(x, y) for x, y in [*z["polygon"], z["polygon"][0]]])
        for i, z in enumerate(s.get("no_fly", []))
    ]
    zones += [
        (
            f"obstacles {z['index']}",
            [frame.to_latlon(x, y) for x, y in [*z["polygon"], z["polygon"][0]]],
        )
        for z in _raster_zones(s)
    ]
    for zname, ring in zones:
        parts.append(f"<Placemark><name>{zname}</name><styleUrl>#threat</styleUrl><Polygon>"
                     f"<outerBoundaryIs><LinearRing><coordinates>"
                     f"{coords([(lat, lon, 0) for lat, lon in ring])}</coordinates></LinearRing>"
                     "</outerBoundaryIs></Polygon></Placemark>")  # fmt: skip
    parts.append("</Document></kml>")
    return "\n".join(parts) + "\n"


CSV_COLUMNS = ["index", "x", "y", "x_km", "y_km", "lat", "lon", "alt_m", "agl_m", "heading_deg",
               "turn_radius_km", "path", "feasible", "note"]  # fmt: skip


def to_csv(m: Mission) -> str:
    """One row per waypoint: index, x, y (cells), x_km, y_km, lat, lon, alt_m and agl_m (3D
    routes: above sea level and above the ground; empty in 2D), heading_deg, turn_radius_km
    (empty on straight segments), path, feasible; the first row's `note` is the mission's note.
    Latitude and longitude are empty for a scenario without `map.geo_origin`."""
    km = m.scenario["map"]["cell_km"]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, lineterminator="\n")
    w.writeheader()
    for k, p in enumerate(m.points):
        row = {"index": p["index"], "x": p["x"], "y": p["y"], "x_km": p["x"] * km,
               "y_km": p["y"] * km, "lat": p.get("lat"), "lon": p.get("lon"),
               "alt_m": p.get("alt_m"), "agl_m": p.get("agl_m"),
               "heading_deg": p["heading_deg"], "turn_radius_km": _radius_km(m, p),
               "path": m.path, "feasible": str(m.feasible).lower(),
               "note": _escape_controls(m.note) if k == 0 else None}  # fmt: skip
        w.writerow({c: ("" if v is None else v) for c, v in row.items()})
    return buf.getvalue()


WRITERS = {"qgc-plan": to_qgc_plan, "wpl": to_wpl, "kml": to_kml, "geojson": to_geojson,
           "csv": to_csv}  # fmt: skip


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
) -> Mission:
    """Write ``result`` (a PlanResult or its JSON dict) in format ``fmt`` to ``out``.

    ``path`` is ``"lattice"`` or ``"trajectory"`` (default: the trajectory when the result has
    one); ``max_deviation_m`` bounds how far a trajectory waypoint lies outside its arc;
    ``allow_infeasible`` exports a route the checker refuses, marked so. ``source`` names the
    result in messages. Returns the exported :class:`Mission`.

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
    if fmt not in WRITERS:
        raise ExportError(f"--format: unknown format `{fmt}`; choose one of {', '.join(FORMATS)}")
    mission = prepare(
        result,
        source=source,
        path=path,
        every_point=every_point,
        max_deviation_m=max_deviation_m,
        allow_infeasible=allow_infeasible,
    )
    text = WRITERS[fmt](mission)
    with open(out, "w", encoding="utf-8") as f:
        f.write(text)
    return mission
