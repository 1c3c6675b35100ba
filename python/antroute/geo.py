"""Geography: cell coordinates to WGS-84 through a local east-north projection (azimuthal
equidistant, centred on the scenario's `map.geo_origin`), with pyproj."""

from __future__ import annotations

import json
from functools import lru_cache
from typing import Any


@lru_cache(maxsize=32)
def _transformers(lat0: float, lon0: float) -> tuple[Any, Any]:
    from pyproj import CRS, Transformer

    local = CRS.from_proj4(f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +x_0=0 +y_0=0 +ellps=WGS84")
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
            raise ValueError(
                f"{scenario['name']}: map.geo_origin: the scenario is not geo-referenced; add "
                "geo_origin = [latitude, longitude] to its [map] table for exports in degrees"
            )
        self.lat0, self.lon0 = m["geo_origin"]
        self.cell_km = m["cell_km"]
        self.cruise_alt_m = m.get("cruise_alt_m", 100.0)
        self.alt_reference = m.get("alt_reference", "relative")
        self._to_geo, self._from_geo = _transformers(self.lat0, self.lon0)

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


def _error(source: str, field: str, message: str) -> Exception:
    from antroute import ScenarioError

    return ScenarioError(f"{source}: {field}: {message}")


def _latlon(source: str, field: str, value: Any) -> tuple[float, float]:
    ok = isinstance(value, list | tuple) and len(value) == 2
    if not ok or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
        raise _error(source, field, f"must be [latitude, longitude] in degrees, got {value!r}")
    lat, lon = float(value[0]), float(value[1])
    if not (-90 <= lat <= 90 and -180 <= lon <= 180):
        raise _error(source, field, f"[{lat}, {lon}] is not a latitude and longitude")
    return lat, lon


def project_scenario(data: dict[str, Any], source: str) -> dict[str, Any]:
    """Replace the degree keys of a scenario dict by cell coordinates: `start_latlon` and
    `target_latlon` snap to the nearest cell, `[[radar]] center_latlon` + `radius_km` and
    `[[no_fly]] polygon_latlon` are projected exactly. Needs `map.geo_origin`."""
    data = json.loads(json.dumps(data))
    if not data.get("map", {}).get("geo_origin"):
        raise _error(source, "map.geo_origin", "needed to place keys given in degrees (*_latlon)")
    data["map"]["geo_origin"] = list(_latlon(source, "map.geo_origin", data["map"]["geo_origin"]))
    frame = GeoFrame({"name": source, "map": data["map"]})
    for key in ("start", "target"):
        if f"{key}_latlon" in data:
            if key in data:
                raise _error(source, key, f"give either {key} or {key}_latlon, not both")
            x, y = frame.from_latlon(*_latlon(source, f"{key}_latlon", data.pop(f"{key}_latlon")))
            data[key] = [round(x), round(y)]
    for i, radar in enumerate(data.get("radar", [])):
        if "center_latlon" in radar:
            c = _latlon(source, f"radar[{i}].center_latlon", radar.pop("center_latlon"))
            radar["center"] = list(frame.from_latlon(*c))
        if "radius_km" in radar:
            r = radar.pop("radius_km")
            if not isinstance(r, int | float) or isinstance(r, bool):
                raise _error(source, f"radar[{i}].radius_km", f"must be a number, got {r!r}")
            radar["radius"] = r / frame.cell_km
    for i, zone in enumerate(data.get("no_fly", [])):
        if "polygon_latlon" in zone:
            pts = zone.pop("polygon_latlon")
            zone["polygon"] = [
                list(frame.from_latlon(*_latlon(source, f"no_fly[{i}].polygon_latlon", p)))
                for p in (pts if isinstance(pts, list) else [])
            ]
    return data


def scenario_from_geojson(text: str, source: str) -> Any:
    """A scenario from a GeoJSON FeatureCollection: Points with a `role` of `start` or
    `target`, Points with a `radius_km` (radars), Polygons (no-fly zones). Settings go in a
    foreign member `antroute` with the TOML keys (`name`, `map`, `uav`, `threat`); without
    `map.geo_origin` the start is the origin, and without `map.cells` the map covers every
    feature with a margin of 4 cells."""
    from antroute import Scenario

    try:
        fc = json.loads(text)
    except json.JSONDecodeError as e:
        raise _error(f"{source}:{e.lineno}", "", f"not GeoJSON: {e.msg}") from None
    if not isinstance(fc, dict) or fc.get("type") != "FeatureCollection":
        raise _error(source, "type", "a scenario in GeoJSON is a FeatureCollection")
    settings = json.loads(json.dumps(fc.get("antroute", {})))
    data: dict[str, Any] = {"name": settings.pop("name", source.rsplit("/", 1)[-1]), **settings}
    data.setdefault("map", {}).setdefault("cell_km", 3.0)
    radars, zones = [], []
    for i, f in enumerate(fc.get("features", [])):
        geom, props = f.get("geometry") or {}, f.get("properties") or {}
        where = f"features[{i}]"
        if geom.get("type") == "Point":
            lon, lat = (geom.get("coordinates") or [None, None])[:2]
            role = props.get("role")
            if role in ("start", "target"):
                data[f"{role}_latlon"] = [lat, lon]
            elif "radius_km" in props:
                radars.append({"center_latlon": [lat, lon], "radius_km": props["radius_km"]})
            else:
                raise _error(source, where, "a Point needs role = start or target, or radius_km")
        elif geom.get("type") == "Polygon":
            ring = (geom.get("coordinates") or [[]])[0]
            if len(ring) > 1 and ring[0] == ring[-1]:
                ring = ring[:-1]
            zones.append({"polygon_latlon": [[lat, lon] for lon, lat, *_ in ring]})
        else:
            raise _error(source, f"{where}.geometry", "only Point and Polygon are understood")
    for key in ("start", "target"):
        if f"{key}_latlon" not in data:
            raise _error(source, key, f"no Point feature with role = {key}")
    data["radar"], data["no_fly"] = radars, zones
    m = data["map"]
    m.setdefault("geo_origin", data["start_latlon"])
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
        import math

        x0, y0 = math.floor(min(xs)) - 4, math.floor(min(ys)) - 4
        m["origin"] = [x0, y0]
        m["cells"] = [math.ceil(max(xs)) + 4 - x0 + 1, math.ceil(max(ys)) + 4 - y0 + 1]
    return Scenario.from_json(json.dumps(project_scenario(data, source)), source)
