"""The writers of `antroute.io.export`: one function per format ground-control software loads
(QGroundControl `.plan`, `QGC WPL 110`, KML, GeoJSON, CSV), each writing a checked `Mission`,
and a fleet's KML, GeoJSON and CSV (one file of every member's mission, built from the same
pieces). What a mission holds, and how a result becomes one (re-checked, never trusted), is
`antroute.io.export`'s; this module only writes."""

from __future__ import annotations

import csv
import io
import json
import re
from dataclasses import dataclass, field
from typing import Any
from xml.sax.saxutils import escape

from antroute.api.geo import GeoFrame

#: MAVLink: MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_RELATIVE_ALT, fixed wing, PX4
NAV_WAYPOINT, FRAME_GLOBAL, FRAME_RELATIVE, FIXED_WING, PX4 = 16, 0, 3, 1, 12
#: MAVLink: MAV_FRAME_GLOBAL_TERRAIN_ALT (altitude above the terrain)
FRAME_TERRAIN = 10
#: MAVLink: MAV_CMD_NAV_TAKEOFF, MAV_CMD_NAV_LAND, MAV_CMD_NAV_RETURN_TO_LAUNCH,
#: MAV_CMD_NAV_LOITER_UNLIM
NAV_TAKEOFF, NAV_LAND, NAV_RTL, NAV_LOITER_UNLIM = 22, 21, 20, 17
#: MAVLink: MAV_CMD_DO_CHANGE_SPEED, and its speed type airspeed (param 1)
DO_CHANGE_SPEED, SPEED_AIRSPEED = 178, 0
#: How a mission ends after its last waypoint (the target): land there, return to launch, loiter
#: over it on the tightest circle, or nothing (the autopilot's own end-of-mission behaviour).
MISSION_ENDS = ("land", "rtl", "loiter", "none")
#: The least pitch of a fixed-wing take-off, deg (MAV_CMD_NAV_TAKEOFF param 1).
TAKEOFF_PITCH_DEG = 15.0
#: The colours a fleet's members are drawn in, member k in colour k modulo their number: by the
#: map (`antroute.viz.map.plot_fleet`) and in KML alike. matplotlib's tab10 without its grey and
#: red, which the maps give the radars and the targets.
MEMBER_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
                  "#17becf")  # fmt: skip


@dataclass
class MemberClock:
    """A fleet member's clock: its name, when it leaves its start (s from the fleet's start),
    the speed it flies at (km/h, its `speed_kmh` or slower where the fleet retimed it) and the
    time at every point of its mission's `line` (s from the fleet's start). The separation the
    fleet was checked for holds only when every member keeps to its clock."""

    name: str
    departure_s: float
    speed_kmh: float
    line_time_s: list[float]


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
    #: a take-off item before the first waypoint, and how the mission ends (`MISSION_ENDS`):
    #: what QGroundControl and a MAVLink autopilot expect of a whole mission
    takeoff: bool = True
    end: str = "land"
    #: the scenario's turning radius, km: a loiter's circle
    r_min_km: float | None = None
    #: a fleet member's clock (each of `points` then also has `time_s`); None for one route
    clock: MemberClock | None = None
    #: the probability that `line` is detected, all radars and each (in radar order), by the
    #: independent checker (over terrain the 3D checker's, where the terrain lets a radar see
    #: the line); None where it is not computed
    detection: float | None = None
    detection_by_radar: list[float] | None = None
    #: risk mode (`[threat] mode = "risk"`): `budget` (the budget key the scenario sets and
    #: its value; empty for none) and `budget_violations` (the checker's, of `line`); None in
    #: forbid mode
    risk: dict[str, Any] | None = None

    def risk_properties(self) -> dict[str, Any]:
        """The mission's risk as properties of a file: `detection` and `detection_by_radar`
        (null where not computed), and in risk mode `mode`, `budget`, `budget_violations`."""
        props: dict[str, Any] = {
            "detection": self.detection,
            "detection_by_radar": self.detection_by_radar,
        }
        if self.risk is not None:
            props.update(mode="risk", **self.risk)
        return props

    def ground_m(self, k: int) -> float:
        """The ground's altitude above sea level under point ``k`` (0 for a flat scenario, whose
        altitudes are relative to home)."""
        p = self.points[k]
        return p["alt_m"] - p["agl_m"] if "alt_m" in p else 0.0


def escape_controls(text: str) -> str:
    """Control characters (and others no XML 1.0 document may hold) as visible \\x.. escapes."""
    return re.sub(
        "[\x00-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff]", lambda m: f"\\x{ord(m.group()):02x}", text
    )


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


def mission_items(m: Mission, frame: GeoFrame) -> list[tuple[int, list[Any], float | None]]:
    """The MAVLink items of the whole mission, as (command, params 1-7, the altitude in the
    mission's frame or None): a take-off at the start climbing to the first waypoint's
    altitude, a fleet member's speed (a change of airspeed to its clock's, which in still air is
    the ground speed its times assume), every waypoint, then the end (`Mission.end`): a landing
    at the target, a return to launch, an unlimited loiter over the target on the tightest
    circle (R_min), or none."""
    first, last = m.points[0], m.points[-1]
    items = []
    if m.takeoff:
        alt = _altitude(m, frame, first)
        items.append((NAV_TAKEOFF, [TAKEOFF_PITCH_DEG, 0, 0, None, first["lat"], first["lon"],
                                    alt], alt))  # fmt: skip
    if m.clock is not None:
        speed_ms = m.clock.speed_kmh / 3.6
        items.append((DO_CHANGE_SPEED, [SPEED_AIRSPEED, speed_ms, -1, 0, 0, 0, 0], None))
    for p in m.points:
        alt = _altitude(m, frame, p)
        items.append((NAV_WAYPOINT, [0, _acceptance_m(m), 0, None, p["lat"], p["lon"], alt], alt))
    if m.end == "land":
        # on the ground: the target's ground in an AMSL frame, 0 above home or the terrain
        alt = m.ground_m(len(m.points) - 1) if _mav_frame(m, frame) == FRAME_GLOBAL else 0.0
        items.append((NAV_LAND, [0, 0, 0, None, last["lat"], last["lon"], alt], alt))
    elif m.end == "rtl":
        items.append((NAV_RTL, [0, 0, 0, 0, 0, 0, 0], None))
    elif m.end == "loiter":
        alt = _altitude(m, frame, last)
        radius_m = (m.r_min_km or 0.0) * 1e3
        items.append((NAV_LOITER_UNLIM, [0, 0, radius_m, None, last["lat"], last["lon"], alt],
                      alt))  # fmt: skip
    return items


def fence_circles(m: Mission, frame: GeoFrame) -> list[tuple[tuple[float, float], float]]:
    """The radar areas as geofence circles ((lat, lon), radius m), each grown by its safety
    margin: the route keeps out of radius + margin, and so must the aircraft. No circle in risk
    mode, whose route may fly through the radar areas (a fence there would stop the mission)."""
    s = m.scenario
    if m.risk is not None:
        return []
    return [(frame.to_latlon(*rd["center"]),
             (rd["radius"] * frame.cell_km + _margin_km(s, rd)) * 1e3)
            for rd in s.get("radar", [])]  # fmt: skip


def fence_polygons(m: Mission, frame: GeoFrame) -> list[list[tuple[float, float]]]:
    """The no-fly zones (and raster obstacles) as geofence polygons in (lat, lon), each zone
    grown by its safety margin. The grown zone's rounded corners are drawn by chords inside the
    true arcs, so the fence never excludes airspace the route may use."""
    s = m.scenario
    out = []
    for z in [*s.get("no_fly", []), *_raster_zones(s)]:
        ring = z["polygon"]
        margin_cells = (_margin_km(s, z) if "index" not in z else 0.0) / frame.cell_km
        if margin_cells > 0:
            from shapely.geometry import Polygon

            grown = Polygon(ring).buffer(margin_cells, quad_segs=8)
            ring = list(grown.exterior.coords)[:-1]
        out.append([frame.to_latlon(x, y) for x, y in ring])
    return out


def to_qgc_plan(m: Mission) -> str:
    """A QGroundControl `.plan` file: the whole mission (a take-off, the waypoints, the end:
    `mission_items`), radar areas as exclusion circles and no-fly zones as exclusion polygons of
    its geofence, each grown by its margin (in risk mode no radar circle: the route may enter
    them); an `antroute` member says which path it is, whether it is feasible, the turn radius
    at each route waypoint, and its risk (:meth:`Mission.risk_properties`)."""
    frame = _need_frame(m)
    s = m.scenario
    mav_frame = _mav_frame(m, frame)
    # QGroundControl's AltitudeMode: 1 relative, 2 AMSL, 4 terrain frame
    qgc_mode = {FRAME_RELATIVE: 1, FRAME_GLOBAL: 2, FRAME_TERRAIN: 4}[mav_frame]
    items = []
    listed = mission_items(m, frame)
    for k, (command, params, alt) in enumerate(listed, 1):
        item = {"type": "SimpleItem", "command": command, "frame": mav_frame, "params": params,
                "doJumpId": k, "autoContinue": True}  # fmt: skip
        if alt is not None:
            amsl = alt + m.ground_m(0) if mav_frame == FRAME_TERRAIN else None
            item.update(Altitude=alt, AltitudeMode=qgc_mode, AMSLAltAboveTerrain=amsl)
        items.append(item)
    circles = [{"circle": {"center": list(c), "radius": r}, "inclusion": False, "version": 1}
               for c, r in fence_circles(m, frame)]  # fmt: skip
    polygons = [{"polygon": [list(v) for v in ring], "inclusion": False, "version": 1}
                for ring in fence_polygons(m, frame)]  # fmt: skip
    plan = {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "antroute",
        "mission": {
            "version": 2,
            "firmwareType": PX4,
            "vehicleType": FIXED_WING,
            "cruiseSpeed": (s["uav"]["speed_kmh"] if m.clock is None else m.clock.speed_kmh) / 3.6,
            "hoverSpeed": 0,
            "plannedHomePosition": [m.points[0]["lat"], m.points[0]["lon"], m.ground_m(0)],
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
            # per mission item: a route waypoint's arc radius, None elsewhere
            "turn_radius_km": _per_waypoint_item(listed, [_radius_km(m, p) for p in m.points]),
            **m.risk_properties(),
        },
    }
    if m.clock is not None:
        c = m.clock
        plan["antroute"].update(
            member=c.name, departure_s=c.departure_s, speed_kmh=c.speed_kmh,
            # per mission item: when a route waypoint is reached, s from the fleet's start
            time_s=_per_waypoint_item(listed, [p["time_s"] for p in m.points]),
        )  # fmt: skip
    return json.dumps(plan, indent=2, allow_nan=False) + "\n"


def _per_waypoint_item(items: list[tuple[int, list[Any], float | None]], values: list) -> list:
    """``values`` (one per route waypoint) laid out per mission item: None at the others."""
    at = iter(values)
    return [next(at) if command == NAV_WAYPOINT else None for command, _, _ in items]


def to_wpl(m: Mission) -> str:
    """The `QGC WPL 110` text mission: a `#` comment line (pymavlink reads it as the home item's
    comment) with the mission's note, home as item 0, then one waypoint per line, 12
    tab-separated fields (index, current, frame, command, p1-p4, lat, lon, alt, autocontinue)."""
    frame = _need_frame(m)
    mav_frame = _mav_frame(m, frame)
    lines = ["QGC WPL 110", "# " + escape_controls(m.note)]
    home = m.points[0]
    # home: the start, on the ground (its altitude above sea level; 0 on flat ground)
    fields = [0, 1, FRAME_GLOBAL, NAV_WAYPOINT, 0, 0, 0, 0]
    lines.append("\t".join(map(str, [*fields, f"{home['lat']:.8f}", f"{home['lon']:.8f}",
                                     f"{m.ground_m(0):g}", 1])))  # fmt: skip
    for k, (command, params, _) in enumerate(mission_items(m, frame), 1):
        p1, p2, p3, p4, lat, lon, alt = (0 if v is None else v for v in params)
        lines.append("\t".join(map(str, [k, 0, mav_frame, command, f"{p1:g}", f"{p2:g}",
                                         f"{p3:g}", f"{p4:g}", f"{lat:.8f}", f"{lon:.8f}",
                                         f"{alt:g}", 1])))  # fmt: skip
    return "\n".join(lines) + "\n"


def _margin_km(s: dict[str, Any], item: dict[str, Any]) -> float:
    """The safety margin kept outside a radar area or zone: its own or ``threat.margin_km``."""
    own = item.get("margin_km")
    return float(own if own is not None else s.get("threat", {}).get("margin_km", 0.0))


def route_features(m: Mission, frame: GeoFrame) -> list[dict]:
    """The GeoJSON features of a mission's route (a LineString) and of its waypoints (Points);
    a fleet member's each say which `member` and when (`time_s`: one per vertex of the route,
    one at a waypoint)."""
    route = [[lon, lat] for lat, lon in (frame.to_latlon(x, y) for x, y in m.line)]
    if m.line_alt_m is not None:  # RFC 7946 positions with a third element: metres AMSL
        route = [[*pos, alt] for pos, alt in zip(route, m.line_alt_m, strict=True)]
    feats = [{"type": "Feature", "geometry": {"type": "LineString", "coordinates": route},
              "properties": {"kind": "route", "path": m.path, "planner": m.planner,
                             "length_km": m.length_km, "feasible": m.feasible, "note": m.note,
                             "violations": m.violations,
                             "max_deviation_m": m.max_deviation_m,
                             **m.risk_properties()}}]  # fmt: skip
    if m.clock is not None:
        feats[0]["properties"].update(member=m.clock.name, time_s=m.clock.line_time_s)
    for p in m.points:
        position = [p["lon"], p["lat"]] + ([p["alt_m"]] if "alt_m" in p else [])
        props = {"kind": "waypoint", "index": p["index"], "heading_deg": p["heading_deg"],
                 "turn_radius_km": _radius_km(m, p)}  # fmt: skip
        if "agl_m" in p:
            props["agl_m"] = p["agl_m"]
        if m.clock is not None:
            props.update(member=m.clock.name, time_s=p["time_s"])
        feats.append({"type": "Feature", "geometry": {"type": "Point", "coordinates": position},
                      "properties": props})  # fmt: skip
    return feats


def threat_features(
    s: dict[str, Any], frame: GeoFrame, detection_by_radar: list[float] | None = None
) -> list[dict]:
    """The GeoJSON polygons of a scenario's radar areas, no-fly zones and obstacle layers; with
    ``detection_by_radar`` (one route's), each radar's `detection` of the route."""
    feats = []
    for i, rd in enumerate(s.get("radar", [])):
        ring = [[lon, lat] for lat, lon in frame.circle(*rd["center"], rd["radius"])]
        # RFC 7946: exterior rings counter-clockwise (the circle is drawn so)
        feats.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                      "properties": {"kind": "radar", "index": i,
                                     "radius_km": rd["radius"] * frame.cell_km,
                                     "margin_km": _margin_km(s, rd)}})  # fmt: skip
        if detection_by_radar is not None:
            feats[-1]["properties"]["detection"] = detection_by_radar[i]
    for i, z in enumerate(s.get("no_fly", [])):
        ring = [[lon, lat] for lat, lon in (frame.to_latlon(x, y) for x, y in z["polygon"])]
        ring.append(ring[0])
        feats.append({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [ring]},
                      "properties": {"kind": "no_fly", "index": i,
                                     "margin_km": _margin_km(s, z)}})  # fmt: skip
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
    from antroute.api.obstacles import obstacle_polygons

    return [{"polygon": ring, "index": k} for k, ring in obstacle_polygons(s)]


def to_geojson(m: Mission) -> str:
    """An RFC 7946 FeatureCollection ([longitude, latitude]) of the route, waypoints and threats;
    the route's properties (and a foreign member `antroute`) say which path it is, whether it
    is feasible and its risk (:meth:`Mission.risk_properties`), each radar's `detection` its
    own, and the waypoints' `turn_radius_km` the arc each rounds."""
    frame = _need_frame(m)
    features = route_features(m, frame) + threat_features(m.scenario, frame, m.detection_by_radar)
    fc = {"type": "FeatureCollection", "features": features,
          "antroute": {"path": m.path, "feasible": m.feasible, "note": m.note,
                       **m.risk_properties()}}  # fmt: skip
    return json.dumps(fc, indent=1, allow_nan=False) + "\n"


def _xml(text: str) -> str:
    return escape(escape_controls(text))


def _kml_mode(m: Mission, frame: GeoFrame) -> str:
    """KML's altitude mode of a mission: a 3D route's altitudes are above sea level (absolute),
    as a 2D route's are with `map.alt_reference = "amsl"`; else relative to the ground."""
    three_d = m.line_alt_m is not None
    return "absolute" if three_d or frame.alt_reference == "amsl" else "relativeToGround"


def _kml_coords(points: list) -> str:
    return " ".join(f"{lon:.8f},{lat:.8f},{a:g}" for lat, lon, a in points)


def _kml_head(name: str, note: str) -> list[str]:
    return [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<kml xmlns="http://www.opengis.net/kml/2.2"><Document>',
        f"<name>{name}</name>",
        f"<description>{_xml(note)}</description>",
        '<Style id="threat"><LineStyle><color>ff555555</color></LineStyle>'
        "<PolyStyle><color>80888888</color></PolyStyle></Style>",
    ]


def _kml_line_style(style: str, colour: str) -> str:
    """A KML style of a route's line in ``colour`` (KML's aabbggrr)."""
    line = f"<LineStyle><color>{colour}</color><width>3</width></LineStyle>"
    return f'<Style id="{style}">{line}</Style>'


def kml_route(m: Mission, frame: GeoFrame, style: str) -> list[str]:
    """The KML placemarks of a mission's route (a LineString in style ``style``) and of its
    waypoints (with `turn_radius_km`, and a fleet member's `time_s`, as extended data)."""
    alt = frame.cruise_alt_m
    mode = _kml_mode(m, frame)
    line_alt = m.line_alt_m if m.line_alt_m is not None else [alt] * len(m.line)
    route = [(*frame.to_latlon(x, y), a) for (x, y), a in zip(m.line, line_alt, strict=True)]
    name = m.path + ("" if m.feasible else " (NOT FEASIBLE)")
    parts = [
        f"<Placemark><name>{name}</name><styleUrl>#{style}</styleUrl>{_kml_risk(m)}<LineString>"
        f"<altitudeMode>{mode}</altitudeMode><coordinates>{_kml_coords(route)}</coordinates>"
        "</LineString></Placemark>",
    ]
    for p in m.points:
        radius = _radius_km(m, p)
        data = [] if radius is None else [("turn_radius_km", f"{radius:.6f}")]
        if m.clock is not None:
            data.append(("time_s", f"{p['time_s']:.3f}"))
        extended = _kml_data(data)
        parts.append(f"<Placemark><name>WP {p['index']}</name>{extended}<Point><altitudeMode>"
                     f"{mode}</altitudeMode><coordinates>{p['lon']:.8f},{p['lat']:.8f},"
                     f"{p.get('alt_m', alt):g}"
                     "</coordinates></Point></Placemark>")  # fmt: skip
    return parts


def _kml_data(data: list[tuple[str, str]]) -> str:
    """KML extended data: a `<Data>` per (name, value), or nothing."""
    if not data:
        return ""
    inner = "".join(f'<Data name="{k}"><value>{_xml(v)}</value></Data>' for k, v in data)
    return f"<ExtendedData>{inner}</ExtendedData>"


def _kml_risk(m: Mission) -> str:
    """A route's risk as KML extended data (:meth:`Mission.risk_properties`): `detection`
    ("not computed" where it is not), `detection_radar_K` per radar, and in risk mode `mode`,
    the budget key and `budget_violations`."""
    data = [("detection", "not computed" if m.detection is None else repr(m.detection))]
    data += [(f"detection_radar_{k}", repr(v)) for k, v in enumerate(m.detection_by_radar or [])]
    if m.risk is not None:
        data.append(("mode", "risk"))
        data += [(k, repr(v)) for k, v in m.risk["budget"].items()]
        data.append(("budget_violations", str(m.risk["budget_violations"])))
    return _kml_data(data)


def kml_threats(s: dict[str, Any], frame: GeoFrame) -> list[str]:
    """The KML placemarks of a scenario's radar areas, no-fly zones and obstacle layers."""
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
    return [f"<Placemark><name>{zname}</name><styleUrl>#threat</styleUrl><Polygon>"
            f"<outerBoundaryIs><LinearRing><coordinates>"
            f"{_kml_coords([(lat, lon, 0) for lat, lon in ring])}</coordinates></LinearRing>"
            "</outerBoundaryIs></Polygon></Placemark>" for zname, ring in zones]  # fmt: skip


def to_kml(m: Mission) -> str:
    """KML: the route as a LineString (lon,lat,alt, with its risk as extended data), the
    waypoints (with `turn_radius_km` as extended data), the radar areas and zones as polygons;
    the document's description is the mission's note."""
    frame = _need_frame(m)
    parts = [
        *_kml_head(f"{_xml(m.scenario['name'])} ({_xml(m.planner)})", m.note),
        _kml_line_style("route", "ffff7f00"),
        *kml_route(m, frame, "route"),
        *kml_threats(m.scenario, frame),
        "</Document></kml>",
    ]
    return "\n".join(parts) + "\n"


CSV_COLUMNS = ["index", "x", "y", "x_km", "y_km", "lat", "lon", "alt_m", "agl_m", "heading_deg",
               "turn_radius_km", "path", "feasible", "note"]  # fmt: skip


def csv_rows(m: Mission) -> list[dict[str, Any]]:
    """The rows of a mission's CSV (:data:`CSV_COLUMNS`), one per waypoint, None where empty."""
    km = m.scenario["map"]["cell_km"]
    return [{"index": p["index"], "x": p["x"], "y": p["y"], "x_km": p["x"] * km,
             "y_km": p["y"] * km, "lat": p.get("lat"), "lon": p.get("lon"),
             "alt_m": p.get("alt_m"), "agl_m": p.get("agl_m"),
             "heading_deg": p["heading_deg"], "turn_radius_km": _radius_km(m, p),
             "path": m.path, "feasible": str(m.feasible).lower(),
             "note": escape_controls(m.note) if k == 0 else None}
            for k, p in enumerate(m.points)]  # fmt: skip


def _csv(columns: list[str], rows: list[dict[str, Any]]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow({c: ("" if v is None else v) for c, v in row.items()})
    return buf.getvalue()


def to_csv(m: Mission) -> str:
    """One row per waypoint: index, x, y (cells), x_km, y_km, lat, lon, alt_m and agl_m (3D
    routes: above sea level and above the ground; empty in 2D), heading_deg, turn_radius_km
    (empty on straight segments), path, feasible; the first row's `note` is the mission's note.
    Latitude and longitude are empty for a scenario without `map.geo_origin`."""
    return _csv(CSV_COLUMNS, csv_rows(m))


WRITERS = {"qgc-plan": to_qgc_plan, "wpl": to_wpl, "kml": to_kml, "geojson": to_geojson,
           "csv": to_csv}  # fmt: skip

# A fleet's files of one piece: every member's mission (each with its clock) in one file, the
# threats once (the members share one world). Its mission formats (qgc-plan, wpl) are a file
# per member, written by WRITERS (`antroute.io.export.export_fleet`).


def _kml_colour(hex_rgb: str) -> str:
    """``#rrggbb`` as KML's opaque aabbggrr."""
    r, g, b = hex_rgb[1:3], hex_rgb[3:5], hex_rgb[5:7]
    return f"ff{b}{g}{r}"


def fleet_kml(missions: list[Mission], fleet: dict[str, Any]) -> str:
    """KML of a fleet: a `<Folder>` per member, named by it and described by its mission's note,
    holding its route (in the member's colour, :data:`MEMBER_COLOURS`) and waypoints (with
    `time_s`), then the threats once; the document is named by the fleet's scenario."""
    frame = _need_frame(missions[0])
    parts = _kml_head(f"{_xml(fleet['scenario'])} ({_xml(fleet['planner'])})", _fleet_note(fleet))
    parts += [_kml_line_style(f"member-{k}", _kml_colour(MEMBER_COLOURS[k % len(MEMBER_COLOURS)]))
              for k in range(len(missions))]  # fmt: skip
    for k, m in enumerate(missions):
        assert m.clock is not None
        parts += [f"<Folder><name>{_xml(m.clock.name)}</name>",
                  f"<description>{_xml(m.note)}</description>",
                  *kml_route(m, frame, f"member-{k}"), "</Folder>"]  # fmt: skip
    parts += [*kml_threats(missions[0].scenario, frame), "</Document></kml>"]
    return "\n".join(parts) + "\n"


def _fleet_note(fleet: dict[str, Any]) -> str:
    """One line of the fleet's figures: its cost, least separation and arrival spread."""
    parts = [f"antroute: fleet {fleet['scenario']} ({fleet['planner']})"]
    if fleet.get("cost_km") is not None:
        parts.append(f"cost {fleet['cost_km']:.3f} km ({fleet.get('objective', 'sum')} of the "
                     "lengths)")  # fmt: skip
    closest = fleet.get("closest")
    if closest is not None:
        a, b = closest["members"]
        parts.append(f"least separation {closest['distance_km']:.3f} km ({a} and {b} at "
                     f"{closest['time_s']:.1f} s), asked {fleet['separation_km']:g} km"
                     )  # fmt: skip
    if fleet.get("arrival_spread_s") is not None:
        parts.append(f"arrivals within {fleet['arrival_spread_s']:.1f} s")
    parts.append(f"{fleet['separation_violations']} separation and "
                 f"{fleet['arrival_violations']} arrival violations")  # fmt: skip
    return "; ".join(parts)


def fleet_geojson(missions: list[Mission], fleet: dict[str, Any]) -> str:
    """An RFC 7946 FeatureCollection of a fleet: every member's route and waypoints (each with
    `member` and `time_s`, :func:`route_features`), the threats once, and a foreign member
    `antroute` with the fleet's figures (`fleet`) and each member's path, verdict and note."""
    frame = _need_frame(missions[0])
    features = [f for m in missions for f in route_features(m, frame)]
    features += threat_features(missions[0].scenario, frame)
    members = [{"member": m.clock.name, "path": m.path, "feasible": m.feasible, "note": m.note}
               for m in missions if m.clock is not None]  # fmt: skip
    fc = {"type": "FeatureCollection", "features": features,
          "antroute": {"fleet": fleet, "note": _fleet_note(fleet), "members": members}}  # fmt: skip
    return json.dumps(fc, indent=1, allow_nan=False) + "\n"


#: A fleet's CSV: the single route's columns, with the member first and the time after the index.
FLEET_CSV_COLUMNS = ["member", CSV_COLUMNS[0], "time_s", *CSV_COLUMNS[1:]]


def fleet_csv(missions: list[Mission], fleet: dict[str, Any]) -> str:
    """One row per waypoint of every member (:data:`FLEET_CSV_COLUMNS`): its `member`, the
    single route's columns (:func:`csv_rows`; each member's first row holds its note) and
    `time_s`, s from the fleet's start."""
    rows = []
    for m in missions:
        assert m.clock is not None
        rows += [{"member": m.clock.name, "time_s": p["time_s"], **row}
                 for p, row in zip(m.points, csv_rows(m), strict=True)]  # fmt: skip
    return _csv(FLEET_CSV_COLUMNS, rows)


#: The formats a fleet writes as one file; the others are a file per member (:data:`WRITERS`).
FLEET_WRITERS = {"kml": fleet_kml, "geojson": fleet_geojson, "csv": fleet_csv}
