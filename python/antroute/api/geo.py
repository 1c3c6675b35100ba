"""Geography: cell coordinates to WGS-84 through a local east-north projection (azimuthal
equidistant, centred on the scenario's `map.geo_origin`), with pyproj."""

from __future__ import annotations

import json
from functools import lru_cache
from typing import Any

from antroute._core import Scenario
from antroute.errors import ScenarioError, scenario_error


def local_crs(lat0: float, lon0: float) -> Any:
    """The map's local east-north frame (metres): azimuthal equidistant about its geo_origin."""
    from pyproj import CRS

    return CRS.from_proj4(f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +x_0=0 +y_0=0 +ellps=WGS84")


@lru_cache(maxsize=32)
def transformers(lat0: float, lon0: float) -> tuple[Any, Any]:
    from pyproj import CRS, Transformer

    local = local_crs(lat0, lon0)
    wgs84 = CRS.from_epsg(4326)
    return (
        Transformer.from_crs(local, wgs84, always_xy=True),
        Transformer.from_crs(wgs84, local, always_xy=True),
    )


class GeoFrame:
    """The projection of one geo-referenced scenario (its JSON definition)."""

    def __init__(self, scenario: dict[str, Any]):
        m = scenario["map"]
        if m.get("geo_origin") is None:
            raise scenario_error(
                scenario["name"],
                "map.geo_origin",
                "the scenario is not geo-referenced; add "
                "geo_origin = [latitude, longitude] to its [map] table for exports in degrees, "
                "or place it for one export (antroute export --geo-origin LAT,LON)",
            )
        self.lat0, self.lon0 = m["geo_origin"]
        self.cell_km = m["cell_km"]
        self.cruise_alt_m = m.get("cruise_alt_m", 100.0)
        self.alt_reference = m.get("alt_reference", "relative")
        self._to_geo, self._from_geo = transformers(self.lat0, self.lon0)

    def to_latlon(self, x_cells: float, y_cells: float) -> tuple[float, float]:
        """[latitude, longitude] of a point in cell units."""
        lon, lat = self._to_geo.transform(
            x_cells * self.cell_km * 1e3, y_cells * self.cell_km * 1e3
        )
        return lat, lon

    def from_latlon(self, lat: float, lon: float) -> tuple[float, float]:
        """Cell units of a latitude and longitude."""
        x, y = self._from_geo.transform(lon, lat)
        return x / 1e3 / self.cell_km, y / 1e3 / self.cell_km

    def circle(self, cx: float, cy: float, r: float, n: int = 72) -> list[tuple[float, float]]:
        """A circle in cell units as a closed ring of [latitude, longitude]."""
        import math

        ring = [
            self.to_latlon(
                cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n)
            )
            for k in range(n)
        ]
        return [*ring, ring[0]]


#: Keys of a scenario file given in degrees instead of cells.
GEO_KEYS = ("start_latlon", "target_latlon", "center_latlon", "radius_km", "polygon_latlon")


def parse_latlon(source: str, field: str, value: Any) -> tuple[float, float]:
    ok = isinstance(value, list | tuple) and len(value) == 2
    if not ok or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        raise scenario_error(
            source, field, f"must be [latitude, longitude] in degrees, got {value!r}"
        )
    lat, lon = float(value[0]), float(value[1])
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise scenario_error(source, field, f"[{lat}, {lon}] is not a latitude and longitude")
    return lat, lon


def _number(source: str, field: str, value: Any, what: str) -> float:
    import math

    if isinstance(value, bool) or not isinstance(value, int | float):
        raise scenario_error(source, field, f"must be {what}, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or v <= 0:
        shown = repr(value) if isinstance(value, int) else _shown(v)
        raise scenario_error(source, field, f"must be {what}, got {shown}")
    return v


def _shown(v: float) -> str:
    """A number as the user would write it: 1e308, not its 309 digits."""
    return f"{v:g}" if abs(v) >= 1e16 or (v and abs(v) < 1e-4) else f"{v!r}"


def _table(source: str, field: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise scenario_error(source, field, f"must be a table of keys, got {type(value).__name__}")
    return value


def _tables(source: str, field: str, value: Any) -> list[dict[str, Any]]:
    if not isinstance(value, list):
        raise scenario_error(source, field, f"must be a list of tables, got {type(value).__name__}")
    return [_table(source, f"{field}[{i}]", v) for i, v in enumerate(value)]


def project_scenario(
    data: dict[str, Any],
    source: str,
    notes: list[str] | None = None,
    given: dict[str, str] | None = None,
) -> dict[str, Any]:
    """Replace the degree keys of a scenario dict by cell coordinates: `start_latlon` and
    `target_latlon` snap to the nearest cell (a remark with the distance moved is appended to
    ``notes``), `[[radar]] center_latlon` + `radius_km` and `[[no_fly]] polygon_latlon` are
    projected exactly. Needs `map.geo_origin`. Errors name the keys and values the user wrote;
    ``given`` receives, for every key made here, the key and value the user wrote instead."""
    given = {} if given is None else given
    import math

    data = json.loads(json.dumps(data))
    m = _table(source, "map", data.get("map", {}))
    if not m.get("geo_origin"):
        raise scenario_error(
            source, "map.geo_origin", "needed to place keys given in degrees (*_latlon)"
        )
    m["geo_origin"] = list(parse_latlon(source, "map.geo_origin", m["geo_origin"]))
    if "cell_km" not in m:
        raise scenario_error(source, "map.cell_km", "this required key is missing")
    _number(source, "map.cell_km", m["cell_km"], "a positive finite number of km")
    frame = GeoFrame({"name": source, "map": m})
    for key in ("start", "target"):
        if f"{key}_latlon" in data:
            if key in data:
                raise scenario_error(source, key, f"give either {key} or {key}_latlon, not both")
            lat, lon = parse_latlon(source, f"{key}_latlon", data.pop(f"{key}_latlon"))
            x, y = frame.from_latlon(lat, lon)
            if not (math.isfinite(x) and math.isfinite(y)):
                raise scenario_error(source, f"{key}_latlon", f"[{lat}, {lon}] cannot be projected")
            cell = [round(x), round(y)]
            data[key] = cell
            given[key] = f"{key}_latlon = [{lat}, {lon}]"
            moved = math.hypot(x - cell[0], y - cell[1]) * frame.cell_km
            if notes is not None and moved > 1e-3:
                notes.append(
                    f"{key}_latlon [{lat:.6f}, {lon:.6f}] snapped to cell {cell}, "
                    f"{moved:.2f} km away"
                )
    for i, radar in enumerate(_tables(source, "radar", data.get("radar", []))):
        if "center_latlon" in radar:
            c = parse_latlon(source, f"radar[{i}].center_latlon", radar.pop("center_latlon"))
            radar["center"] = list(frame.from_latlon(*c))
            given[f"radar[{i}].center"] = f"radar[{i}].center_latlon = [{c[0]}, {c[1]}]"
        if "radius_km" in radar:
            if "radius" in radar:
                raise scenario_error(
                    source, f"radar[{i}]", "give either radius or radius_km, not both"
                )
            r = _number(
                source,
                f"radar[{i}].radius_km",
                radar.pop("radius_km"),
                "a positive finite number of km",
            )
            radar["radius"] = r / frame.cell_km
            given[f"radar[{i}].radius"] = f"radar[{i}].radius_km = {_shown(r)}"
    for i, zone in enumerate(_tables(source, "no_fly", data.get("no_fly", []))):
        if "polygon_latlon" in zone:
            pts = zone.pop("polygon_latlon")
            if not isinstance(pts, list):
                raise scenario_error(
                    source,
                    f"no_fly[{i}].polygon_latlon",
                    f"must be a list of [latitude, longitude], got {type(pts).__name__}",
                )
            given[f"no_fly[{i}].polygon"] = f"no_fly[{i}].polygon_latlon"
            zone["polygon"] = [
                list(
                    frame.from_latlon(*parse_latlon(source, f"no_fly[{i}].polygon_latlon[{k}]", p))
                )
                for k, p in enumerate(pts)
            ]
    return data


#: Deepest nesting of a GeoJSON scenario (a FeatureCollection of Polygons needs 6).
MAX_GEOJSON_DEPTH = 64


def _depth_ok(text: str, limit: int) -> bool:
    """Whether brackets in ``text`` (outside strings) nest at most ``limit`` deep."""
    depth, in_string, escaped = 0, False, False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            if depth > limit:
                return False
        elif ch in "]}":
            depth -= 1
    return True


def scenario_from_geojson(text: str, source: str) -> Any:
    """A scenario from a GeoJSON FeatureCollection: Points with a `role` of `start` or
    `target`, Points with a `radius_km` (radars), Polygons (no-fly zones). Settings go in a
    foreign member `antroute` with the TOML keys (`name`, `map`, `uav`, `threat`); without
    `map.geo_origin` the start is the origin, and without `map.cells` the map covers every
    feature with a margin of 4 cells."""
    import math

    if not _depth_ok(text, MAX_GEOJSON_DEPTH):
        raise scenario_error(
            source, "", f"nested deeper than {MAX_GEOJSON_DEPTH} levels: not a scenario"
        )
    try:
        fc = json.loads(text)
    except json.JSONDecodeError as e:
        raise scenario_error(f"{source}:{e.lineno}", "", f"not GeoJSON: {e.msg}") from None
    if not isinstance(fc, dict) or fc.get("type") != "FeatureCollection":
        raise scenario_error(source, "type", "a scenario in GeoJSON is a FeatureCollection")
    settings = json.loads(json.dumps(_table(source, "antroute", fc.get("antroute", {}))))
    name = settings.pop("name", source.rsplit("/", 1)[-1])
    if not isinstance(name, str):
        raise scenario_error(source, "antroute.name", f"must be a string, got {name!r}")
    data: dict[str, Any] = {"name": name, **settings}
    m = _table(source, "antroute.map", data.setdefault("map", {}))
    m.setdefault("cell_km", 3.0)
    _number(source, "antroute.map.cell_km", m["cell_km"], "a positive finite number of km")
    radars, zones = [], []
    features = fc.get("features", [])
    if not isinstance(features, list):
        raise scenario_error(source, "features", f"must be a list, got {type(features).__name__}")
    for i, f in enumerate(features):
        where = f"features[{i}]"
        f = _table(source, where, f)
        geom = _table(source, f"{where}.geometry", f.get("geometry") or {})
        props = _table(source, f"{where}.properties", f.get("properties") or {})
        coords = geom.get("coordinates")
        if geom.get("type") == "Point":
            if not isinstance(coords, list) or len(coords) not in (2, 3):
                raise scenario_error(
                    source, f"{where}.geometry.coordinates", "a Point has [longitude, latitude]"
                )
            lon, lat = coords[:2]
            role = props.get("role")
            if role in ("start", "target"):
                data[f"{role}_latlon"] = [lat, lon]
            elif "radius_km" in props:
                _number(
                    source,
                    f"{where}.properties.radius_km",
                    props["radius_km"],
                    "a positive finite number of km",
                )
                radars.append({"center_latlon": [lat, lon], "radius_km": props["radius_km"]})
            else:
                raise scenario_error(
                    source, where, "a Point needs role = start or target, or radius_km"
                )
        elif geom.get("type") == "Polygon":
            rings = coords if isinstance(coords, list) and coords else [[]]
            ring = rings[0] if isinstance(rings[0], list) else []
            if len(ring) > 1 and ring[0] == ring[-1]:
                ring = ring[:-1]
            points = []
            for k, p in enumerate(ring):
                if not isinstance(p, list) or len(p) not in (2, 3):
                    raise scenario_error(
                        source,
                        f"{where}.geometry.coordinates[0][{k}]",
                        f"must be [longitude, latitude], got {p!r}",
                    )
                points.append([p[1], p[0]])
            zones.append({"polygon_latlon": points})
        else:
            raise scenario_error(
                source, f"{where}.geometry", "only Point and Polygon are understood"
            )
    for key in ("start", "target"):
        if f"{key}_latlon" not in data:
            raise scenario_error(source, key, f"no Point feature with role = {key}")
    data["radar"], data["no_fly"] = radars, zones
    m.setdefault("geo_origin", data["start_latlon"])
    notes: list[str] = []
    if "cells" not in m:
        projected = project_scenario(data, source)
        xs = [projected["start"][0], projected["target"][0]]
        ys = [projected["start"][1], projected["target"][1]]
        for r in projected["radar"]:
            xs += [r["center"][0] - r["radius"], r["center"][0] + r["radius"]]
            ys += [r["center"][1] - r["radius"], r["center"][1] + r["radius"]]
        for z in projected["no_fly"]:
            xs += [p[0] for p in z["polygon"]]
            ys += [p[1] for p in z["polygon"]]
        if not all(math.isfinite(v) for v in xs + ys):
            raise scenario_error(source, "features", "a feature cannot be projected onto the map")
        x0, y0 = math.floor(min(xs)) - 4, math.floor(min(ys)) - 4
        m["origin"] = [x0, y0]
        m["cells"] = [math.ceil(max(xs)) + 4 - x0 + 1, math.ceil(max(ys)) + 4 - y0 + 1]
    given: dict[str, str] = {}
    projected = project_scenario(data, source, notes, given)
    return scenario_from_projected(projected, source, notes, given)


def _naming_made(e: Exception, given: dict[str, str]) -> Any:
    """Raise the core's error `e`, each whole zone or radar it mentions that was made from a key
    the user wrote (a GIS layer's feature) followed by that key: `is inside no_fly[0]
    (no_fly[0].file = 'zones.gpkg', feature 3)`."""
    import re

    text = str(e)
    for key, user in given.items():
        text = re.sub(re.escape(key) + r"(?![\d\[.])", f"{key} ({user})", text, count=1)
    if text == str(e):
        raise e
    err = ScenarioError(text)
    err.path, err.field = getattr(e, "path", None), getattr(e, "field", None)
    raise err from None


def scenario_from_projected(
    data: dict[str, Any], source: str, notes: list[str], given: dict[str, str] | None = None
) -> Any:
    """The core's scenario of a projected dict, with the loader's remarks (snapped places) kept
    in the scenario, so that every plan of it warns of them. An error on a key made from one in
    degrees names the key and value the user wrote, then the core's reason in cells."""
    if notes:
        data = {**data, "notes": [*data.get("notes", []), *notes]}
    try:
        return Scenario.from_json(json.dumps(data), source)
    except ScenarioError as e:
        field = e.field or ""
        user = next(
            (
                g
                for k, g in (given or {}).items()
                if field == k or field.startswith((k + ".", k + "["))
            ),
            None,
        )
        if user is None:
            return _naming_made(e, given or {})
        reason = str(e).split(": ", 1)[-1] if str(e).startswith(source) else str(e)
        err = ScenarioError(f"{source}: {user}: projected onto the grid, {reason}")
        err.path, err.field = source, user.split(" = ")[0]
        raise err from None
