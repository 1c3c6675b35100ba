"""A fleet's exports (`antroute plan` of a scenario with `[[member]]`): every member's route
re-checked as `antroute.io.export` re-checks one route, its clock (departure, speed, the time at
each waypoint) re-derived; then a mission file per member in a folder (QGroundControl `.plan`,
`QGC WPL 110`), or one KML, GeoJSON or CSV file of every member with the threats once."""

from __future__ import annotations

import json
import math
import os
import re
from collections.abc import Sequence
from typing import Any

from antroute.io.export import (
    DEFAULT_MAX_DEVIATION_M,
    ExportError,
    check_options,
    fail,
    is_number,
    prepare,
    result_dict,
    shown,
)
from antroute.io.writers import FLEET_WRITERS, WRITERS, MemberClock, Mission

#: The file a fleet's mission formats write per member, in the folder ``out``.
MEMBER_FILE_EXTENSIONS = {"qgc-plan": ".plan", "wpl": ".waypoints"}
#: A fleet member's time may differ from the one its route and speed give by this much, s.
TIME_TOLERANCE_S = 1e-6
#: The keys of a member's scenario that are its own; every other key is the fleet's one world.
MEMBER_KEYS = ("name", "description", "start", "target", "uav")


def is_fleet(result: Any) -> bool:
    """Whether ``result`` is a fleet's (a FleetResult, or its JSON: ``fleet`` and ``members``)."""
    r = result_dict(result)
    return isinstance(r, dict) and "fleet" in r and "members" in r


def member_file_names(names: Sequence[str]) -> list[str]:
    """A file name (without extension) for each member: its name with every character but
    ASCII letters, digits, ``-`` and ``_`` made ``_``; a name that another member's already
    took (ignoring case, as some file systems do) gets ``-2``, ``-3``, ... ."""
    taken: set[str] = set()
    out = []
    for name in names:
        safe = re.sub(r"[^A-Za-z0-9_-]", "_", name)
        stem, k = safe, 1
        while stem.casefold() in taken:
            k += 1
            stem = f"{safe}-{k}"
        taken.add(stem.casefold())
        out.append(stem)
    return out


def _fleet_parts(r: Any, source: str | None) -> tuple[str, dict[str, Any], list[dict[str, Any]]]:
    """The name of a fleet result's source, its ``fleet`` figures and its ``members``, checked
    for their shape (what the exports write of them); every member has a name, unique."""
    fleet, members = r.get("fleet"), r.get("members")
    named = isinstance(fleet, dict) and isinstance(fleet.get("scenario"), str)
    source = source or (fleet["scenario"] if named else "<result>")
    if not isinstance(fleet, dict):
        raise fail(source, "fleet", f"must be the fleet's figures as a JSON object; got "
                   f"{shown(fleet)}")  # fmt: skip
    if not isinstance(members, list) or not members:
        raise fail(source, "members", f"must be the list of the members' results; got "
                   f"{shown(members)}")  # fmt: skip
    seen: dict[str, int] = {}
    for i, m in enumerate(members):
        if not isinstance(m, dict):
            raise fail(source, f"members[{i}]", f"must be the member's result as a JSON object; "
                       f"got {shown(m)}")  # fmt: skip
        name = m.get("name")
        if not isinstance(name, str) or not name:
            raise fail(source, f"members[{i}].name", f"must be the member's name, a non-empty "
                       f"text; got {shown(name)}")  # fmt: skip
        if name in seen:
            raise fail(source, f"members[{i}].name", f"{name!r} is members[{seen[name]}]'s "
                       "name too; a fleet's members have names of their own")  # fmt: skip
        seen[name] = i
    for key in ("scenario", "planner"):
        if not isinstance(fleet.get(key), str):
            raise fail(source, f"fleet.{key}", f"must be a text, got {shown(fleet.get(key))}")
    for key in ("separation_violations", "arrival_violations"):
        n = fleet.get(key)
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise fail(source, f"fleet.{key}", f"must be a count, got {shown(n)}")
    separation = fleet.get("separation_km")
    if not (is_number(separation) and 0 <= separation < math.inf):
        raise fail(source, "fleet.separation_km", f"must be a distance >= 0 km, got "
                   f"{shown(separation)}")  # fmt: skip
    for key in ("cost_km", "arrival_spread_s"):
        if fleet.get(key) is not None and not is_number(fleet[key]):
            raise fail(source, f"fleet.{key}", f"must be null or a number, got {shown(fleet[key])}")
    _check_closest(fleet.get("closest"), seen, source)
    try:
        json.dumps(fleet, allow_nan=False)
    except (TypeError, ValueError):
        raise fail(source, "fleet", "must hold JSON numbers only (no NaN, no infinity)") from None
    return source, fleet, members


def _check_closest(closest: Any, names: dict[str, int], source: str) -> None:
    """``fleet.closest`` is None or where two of the members came closest: their names, the
    time, the distance and their two points."""
    if closest is None:
        return
    at = "fleet.closest"
    if not isinstance(closest, dict):
        raise fail(source, at, f"must be null or a JSON object; got {shown(closest)}")
    pair = closest.get("members")
    if not (isinstance(pair, list) and len(pair) == 2 and all(n in names for n in pair)):
        raise fail(source, f"{at}.members", f"must name two of the members; got {shown(pair)}")
    for key in ("time_s", "distance_km"):
        if not is_number(closest.get(key)):
            raise fail(source, f"{at}.{key}", f"must be a number, got {shown(closest.get(key))}")
    points = closest.get("points")
    pairs = isinstance(points, list) and len(points) == 2
    if not (pairs and all(isinstance(p, list) and len(p) == 2 and all(map(is_number, p))
                          for p in points)):  # fmt: skip
        raise fail(source, f"{at}.points", f"must be two [x, y] in cells; got {shown(points)}")


def _member_clock(m: dict[str, Any], mission: Mission, source: str) -> MemberClock:
    """A member's clock, its times re-derived: it leaves at ``departure_s`` and flies its route
    (straight legs, 3D where it has altitudes) at ``speed_kmh``, at most its UAV's speed; a
    ``time_s`` that is not what these give is refused."""
    departure, speed = m.get("departure_s"), m.get("speed_kmh")
    if not (is_number(departure) and math.isfinite(departure) and departure >= 0):
        raise fail(source, "departure_s", f"must be the member's departure, a finite number of "
                   f"seconds >= 0; got {shown(departure)}")  # fmt: skip
    top = mission.scenario["uav"]["speed_kmh"]
    if not (is_number(speed) and 0 < speed <= top):
        raise fail(source, "speed_kmh", f"must be the speed the member flies, in (0, {top:g}] "
                   f"km/h (its uav.speed_kmh); got {shown(speed)}")  # fmt: skip
    route, z = m["waypoints"], m.get("altitudes_m")
    km = mission.scenario["map"]["cell_km"]
    expected, flown = [float(departure)], 0.0
    for k in range(1, len(route)):
        dz = 0.0 if z is None else (z[k] - z[k - 1]) / 1e3
        flown += math.hypot((route[k][0] - route[k - 1][0]) * km,
                            (route[k][1] - route[k - 1][1]) * km, dz)  # fmt: skip
        expected.append(departure + flown / speed * 3600.0)
    given = m.get("time_s")
    if not isinstance(given, list) or len(given) != len(expected):
        got = f"{len(given)} values" if isinstance(given, list) else shown(given)
        raise fail(source, "time_s", f"must list the time at each waypoint ({len(expected)}), "
                   f"s from the fleet's start; got {got}")  # fmt: skip
    for k, (t, want) in enumerate(zip(given, expected, strict=True)):
        if not (is_number(t) and abs(t - want) <= TIME_TOLERANCE_S + 1e-12 * abs(want)):
            raise fail(source, f"time_s[{k}]", f"{shown(t)} s is not when the member reaches "
                       f"waypoint {k} leaving at {departure:g} s at {speed:g} km/h "
                       f"({want:.6f} s); the file was changed")  # fmt: skip
    return MemberClock(m["name"], float(departure), float(speed), [float(t) for t in given])


def _same_world(missions: list[Mission], source: str) -> None:
    """Every member's scenario is the first's but for the member's own keys (:data:`MEMBER_KEYS`):
    a fleet flies one map through one defence, which its one-file formats draw once."""
    world = {k: v for k, v in missions[0].scenario.items() if k not in MEMBER_KEYS}
    for i, m in enumerate(missions[1:], 1):
        own = {k: v for k, v in m.scenario.items() if k not in MEMBER_KEYS}
        if own != world:
            keys = sorted(k for k in {*own, *world} if own.get(k) != world.get(k))
            raise fail(source, f"members[{i}].scenario_definition", f"its {', '.join(keys)} "
                       "differ from members[0]'s; a fleet's members share one map and one "
                       "defence")  # fmt: skip


def _remeasured(missions: list[Mission], fleet: dict[str, Any], source: str) -> dict[str, Any]:
    """The fleet checker's figures of the members' re-checked routes at their re-derived times;
    a file whose own figures say otherwise was changed and is refused, naming the figure."""
    from antroute.api import engine

    routes = []
    for m in missions:
        km = m.scenario["map"]["cell_km"]
        z = m.line_alt_m or [0.0] * len(m.line)
        points = [(x * km, y * km, a / 1000.0) for (x, y), a in zip(m.line, z, strict=True)]
        routes.append((m.clock.name, points, list(m.clock.line_time_s)))
    window = fleet.get("arrival_window_s")
    measured = engine.check_fleet(routes, float(fleet["separation_km"]), window)
    for key in ("separation_violations", "arrival_violations"):
        if fleet[key] != measured[key]:
            raise fail(source, f"fleet.{key}", f"the file says {fleet[key]}, the fleet checker "
                       f"finds {measured[key]} in its members' routes and times: the file was "
                       "changed")  # fmt: skip
    return measured


def export_fleet(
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
) -> dict[str, Mission]:
    """Write a fleet's result (a FleetResult or its JSON dict) in format ``fmt``: ``qgc-plan``
    and ``wpl`` a file per member, ``NAME.plan`` or ``NAME.waypoints`` in the folder ``out``
    (created if missing; names made safe by :func:`member_file_names`), each flying the
    member's speed; ``kml``, ``geojson`` and ``csv`` one file ``out`` of every member, with its
    name and the time at every point (s from the fleet's start), and the threats once.

    Every member is re-checked as :func:`export` re-checks one route (errors name
    ``members[i] (NAME)``), its times re-derived from its departure and speed, and the fleet
    checker measures the separation and arrivals again (a file whose figures say otherwise is
    refused); a fleet in conflict is refused unless ``allow_infeasible``
    (then every mission says so). A fleet exports its lattice routes: its separation was
    checked along them in time. Nothing is written unless every member passes. The options
    are :func:`export`'s. Returns each member's :class:`Mission` by name.

    Examples
    --------
    >>> import antroute, tempfile, os
    >>> r = antroute.plan("fleet-four-threats", "prioritised")
    >>> out = os.path.join(tempfile.mkdtemp(), "missions")
    >>> sorted(export_fleet(r, "qgc-plan", out, geo_origin=(47.0, 8.0)))
    ['lead', 'wing-1', 'wing-2', 'wing-3']
    >>> sorted(os.listdir(out))
    ['lead.plan', 'wing-1.plan', 'wing-2.plan', 'wing-3.plan']
    """
    check_options(fmt, mission_end)
    r = result_dict(result)
    if not isinstance(r, dict):
        raise fail(source or "<result>", "", "not a fleet's result (not an object)")
    source, fleet, members = _fleet_parts(r, source)
    if path not in (None, "lattice"):
        raise fail(
            source,
            "parameter `path`",
            "a fleet exports its lattice routes, along which its separation was checked in "
            f"time; choose lattice, not {path!r}",
        )
    missions, names = [], [m["name"] for m in members]
    for i, m in enumerate(members):
        at = f"{source}: members[{i}] ({m['name']})"
        mission = prepare(m, source=at, path="lattice", every_point=every_point,
                          max_deviation_m=max_deviation_m, allow_infeasible=allow_infeasible,
                          geo_origin=geo_origin)  # fmt: skip
        mission.clock = clock = _member_clock(m, mission, at)
        for p in mission.points:
            p["time_s"] = clock.line_time_s[p["index"]]
        mission.note += (f"; member {clock.name} of the fleet {fleet['scenario']}: leaves at "
                         f"{clock.departure_s:g} s, flies at {clock.speed_kmh:g} km/h, arrives "
                         f"at {clock.line_time_s[-1]:.1f} s from the fleet's start")  # fmt: skip
        mission.takeoff, mission.end = bool(takeoff), mission_end
        missions.append(mission)
    _same_world(missions, source)
    measured = _remeasured(missions, fleet, source)
    conflicts = [f"{measured[k]} {what}" for k, what in (
        ("separation_violations", "pairs of members closer than the separation"),
        ("arrival_violations", "members arriving outside the window")) if measured[k]]  # fmt: skip
    if conflicts and not allow_infeasible:
        raise ExportError(f"{source}: fleet: {' and '.join(conflicts)}; refusing to export a "
                          "fleet in conflict (parameter `allow_infeasible` exports it, marked as "
                          "infeasible in every member's mission)")  # fmt: skip
    for mission in missions:
        if conflicts:
            mission.feasible = False
            mission.note += "; FLEET NOT FEASIBLE, exported with --allow-infeasible: " + (
                " and ".join(conflicts)
            )
    from antroute.io import atomic

    if fmt in FLEET_WRITERS:
        atomic.write_text(out, FLEET_WRITERS[fmt](missions, dict(fleet)))
        return dict(zip(names, missions, strict=True))
    if os.path.exists(out) and not os.path.isdir(out):
        raise fail(os.fspath(out), "", f"a fleet's {fmt} export is a folder of a file per "
                   "member, and this is a file; give a folder (created if missing)")  # fmt: skip
    texts = [WRITERS[fmt](m) for m in missions]  # all of them before any file is written
    os.makedirs(out, exist_ok=True)
    for stem, text in zip(member_file_names(names), texts, strict=True):
        atomic.write_text(os.path.join(out, stem + MEMBER_FILE_EXTENSIONS[fmt]), text)
    return dict(zip(names, missions, strict=True))
