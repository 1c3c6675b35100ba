"""GIS layers in a scenario: `[[no_fly]] file = ...` (polygons) and `[[radar]] file = ...`
(points with a radius attribute), read through pyogrio (GDAL: GeoPackage, Shapefile, GeoJSON and
anything else OGR reads) and put on the planning grid before the core sees the scenario.

Each such entry becomes one `[[no_fly]]` polygon per polygon feature (a multi-polygon gives one
per part) or one `[[radar]]` per point feature, in the file's order, where the entry stood. A
layer with a CRS is projected with pyproj onto the map's local frame (`antroute.api.geo`, centred on
`map.geo_origin`, which it then needs); a layer without a CRS holds cell coordinates, as a raster
that is not geo-referenced does. Every refusal is a one-line `ScenarioError` naming the scenario
file, the entry's key and the layer file.
"""

from __future__ import annotations

import math
import os
import struct
from typing import Any

import numpy as np

from antroute import _core
from antroute.api.dem import check_file, resolve
from antroute.errors import scenario_error

#: The keys of a layer entry of each table, beside `file`; `radius_field` is required of radars.
KEYS = {
    "no_fly": ("file", "layer", "where", "name_field"),
    "radar": ("file", "layer", "where", "name_field", "radius_field", "height_field"),
}
#: The WKB geometry type codes by name (ISO 19125), for the geometries a layer may hold.
WKB_TYPES = {
    1: "Point",
    2: "LineString",
    3: "Polygon",
    4: "MultiPoint",
    5: "MultiLineString",
    6: "MultiPolygon",
    7: "GeometryCollection",
}


def has_layers(data: dict[str, Any]) -> bool:
    """Whether a scenario's keys hold any `[[no_fly]]` or `[[radar]]` entry with `file`."""
    return any(
        isinstance(entry, dict) and "file" in entry
        for table in KEYS
        if isinstance(data.get(table), list)
        for entry in data[table]
    )


def expand(
    data: dict[str, Any], source: str, notes: list[str], given: dict[str, str]
) -> dict[str, Any]:
    """The scenario's keys with every layer entry replaced by the zones or radars it reads, in
    cell coordinates; `given` receives, for each key made, the entry the user wrote (so that a
    core error on it names the file), `notes` a remark on what was simplified (holes)."""
    data = dict(data)
    frame = None
    for table in KEYS:
        entries = data.get(table)
        if not isinstance(entries, list):
            continue
        out: list[Any] = []
        for i, entry in enumerate(entries):
            if not (isinstance(entry, dict) and "file" in entry):
                out.append(entry)
                continue
            field = f"{table}[{i}]"
            spec = _spec(entry, table, field, source)
            path = resolve(spec["file"], source)
            check_file(path, source, f"{field}.file", "a GIS layer")
            layer = _read(path, spec, table, field, source)
            if layer.crs is not None and frame is None:
                frame = _frame(data, source, f"{field}.file", path, layer.crs)
            made = (_radars if table == "radar" else _zones)(
                layer, spec, field, path, source, data, notes, frame
            )
            inside, span = _on_map(table, made, data)
            if not inside:
                what = "radars" if table == "radar" else "zones"
                notes.append(
                    f"{field}.file {spec['file']}: none of its {len(made)} {what} lies on the map; "
                    f"they span cells [{span[0]:.0f}, {span[1]:.0f}] to [{span[2]:.0f}, "
                    f"{span[3]:.0f}] (check the layer's CRS and map.geo_origin)"
                )
            for k, (fid, _) in enumerate(made):
                key = f"{table}[{len(out) + k}]"
                given[key] = f"{field}.file = {spec['file']!r}, feature {fid}"
            out += [item for _, item in made]
        data[table] = out
    return data


class _Layer:
    """The features of one layer: fids, geometries (WKB) and the fields asked for."""

    def __init__(self, fids, geometries, fields: dict[str, np.ndarray], crs: str | None):
        self.fids = [int(f) for f in fids]
        self.geometries = list(geometries)
        self.fields = fields
        self.crs = crs


def _spec(entry: dict[str, Any], table: str, field: str, source: str) -> dict[str, Any]:
    allowed = KEYS[table]
    for key in entry:
        if key not in allowed:
            raise scenario_error(
                source,
                f"{field}.{key}",
                f"not a key of a {table} layer entry (file = ...); allowed: {', '.join(allowed)}",
            )
    for key in allowed:
        value = entry.get(key)
        if value is not None and not isinstance(value, str):
            raise scenario_error(source, f"{field}.{key}", f"must be a string, got {value!r}")
    if table == "radar" and not entry.get("radius_field"):
        raise scenario_error(
            source,
            f"{field}.radius_field",
            "a radar layer names the attribute holding each radar's radius in km",
        )
    if not entry["file"]:
        raise scenario_error(source, f"{field}.file", "must name a GIS file, got ''")
    return entry


def _read(path: str, spec: dict[str, Any], table: str, field: str, source: str) -> _Layer:
    try:
        import pyogrio
        import pyogrio.raw
        from pyogrio.errors import DataLayerError, DataSourceError, FieldError
    except ImportError:
        raise scenario_error(
            source, f"{field}.file", "reading GIS layers needs pyogrio: pip install 'antroute[gis]'"
        ) from None
    layer = spec.get("layer")
    try:
        layers = [str(name) for name, _ in pyogrio.list_layers(path)]
    except (DataSourceError, DataLayerError) as e:
        raise scenario_error(
            source, f"{field}.file", f"{path}: not a GIS file OGR reads ({e})"
        ) from None
    if layer is not None and layer not in layers:
        raise scenario_error(
            source, f"{field}.layer", f"{path} has no layer {layer!r}; it has {', '.join(layers)}"
        )
    if layer is None and len(layers) > 1:
        raise scenario_error(
            source, f"{field}.layer", f"{path} has {len(layers)} layers; name one of "
            f"{', '.join(layers)}"
        )  # fmt: skip
    info = pyogrio.read_info(path, layer=layer)
    names = [str(f) for f in info["fields"]]
    for key in ("name_field", "radius_field", "height_field"):
        if spec.get(key) and spec[key] not in names:
            raise scenario_error(
                source,
                f"{field}.{key}",
                f"{path}: no attribute {spec[key]!r}; the layer has "
                + (", ".join(names) if names else "no attributes"),
            )
    most = _core.MAX_RADARS if table == "radar" else _core.MAX_NO_FLY_ZONES
    # every attribute is read: a driver filters on `where` only among the attributes it reads
    try:
        meta, fids, geometries, values = pyogrio.raw.read(
            path, layer=layer, where=spec.get("where"), return_fids=True, max_features=most + 1
        )
    except (DataLayerError, FieldError, DataSourceError) as e:
        raise scenario_error(
            source, f"{field}.where", f"{path}: OGR refused the filter ({_one_line(e)})"
        ) from None
    if len(fids) > most:  # read no further than one past the core's limit: bounded work
        what = "radars" if table == "radar" else "no-fly zones"
        raise scenario_error(
            source, f"{field}.file", f"{path}: more than {most:,} features; a scenario holds at "
            f"most {most:,} {what} (filter the layer with `where`)"
        )  # fmt: skip
    if len(fids) == 0:
        what = "no features" + (" pass the filter" if spec.get("where") else "")
        raise scenario_error(
            source, f"{field}.file", f"{path}: {what}; the entry would add nothing"
        )
    fields = dict(zip([str(f) for f in meta["fields"]], values, strict=True))
    return _Layer(fids, geometries, fields, meta.get("crs"))


def _one_line(e: Exception) -> str:
    return " ".join(str(e).split())


def _crs_name(crs: str) -> str:
    """A CRS as a message shows it: its code (EPSG:4326), or the name of one given as WKT."""
    if len(crs) <= 40:
        return crs
    from pyproj import CRS
    from pyproj.exceptions import CRSError

    try:
        return repr(CRS.from_user_input(crs).name)
    except CRSError:
        return repr(crs[:40] + "...")


def _frame(data: dict[str, Any], source: str, field: str, path: str, crs: str) -> Any:
    from antroute.api.geo import GeoFrame, parse_latlon

    m = data.get("map") if isinstance(data.get("map"), dict) else {}
    if not m.get("geo_origin"):
        raise scenario_error(
            source,
            field,
            f"{path}: its features are in {_crs_name(crs)}; map.geo_origin = [latitude, "
            "longitude] is needed to place them on the grid",
        )
    parse_latlon(source, "map.geo_origin", m["geo_origin"])
    cell_km = m.get("cell_km")
    if isinstance(cell_km, bool) or not isinstance(cell_km, int | float) or not cell_km > 0:
        raise scenario_error(
            source, "map.cell_km", "a positive number of km is needed to place layers"
        )
    return GeoFrame({"name": source, "map": m})


def _projector(frame: Any, crs: str | None, source: str, field: str, path: str):
    """A function of (x, y) arrays of feature `fid` in the layer's CRS to cell coordinates
    (identity without one). A coordinate outside the CRS's domain is refused: pyproj may map it
    somewhere finite (a point at 1e300 metres in EPSG:3857 lands on the North Pole), so each is
    projected back and must come back to where it was, or to the same place by a longitude's
    wrapping."""
    if crs is None:
        return lambda x, y, fid: (x, y)
    from pyproj import CRS, Transformer
    from pyproj.exceptions import CRSError, ProjError

    from antroute.api.geo import local_crs

    try:
        to_local = Transformer.from_crs(
            CRS.from_user_input(crs), local_crs(frame.lat0, frame.lon0), always_xy=True
        )
    except (CRSError, ProjError) as e:
        raise scenario_error(
            source,
            field,
            f"{path}: its CRS {_crs_name(crs)} cannot be projected onto the map ({_one_line(e)})",
        ) from None
    source_crs = CRS.from_user_input(crs)
    geodetic = source_crs.geodetic_crs or source_crs  # a CRS that projects has one
    to_geodetic = Transformer.from_crs(source_crs, geodetic, always_xy=True)
    geographic = source_crs.is_geographic
    scale = 1e3 * frame.cell_km

    def refuse(fid: int, x: float, y: float, why: str = "") -> Exception:
        return scenario_error(
            source,
            field,
            f"{path}: feature {fid}: [{_num(x)}, {_num(y)}] cannot be projected from "
            f"{_crs_name(crs)} onto the map{why}",
        )

    def project(x: np.ndarray, y: np.ndarray, fid: int) -> tuple[np.ndarray, np.ndarray]:
        try:
            ex, ey = to_local.transform(x, y, errcheck=True)
        except ProjError as e:
            raise scenario_error(
                source,
                field,
                f"{path}: feature {fid}: a coordinate cannot be projected from "
                f"{_crs_name(crs)} onto the map ({_one_line(e)})",
            ) from None
        ex, ey = np.asarray(ex, dtype=np.float64), np.asarray(ey, dtype=np.float64)
        bad = ~(np.isfinite(ex) & np.isfinite(ey))
        if bad.any():
            k = int(np.argmax(bad))
            raise refuse(fid, x[k], y[k])
        with np.errstate(all="ignore"):
            bx, by = to_local.transform(ex, ey, direction="INVERSE")
            bx, by = np.asarray(bx, dtype=np.float64), np.asarray(by, dtype=np.float64)
            close = np.isclose(bx, x, rtol=1e-7, atol=1e-7) & np.isclose(
                by, y, rtol=1e-7, atol=1e-7
            )
            if not close.all():
                # a longitude may wrap (x + 360 degrees, a Mercator x past the antimeridian) to
                # the same place on the map; a point that only reaches the map by collapsing
                # onto a pole (y = 1e300 in Mercator) is outside the CRS's domain
                rx, ry = to_local.transform(bx, by)
                same = np.isclose(rx, ex, rtol=1e-9, atol=1e-3) & np.isclose(
                    ry, ey, rtol=1e-9, atol=1e-3
                )
                _, lat = to_geodetic.transform(x, y)
                pole = ~(np.abs(np.asarray(lat, dtype=np.float64)) < 90 - 1e-9)
                close |= same & (~pole | (geographic & (by == y)))
        if not close.all():
            k = int(np.argmin(close))
            raise refuse(fid, x[k], y[k], " (outside the CRS's domain: it does not project back)")
        return ex / scale, ey / scale

    return project


def _num(v: Any) -> str:
    """A coordinate as the core's messages show one: `8`, `3.53`, `1e300`, `nan`."""
    v = float(v)
    if v.is_integer() and abs(v) < 1e16:
        return str(int(v))
    return repr(v).replace("e+", "e")


def _on_map(
    kind: str, items: list[tuple[int, dict[str, Any]]], data: dict[str, Any]
) -> tuple[bool, tuple[float, float, float, float]]:
    """Whether any zone's or radar's bounds meet the map's cells, and the bounds of them all."""
    m = data.get("map") if isinstance(data.get("map"), dict) else {}
    cells = m.get("cells")
    if not (isinstance(cells, list) and len(cells) == 2 and all(isinstance(c, int) for c in cells)):
        return True, (0.0, 0.0, 0.0, 0.0)  # the core refuses the map itself
    origin = m.get("origin")
    if not (isinstance(origin, list) and len(origin) == 2):
        origin = [-(cells[0] // 2), -(cells[1] // 2)]
    lo = [origin[0] - 0.5, origin[1] - 0.5]
    hi = [origin[0] + cells[0] - 0.5, origin[1] + cells[1] - 0.5]
    boxes = []
    for _, item in items:
        if kind == "radar":
            (cx, cy), r = item["center"], item["radius"]
            boxes.append((cx - r, cy - r, cx + r, cy + r))
        else:
            ring = np.asarray(item["polygon"])
            boxes.append((*ring.min(axis=0), *ring.max(axis=0)))
    b = np.asarray(boxes, dtype=np.float64)
    meets = (b[:, 2] >= lo[0]) & (b[:, 0] <= hi[0]) & (b[:, 3] >= lo[1]) & (b[:, 1] <= hi[1])
    span = (b[:, 0].min(), b[:, 1].min(), b[:, 2].max(), b[:, 3].max())
    return bool(meets.any()), span


def _zones(
    layer: _Layer,
    spec: dict[str, Any],
    field: str,
    path: str,
    source: str,
    data: dict[str, Any],
    notes: list[str],
    frame: Any,
) -> list[tuple[int, dict[str, Any]]]:
    """(fid, `[[no_fly]]` table) of each polygon of a polygon layer."""
    project = _projector(frame, layer.crs, source, f"{field}.file", path)
    names = _names(layer, spec, path)
    zones, holes = [], 0
    for k, blob in enumerate(layer.geometries):
        kind, parts = _parse(blob, source, f"{field}.file", path, layer.fids[k])
        if kind not in ("Polygon", "MultiPolygon"):
            raise scenario_error(
                source,
                f"{field}.file",
                f"{path}: feature {layer.fids[k]} is a {kind}; a no_fly layer holds polygons",
            )
        for n, rings in enumerate(parts):
            holes += len(rings) - 1
            rings = [r[:-1] if len(r) > 1 and (r[0] == r[-1]).all() else r for r in rings]
            ring = rings[0]
            # a ring that crosses itself encloses area the planners would count as free
            fault = _core.polygon_fault(ring.tolist(), [h.tolist() for h in rings[1:]])
            if fault is not None:
                part = f" part {n}" if len(parts) > 1 else ""
                crs = f" (in {_crs_name(layer.crs)})" if layer.crs is not None else ""
                raise scenario_error(
                    source, f"{field}.file", f"{path}: feature {layer.fids[k]}{part}{crs}: {fault}"
                )
            x, y = project(ring[:, 0], ring[:, 1], layer.fids[k])
            zone: dict[str, Any] = {"polygon": np.column_stack([x, y]).tolist()}
            zone["name"] = names[k] if len(parts) == 1 else f"{names[k]} part {n}"
            zones.append((layer.fids[k], zone))
    if holes:
        notes.append(
            f"{field}.file {spec['file']}: {holes} hole(s) of its polygons are flown as forbidden "
            "(a no-fly zone has no holes)"
        )
    return zones


def _radars(
    layer: _Layer,
    spec: dict[str, Any],
    field: str,
    path: str,
    source: str,
    data: dict[str, Any],
    notes: list[str],
    frame: Any,
) -> list[tuple[int, dict[str, Any]]]:
    """(fid, `[[radar]]` table) of each point of a point layer."""
    project = _projector(frame, layer.crs, source, f"{field}.file", path)
    cell_km = (data.get("map") or {}).get("cell_km", 3.0)
    names = _names(layer, spec, path)
    radius = _numbers(layer, spec, "radius_field", field, path, source, positive=True)
    height = _numbers(layer, spec, "height_field", field, path, source, positive=False)
    out = []
    for k, blob in enumerate(layer.geometries):
        kind, parts = _parse(blob, source, f"{field}.file", path, layer.fids[k])
        if kind not in ("Point", "MultiPoint"):
            raise scenario_error(
                source,
                f"{field}.file",
                f"{path}: feature {layer.fids[k]} is a {kind}; a radar layer holds points",
            )
        for n, point in enumerate(parts):
            x, y = project(point[:1, 0], point[:1, 1], layer.fids[k])
            radar: dict[str, Any] = {
                "center": [float(x[0]), float(y[0])],
                "radius": radius[k] / float(cell_km),
                "name": names[k] if len(parts) == 1 else f"{names[k]} part {n}",
            }
            if height is not None:
                radar["height_m"] = height[k]
            out.append((layer.fids[k], radar))
    return out


def _names(layer: _Layer, spec: dict[str, Any], path: str) -> list[str]:
    key = spec.get("name_field")
    if key:
        return [str(v) for v in layer.fields[key]]
    stem = os.path.splitext(os.path.basename(path))[0]
    return [f"{stem} {fid}" for fid in layer.fids]


def _numbers(
    layer: _Layer,
    spec: dict[str, Any],
    key: str,
    field: str,
    path: str,
    source: str,
    positive: bool,
) -> list[float] | None:
    name = spec.get(key)
    if not name:
        return None
    out = []
    for k, value in enumerate(layer.fields[name]):
        try:
            v = float(value)
        except (TypeError, ValueError):
            v = math.nan
        if not math.isfinite(v) or (positive and v <= 0):
            what = "a positive number of km" if positive else "a number of metres"
            raise scenario_error(
                source,
                f"{field}.{key}",
                f"{path}: {name} of feature {layer.fids[k]} must be {what}, got {_shown(value)}",
            )
        out.append(v)
    return out


def _shown(value: Any) -> str:
    """An attribute's value as the user would write it (numpy scalars as plain numbers)."""
    return repr(value.item() if isinstance(value, np.generic) else value)


def _parse(blob: Any, source: str, field: str, path: str, fid: int) -> tuple[str, list[Any]]:
    """The geometry type of a WKB blob and its parts: for (multi)polygons a list of polygons,
    each a list of rings (arrays of [x, y]); for (multi)points a list of 1 x 2 arrays."""
    if blob is None:
        raise scenario_error(source, field, f"{path}: feature {fid} has no geometry")
    try:
        kind, parts, _ = _geometry(memoryview(blob), 0)
    except (struct.error, IndexError, ValueError) as e:
        raise scenario_error(
            source, field, f"{path}: feature {fid}: unreadable geometry ({e})"
        ) from None
    if kind in ("Polygon", "MultiPolygon"):
        rings = [ring for polygon in parts for ring in polygon]
    elif kind in ("Point", "MultiPoint"):
        rings = parts
    else:
        return kind, parts
    # WKB writes an empty point as [NaN, NaN]
    if not rings or not all(len(r) and not np.isnan(r).all() for r in rings):
        raise scenario_error(source, field, f"{path}: feature {fid} has an empty geometry")
    for r in rings:
        bad = ~np.isfinite(r).all(axis=1)
        if bad.any():
            x, y = r[int(np.argmax(bad))]
            raise scenario_error(
                source,
                field,
                f"{path}: feature {fid}: [{_num(x)}, {_num(y)}] is not a coordinate (both must "
                "be finite numbers)",
            )
    return kind, parts


def _geometry(buf: memoryview, at: int) -> tuple[str, list[Any], int]:
    """One WKB geometry (ISO or extended, with Z and M read and dropped) from `buf[at:]`: its
    type name, parts (as `_parse`) and the offset after it."""
    order = "<" if buf[at] == 1 else ">"
    (code,) = struct.unpack_from(order + "I", buf, at + 1)
    at += 5
    dims = 2 + (code & 0x80000000 != 0) + (code & 0x40000000 != 0)
    if code & 0x20000000:  # an EWKB SRID
        at += 4
    code &= 0x0FFFFFFF
    dims += {1: 1, 2: 1, 3: 2}.get(code // 1000, 0)
    base = code % 1000
    kind = WKB_TYPES.get(base, f"geometry of WKB type {base}")

    def points(at: int) -> tuple[np.ndarray, int]:
        (n,) = struct.unpack_from(order + "I", buf, at)
        values = np.frombuffer(buf, dtype=order + "f8", count=n * dims, offset=at + 4)
        return values.reshape(n, dims)[:, :2], at + 4 + 8 * n * dims

    if base == 1:
        values = np.frombuffer(buf, dtype=order + "f8", count=dims, offset=at)
        return kind, [values[:2].reshape(1, 2)], at + 8 * dims
    if base == 3:
        (n,) = struct.unpack_from(order + "I", buf, at)
        at += 4
        rings = []
        for _ in range(n):
            ring, at = points(at)
            rings.append(ring)
        return kind, [rings] if rings else [], at
    if base in (4, 6):
        (n,) = struct.unpack_from(order + "I", buf, at)
        at += 4
        parts = []
        for _ in range(n):
            _, sub, at = _geometry(buf, at)
            parts += sub
        return kind, parts, at
    return kind, [None], at


__all__ = ["KEYS", "expand", "has_layers"]
