"""Exports of a planned route to the formats ground-control software loads: QGroundControl
`.plan`, the `QGC WPL 110` text mission (Mission Planner, pymavlink), KML, GeoJSON (RFC 7946) and
CSV. Waypoints are by default the points where the heading changes, plus start and target."""

from __future__ import annotations

import csv
import io
import json
import os
from typing import Any
from xml.sax.saxutils import escape

from antroute.geo import GeoFrame

FORMATS = ("qgc-plan", "wpl", "kml", "geojson", "csv")
#: MAVLink: MAV_CMD_NAV_WAYPOINT, MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_RELATIVE_ALT, fixed wing, PX4
NAV_WAYPOINT, FRAME_GLOBAL, FRAME_RELATIVE, FIXED_WING, PX4 = 16, 0, 3, 1, 12


def _result_dict(result: Any) -> dict[str, Any]:
    return result if isinstance(result, dict) else result.to_dict()


def waypoint_indices(result: dict[str, Any], every_point: bool = False) -> list[int]:
    """Indices of the exported waypoints: start, every heading change, target (or every point)."""
    n = len(result["waypoints"])
    if every_point or n <= 2:
        return list(range(n))
    h = result["headings_deg"]
    keep = [0] + [i for i in range(1, n - 1) if abs(h[i] - h[i - 1]) > 1e-9] + [n - 1]
    return keep


def _points(result: dict[str, Any], frame: GeoFrame | None, every_point: bool) -> list[dict]:
    out = []
    km = result["cell_km"]
    headings = result["headings_deg"]
    for i in waypoint_indices(result, every_point):
        x, y = result["waypoints"][i]
        lat, lon = frame.to_latlon(x, y) if frame else (None, None)
        heading = headings[min(i, len(headings) - 1)] if headings else None
        out.append({"index": i, "x": x, "y": y, "x_km": x * km, "y_km": y * km, "lat": lat,
                    "lon": lon, "heading_deg": heading})  # fmt: skip
    return out


def _need_route(result: dict[str, Any]) -> None:
    if result["status"] != "found":
        raise ValueError(f"{result['scenario']}: the result has no route to export (no_path)")


def to_qgc_plan(result: Any, every_point: bool = False) -> str:
    """A QGroundControl `.plan` file: the mission, radar areas as exclusion circles and no-fly
    zones as exclusion polygons of its geofence."""
    r = _result_dict(result)
    _need_route(r)
    s = r["scenario_definition"]
    frame = GeoFrame(s)
    alt = frame.cruise_alt_m
    mav_frame = FRAME_RELATIVE if frame.alt_reference == "relative" else FRAME_GLOBAL
    pts = _points(r, frame, every_point)
    items = [
        {"type": "SimpleItem", "command": NAV_WAYPOINT, "frame": mav_frame,
         "params": [0, 0, 0, None, p["lat"], p["lon"], alt], "doJumpId": k + 1,
         "autoContinue": True, "Altitude": alt,
         "AltitudeMode": 1 if mav_frame == FRAME_RELATIVE else 2, "AMSLAltAboveTerrain": None}
        for k, p in enumerate(pts)
    ]  # fmt: skip
    circles = [
        {"circle": {"center": list(frame.to_latlon(*rd["center"])),
                    "radius": rd["radius"] * frame.cell_km * 1e3},
         "inclusion": False, "version": 1}
        for rd in s.get("radar", [])
    ]  # fmt: skip
    polygons = [
        {"polygon": [list(frame.to_latlon(x, y)) for x, y in z["polygon"]], "inclusion": False,
         "version": 1}
        for z in s.get("no_fly", [])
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
            "plannedHomePosition": [pts[0]["lat"], pts[0]["lon"], 0],
            "items": items,
        },
        "geoFence": {"version": 2, "circles": circles, "polygons": polygons},
        "rallyPoints": {"version": 2, "points": []},
    }
    return json.dumps(plan, indent=2) + "\n"


def to_wpl(result: Any, every_point: bool = False) -> str:
    """The `QGC WPL 110` text mission: home as item 0, then one waypoint per line, 12
    tab-separated fields (index, current, frame, command, p1-p4, lat, lon, alt, autocontinue)."""
    r = _result_dict(result)
    _need_route(r)
    frame = GeoFrame(r["scenario_definition"])
    mav_frame = FRAME_RELATIVE if frame.alt_reference == "relative" else FRAME_GLOBAL
    pts = _points(r, frame, every_point)
    lines = ["QGC WPL 110"]
    home = pts[0]
    fields = [0, 1, FRAME_GLOBAL, NAV_WAYPOINT, 0, 0, 0, 0]
    lines.append("\t".join(map(str, [*fields, f"{home['lat']:.8f}", f"{home['lon']:.8f}", 0, 1])))
    for k, p in enumerate(pts, 1):
        lines.append("\t".join(map(str, [k, 0, mav_frame, NAV_WAYPOINT, 0, 0, 0, 0,
                                         f"{p['lat']:.8f}", f"{p['lon']:.8f}",
                                         frame.cruise_alt_m, 1])))  # fmt: skip
    return "\n".join(lines) + "\n"


def _features(r: dict[str, Any], frame: GeoFrame, every_point: bool) -> list[dict]:
    s = r["scenario_definition"]
    pts = _points(r, frame, every_point)
    route = [[lon, lat] for lat, lon in (frame.to_latlon(x, y) for x, y in r["waypoints"])]
    feats = [{"type": "Feature", "geometry": {"type": "LineString", "coordinates": route},
              "properties": {"kind": "route", "planner": r["planner"], "length_km": r["length_km"],
                             "feasible": r["feasible"]}}]  # fmt: skip
    for p in pts:
        feats.append({"type": "Feature",
                      "geometry": {"type": "Point", "coordinates": [p["lon"], p["lat"]]},
                      "properties": {"kind": "waypoint", "index": p["index"],
                                     "heading_deg": p["heading_deg"]}})  # fmt: skip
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
    return feats


def to_geojson(result: Any, every_point: bool = False) -> str:
    """An RFC 7946 FeatureCollection ([longitude, latitude]) of the route, waypoints and threats."""
    r = _result_dict(result)
    _need_route(r)
    frame = GeoFrame(r["scenario_definition"])
    fc = {"type": "FeatureCollection", "features": _features(r, frame, every_point)}
    return json.dumps(fc, indent=1) + "\n"


def to_kml(result: Any, every_point: bool = False) -> str:
    """KML: the route as a LineString (lon,lat,alt), the radar areas and zones as polygons."""
    r = _result_dict(result)
    _need_route(r)
    frame = GeoFrame(r["scenario_definition"])
    alt = frame.cruise_alt_m
    mode = "relativeToGround" if frame.alt_reference == "relative" else "absolute"

    def coords(points: list) -> str:
        return " ".join(f"{lon:.8f},{lat:.8f},{a:g}" for lat, lon, a in points)

    route = [(*frame.to_latlon(x, y), alt) for x, y in r["waypoints"]]
    parts = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<kml xmlns="http://www.opengis.net/kml/2.2"><Document>',
        f"<name>{escape(r['scenario'])} ({escape(r['planner'])})</name>",
        '<Style id="threat"><LineStyle><color>ff555555</color></LineStyle>'
        "<PolyStyle><color>80888888</color></PolyStyle></Style>",
        '<Style id="route"><LineStyle><color>ffff7f00</color><width>3</width></LineStyle></Style>',
        f"<Placemark><name>route</name><styleUrl>#route</styleUrl><LineString>"
        f"<altitudeMode>{mode}</altitudeMode><coordinates>{coords(route)}</coordinates>"
        "</LineString></Placemark>",
    ]
    for p in _points(r, frame, every_point):
        parts.append(f"<Placemark><name>WP {p['index']}</name><Point><altitudeMode>{mode}"
                     f"</altitudeMode><coordinates>{p['lon']:.8f},{p['lat']:.8f},{alt:g}"
                     "</coordinates></Point></Placemark>")  # fmt: skip
    s = r["scenario_definition"]
    zones = [(f"radar {i}", frame.circle(*rd["center"], rd["radius"]))
             for i, rd in enumerate(s.get("radar", []))]  # fmt: skip
    zones += [
        (f"no-fly {i}", [frame.to_latlon(x, y) for x, y in [*z["polygon"], z["polygon"][0]]])
        for i, z in enumerate(s.get("no_fly", []))
    ]
    for name, ring in zones:
        parts.append(f"<Placemark><name>{name}</name><styleUrl>#threat</styleUrl><Polygon>"
                     f"<outerBoundaryIs><LinearRing><coordinates>"
                     f"{coords([(lat, lon, 0) for lat, lon in ring])}</coordinates></LinearRing>"
                     "</outerBoundaryIs></Polygon></Placemark>")  # fmt: skip
    parts.append("</Document></kml>")
    return "\n".join(parts) + "\n"


def to_csv(result: Any, every_point: bool = False) -> str:
    """One row per waypoint: index, x, y (cells), x_km, y_km, lat, lon, heading_deg. Latitude and
    longitude are empty for a scenario without `map.geo_origin`."""
    r = _result_dict(result)
    _need_route(r)
    geo = r["scenario_definition"]["map"].get("geo_origin") is not None
    frame = GeoFrame(r["scenario_definition"]) if geo else None
    buf = io.StringIO()
    cols = ["index", "x", "y", "x_km", "y_km", "lat", "lon", "heading_deg"]
    w = csv.DictWriter(buf, fieldnames=cols, lineterminator="\n")
    w.writeheader()
    for p in _points(r, frame, every_point):
        w.writerow({k: ("" if p[k] is None else p[k]) for k in cols})
    return buf.getvalue()


WRITERS = {"qgc-plan": to_qgc_plan, "wpl": to_wpl, "kml": to_kml, "geojson": to_geojson,
           "csv": to_csv}  # fmt: skip


def export(result: Any, fmt: str, path: str | os.PathLike[str], every_point: bool = False) -> None:
    """Write ``result`` (a PlanResult or its JSON dict) in format ``fmt`` to ``path``."""
    if fmt not in WRITERS:
        raise ValueError(f"--format: unknown format `{fmt}`; choose one of {', '.join(FORMATS)}")
    text = WRITERS[fmt](result, every_point)
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)
