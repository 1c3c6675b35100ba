"""Elevation rasters onto the planning grid: the `[terrain] dem` key of a scenario.

Reads GeoTIFF and anything else GDAL reads (through rasterio, whose wheel bundles GDAL: ESRI
ASCII grids `.asc`, SRTM `.hgt`, ...), numpy `.npy` arrays of heights in metres (rows x
columns, row 0 at the south edge), and `.npz` archives laid out as matplotlib's sample DEMs
(`elevation` with `xmin`, `xmax`, `ymin`, `ymax` in degrees, row 0 at the north edge). The name
`sample:<file>` reads one of matplotlib's sample data files, such as
`sample:jacksboro_fault_dem.npz` (USGS, 3 arc-seconds), so that real terrain needs no download.

The result is the height at every grid point of the map, `heights[j, i]` at cell coordinates
`(origin_x + i, origin_y + j)` (row 0 at the south edge, as `result.pheromone`):

- with `map.geo_origin` and a geo-referenced raster, the raster is reprojected onto the map's
  local azimuthal equidistant frame (the one `antroute.api.geo` uses for exports) by
  `rasterio.warp.reproject`, bilinear;
- otherwise the raster's samples are taken as lying on the map's cells: sample [0, 0] (the
  south-west one) at `dem_origin` (cells, default the map's origin), samples `dem_cell_km` apart
  (default the map's cell size), and heights between samples are bilinear.

Every refusal is a `ScenarioError` that names the scenario file, the key and what is allowed:
a missing or unreadable file, a wrong shape, heights outside -500 to 9000 m, no-data samples
inside the map (with how many and where, unless `fill_nodata = true`), a raster that does not
cover the map (with the uncovered extent).
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from antroute.api import engine, inputs
from antroute.errors import ScenarioError, scenario_error

#: Heights a DEM may hold, in metres (the Dead Sea shore to above Everest): the core's rule.
HEIGHT_RANGE_M: tuple[float, float] = engine.HEIGHT_RANGE_M
#: The most samples read from a raster or array (8192 x 8192), checked before reading.
MAX_SAMPLES = 8192 * 8192
#: The largest DEM file read, in bytes.
MAX_FILE_BYTES = inputs.MAX_DATA_BYTES
SAMPLE_PREFIX = "sample:"
#: The most members of an .npz DEM read (its own 5 and room for more), and 1 KiB of the zip's
#: directory for each, checked from the zip's end record before the directory is read.
MAX_NPZ_MEMBERS = 64


def bilinear(grid: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Values of `grid` (rows x cols, row 0 south, point (i, j) at grid index (j, i)) at
    fractional grid coordinates, bilinear, clamped to the grid (the core's convention: the edge
    values continue beyond it). Infinite values stay infinite where any corner is."""
    rows, cols = grid.shape
    x = np.clip(np.asarray(x, dtype=float), 0, cols - 1)
    y = np.clip(np.asarray(y, dtype=float), 0, rows - 1)
    i0 = np.minimum(np.floor(x).astype(int), max(cols - 2, 0))
    j0 = np.minimum(np.floor(y).astype(int), max(rows - 2, 0))
    i1 = np.minimum(i0 + 1, cols - 1)
    j1 = np.minimum(j0 + 1, rows - 1)
    fx, fy = x - i0, y - j0
    a, b = grid[j0, i0], grid[j0, i1]
    c, d = grid[j1, i0], grid[j1, i1]
    with np.errstate(invalid="ignore"):
        low = a + (b - a) * fx
        high = c + (d - c) * fx
        out = low + (high - low) * fy
    corners_inf = ~np.isfinite(a) | ~np.isfinite(b) | ~np.isfinite(c) | ~np.isfinite(d)
    return np.where(corners_inf, np.inf, out)


@dataclass
class Grid:
    """The planning grid the DEM is put on (from the scenario's `[map]`)."""

    cols: int
    rows: int
    cell_km: float
    origin: tuple[float, float]
    geo_origin: tuple[float, float] | None = None

    @classmethod
    def of(cls, definition: dict[str, Any]) -> Grid:
        """The grid of a scenario's JSON definition (`Scenario.to_json()`)."""
        m = definition["map"]
        cols, rows = (int(c) for c in m["cells"])
        geo = m.get("geo_origin")
        # the JSON leaves a default origin out: the grid centred on (0, 0), as the core's
        # MapSpec::origin
        origin = m.get("origin") or (-(cols // 2), -(rows // 2))
        return cls(
            cols,
            rows,
            float(m["cell_km"]),
            (float(origin[0]), float(origin[1])),
            (float(geo[0]), float(geo[1])) if geo is not None else None,
        )


@dataclass
class Raster:
    """Samples (north row first, NaN where there is no data) and where they lie."""

    values: np.ndarray
    transform: Any = None  # an affine.Affine of the raster, for geo-referenced sources
    crs: Any = None
    #: placed on cells, only the samples the map needs are read: the whole raster's (rows,
    #: cols) and the (south-first row, column) of the part read's south-west sample
    shape: tuple[int, int] | None = None
    offset: tuple[int, int] = (0, 0)


def resolve(path: str, scenario_path: str | None) -> str:
    """The file a `dem` value names: `sample:<file>` from matplotlib's sample data, a relative
    path relative to the scenario file's folder."""
    if path.startswith(SAMPLE_PREFIX):
        import matplotlib

        return os.path.join(matplotlib.get_data_path(), "sample_data", path[len(SAMPLE_PREFIX) :])
    if os.path.isabs(path) or not scenario_path or not os.path.exists(scenario_path):
        return path
    return os.path.join(os.path.dirname(os.path.abspath(scenario_path)), path)


def load(
    path: str,
    grid: Grid,
    *,
    source: str,
    dem_origin: tuple[float, float] | None = None,
    dem_cell_km: float | None = None,
    fill_nodata: bool = False,
    field: str = "terrain.dem",
) -> np.ndarray:
    """The heights (m) at the grid's points from the DEM file `path` (already resolved), as a
    float64 array of shape (rows, cols), row 0 at the south edge. `source` names the scenario in
    errors."""
    check_file(path, source, field)

    def needed(shape: tuple[int, int], georeference: Any) -> tuple[int, int, int, int] | None:
        """The samples the map needs (south-first rows j0..j1, columns i0..i1, half-open), when
        no sample is filled from its neighbours (then None: all); `georeference` is the
        (transform, crs) of a geo-referenced raster, None for one without coordinates."""
        if fill_nodata:
            return None
        if grid.geo_origin is not None and georeference is not None:
            if dem_origin is not None or dem_cell_km is not None:
                return None  # refused below
            return _geo_window(grid, shape, georeference)
        *_, i0, j0 = _sample_grid(grid, shape, dem_origin, dem_cell_km, source)
        return int(j0.min()), int(j0.max()) + 2, int(i0.min()), int(i0.max()) + 2

    raster = _read(path, source, field, needed)
    if fill_nodata:
        raster.values = _filled(raster.values, source, field)
    georeferenced = raster.crs is not None and raster.transform is not None
    if grid.geo_origin is not None and georeferenced:
        if dem_origin is not None or dem_cell_km is not None:
            raise scenario_error(
                source,
                "terrain.dem_origin",
                "a geo-referenced DEM is placed by its "
                "own coordinates under map.geo_origin; remove dem_origin / dem_cell_km",
            )
        heights, covered = reproject(raster, grid)
    else:
        heights, covered = _on_cells(raster, grid, dem_origin, dem_cell_km, source)
    _check_covered(covered, grid, source, field)
    _check_nodata(heights, grid, source, field)
    lo, hi = HEIGHT_RANGE_M
    bad = (heights < lo) | (heights > hi)
    if bad.any():
        j, i = np.argwhere(bad)[0]
        raise scenario_error(
            source,
            field,
            f"heights must lie from {lo:g} to {hi:g} m; outside that at "
            f"{_points(int(bad.sum()))}, the first {heights[j, i]:g} m at cell "
            f"{_cell(grid, i, j)} (an undeclared no-data value?)",
        )
    return heights


def _points(n: int) -> str:
    return f"{n:,} grid point" + ("" if n == 1 else "s")


def _cell(grid: Grid, i: int, j: int) -> str:
    return f"[{grid.origin[0] + i:g}, {grid.origin[1] + j:g}]"


def check_file(path: str, source: str, field: str, what: str = "a DEM") -> None:
    """The file guard of `antroute.api.inputs`, its refusal naming the scenario and the key."""
    try:
        inputs.check(path, what, MAX_FILE_BYTES)
    except inputs.FileRefused as e:
        raise scenario_error(source, field, str(e)) from None
    except OSError as e:
        raise scenario_error(source, field, f"{path}: {e.strerror or e}") from None


def _check_shape(shape: tuple[int, ...], path: str, source: str, field: str) -> None:
    if len(shape) != 2 or min(shape) < 2:
        raise scenario_error(
            source,
            field,
            f"{path}: heights must be a 2-D grid of at least 2 x 2 "
            f"samples, got shape {tuple(shape)}",
        )
    if shape[0] * shape[1] > MAX_SAMPLES:
        raise scenario_error(
            source,
            field,
            f"{path}: {shape[0]} x {shape[1]} samples; at most {MAX_SAMPLES:,} (8192 x 8192)",
        )


def _as_heights(values: Any, path: str, source: str, field: str) -> np.ndarray:
    arr = np.asarray(values)
    if arr.dtype.kind not in "iuf":
        raise scenario_error(
            source, field, f"{path}: heights must be numbers, got dtype {arr.dtype}"
        )
    return arr.astype(np.float64, copy=False)


def _read(path: str, source: str, field: str, needed: Any = None) -> Raster:
    """The raster of `path`, its shape and type checked before its samples are read; of a
    raster only the part `needed(shape, georeference)` names is read (all when None)."""
    if path.endswith(".npy"):
        try:
            mm = np.load(path, mmap_mode="r", allow_pickle=False)
        except (OSError, ValueError, EOFError) as e:
            raise scenario_error(source, field, f"{path}: not a numpy .npy array ({e})") from None
        _check_shape(mm.shape, path, source, field)
        part = needed(mm.shape, None) if needed else None
        j0, j1, i0, i1 = part or (0, mm.shape[0], 0, mm.shape[1])
        # a .npy has row 0 at the south edge (as `result.pheromone`); rasters list north first
        values = np.array(_as_heights(mm[j0:j1, i0:i1], path, source, field)[::-1])
        return Raster(values, shape=mm.shape, offset=(j0, i0))
    if path.endswith(".npz"):
        return _read_npz(path, source, field)
    import warnings

    import rasterio
    from rasterio.errors import NotGeoreferencedWarning, RasterioError
    from rasterio.windows import Window

    try:
        # a raster without coordinates is placed on the cells: nothing to warn about
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            src = rasterio.open(path)
        with src:
            rows, cols = src.height, src.width
            _check_shape((rows, cols), path, source, field)
            kind = np.dtype(src.dtypes[0])
            if kind.kind not in "iuf":
                raise scenario_error(
                    source, field, f"{path}: heights must be numbers, got dtype {kind}"
                )
            crs = src.crs if src.crs else None
            transform = src.transform if crs is not None else None
            georeference = None if transform is None else (transform, crs)
            part = needed((rows, cols), georeference) if needed else None
            j0, j1, i0, i1 = part or (0, rows, 0, cols)
            # north-first rows: south-first rows j0..j1 are rows - j1 .. rows - j0
            window = Window(i0, rows - j1, i1 - i0, j1 - j0)
            if transform is not None:
                transform = src.window_transform(window)
            # one float64 array and the band's mask (RFC 15), not a masked array and its copies
            values = src.read(1, out_dtype=np.float64, window=window)
            values[src.read_masks(1, window=window) == 0] = np.nan
    except RasterioError as e:
        raise scenario_error(source, field, f"{path}: not a raster GDAL reads ({e})") from None
    return Raster(values, transform, crs, shape=(rows, cols), offset=(j0, i0))


def _npy_header(f: Any) -> tuple[tuple[int, ...], np.dtype]:
    """The shape and dtype an `.npy` stream declares, read from its header alone."""
    fmt = np.lib.format
    version = fmt.read_magic(f)
    if version == (1, 0):
        shape, _, dtype = fmt.read_array_header_1_0(f)
    elif version == (2, 0):
        shape, _, dtype = fmt.read_array_header_2_0(f)
    else:
        raise ValueError(f".npy format version {version[0]}.{version[1]}; 1.0 or 2.0 is read")
    return tuple(int(n) for n in shape), dtype


def _read_npz(path: str, source: str, field: str) -> Raster:
    """An `.npz` DEM, every member's shape and dtype checked from its header before a byte of
    its data is decompressed (an archive of a few MB may hold gigabytes of zeros)."""
    import zipfile

    keys = ("elevation", "xmin", "xmax", "ymin", "ymax")
    try:
        directory = inputs.zip_directory(path)
    except OSError as e:
        raise scenario_error(source, field, f"{path}: {e.strerror or e}") from None
    if directory is not None and (
        directory[0] > MAX_NPZ_MEMBERS or directory[1] > MAX_NPZ_MEMBERS * 1024
    ):
        raise scenario_error(
            source,
            field,
            f"{path}: {directory[0]:,} members in a {directory[1]:,}-byte directory; an .npz "
            f"DEM holds {', '.join(keys)}, and at most {MAX_NPZ_MEMBERS} members are read",
        )
    try:
        z = zipfile.ZipFile(path)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as e:
        raise scenario_error(source, field, f"{path}: not a numpy .npz archive ({e})") from None
    with z:
        members = {n.removesuffix(".npy"): n for n in z.namelist()}
        if not all(k in members for k in keys):
            raise scenario_error(
                source,
                field,
                f"{path}: an .npz DEM holds {', '.join(keys)} "
                f"(matplotlib's sample layout), got {', '.join(members) or 'nothing'}",
            )
        arrays = {}
        try:
            for k in keys:
                with z.open(members[k]) as f:
                    shape, dtype = _npy_header(f)
                if dtype.kind not in "iuf" or dtype.itemsize > 8:
                    raise scenario_error(
                        source, field, f"{path}: {k} must hold numbers, got dtype {dtype}"
                    )
                if k == "elevation":
                    _check_shape(shape, path, source, field)
                elif math.prod(shape) != 1:
                    raise scenario_error(
                        source, field, f"{path}: {k} must be one number, got shape {shape}"
                    )
                with z.open(members[k]) as f:
                    arrays[k] = np.lib.format.read_array(f, allow_pickle=False)
        except ScenarioError:
            raise
        except (OSError, ValueError, TypeError, EOFError, zipfile.BadZipFile) as e:
            raise scenario_error(source, field, f"{path}: not a readable .npz DEM ({e})") from None
    values = _as_heights(arrays["elevation"], path, source, field)
    x0, x1, y0, y1 = (float(arrays[k].reshape(())) for k in keys[1:])
    if not all(math.isfinite(v) for v in (x0, x1, y0, y1)) or x0 == x1 or y0 == y1:
        raise scenario_error(
            source,
            field,
            f"{path}: xmin, xmax, ymin, ymax must be finite degrees spanning the "
            f"raster, got {x0:g}, {x1:g}, {y0:g}, {y1:g}",
        )
    from rasterio.crs import CRS
    from rasterio.transform import from_bounds

    rows, cols = values.shape
    # matplotlib's sample: the first row is the north one (its 'ymin' is the larger latitude)
    north, south = max(y0, y1), min(y0, y1)
    transform = from_bounds(min(x0, x1), south, max(x0, x1), north, cols, rows)
    return Raster(values, transform, CRS.from_epsg(4326))


def _filled(values: np.ndarray, source: str, field: str) -> np.ndarray:
    missing = np.isnan(values)
    if not missing.any():
        return values
    if missing.all():
        raise scenario_error(source, field, "fill_nodata: the DEM has no data at all to fill from")
    from rasterio.fill import fillnodata

    size = max(values.shape)
    out = fillnodata(
        np.where(missing, 0.0, values),
        mask=(~missing).astype(np.uint8),
        max_search_distance=float(size),
    )
    return np.asarray(out, dtype=np.float64)


def _local_crs(grid: Grid) -> Any:
    """The map's local azimuthal equidistant frame (metres from `map.geo_origin`)."""
    from rasterio.crs import CRS

    lat0, lon0 = grid.geo_origin  # type: ignore[misc]
    return CRS.from_proj4(f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +x_0=0 +y_0=0 +ellps=WGS84")


def _geo_window(
    grid: Grid, shape: tuple[int, int], georeference: tuple[Any, Any]
) -> tuple[int, int, int, int] | None:
    """The samples of a geo-referenced raster of `shape` (its (transform, crs)) the map's
    reprojection reads (south-first rows j0..j1, columns i0..i1, half-open): the raster pixels
    under the outline of the map's cells, traced one point per cell, and a margin beyond it
    for GDAL's bilinear kernel, which reaches one destination cell beyond a cell's centre when
    the cells are larger than the pixels; None (all) when the outline does not project."""
    from pyproj import Transformer

    transform, crs = georeference
    cell_m = grid.cell_km * 1e3
    x0, y0 = grid.origin
    xs = (x0 - 0.5 + np.arange(grid.cols + 1)) * cell_m
    ys = (y0 - 0.5 + np.arange(grid.rows + 1)) * cell_m
    bx = np.concatenate([xs, xs, np.full(ys.size, xs[0]), np.full(ys.size, xs[-1])])
    by = np.concatenate([np.full(xs.size, ys[0]), np.full(xs.size, ys[-1]), ys, ys])
    sx, sy = Transformer.from_crs(_local_crs(grid), crs, always_xy=True).transform(bx, by)
    col, row = ~transform @ (np.asarray(sx), np.asarray(sy))
    if not (np.isfinite(col).all() and np.isfinite(row).all()):
        return None
    rows, cols = shape
    # pixels per cell along each side of the outline, the largest: the kernel's reach
    sides = np.cumsum([0, xs.size, xs.size, ys.size, ys.size])
    reach = max(
        float(np.hypot(np.diff(col[a:b]), np.diff(row[a:b])).max(initial=1.0))
        for a, b in itertools.pairwise(sides)
    )
    margin = 2 * math.ceil(reach) + 3
    c0 = int(max(0, min(cols, math.floor(col.min()) - margin)))
    c1 = int(max(0, min(cols, math.ceil(col.max()) + margin)))
    r0 = int(max(0, min(rows, math.floor(row.min()) - margin)))
    r1 = int(max(0, min(rows, math.ceil(row.max()) + margin)))
    if c1 - c0 < 2 or r1 - r0 < 2:
        return None  # the map lies off the raster: read it all, the coverage check says so
    return rows - r1, rows - r0, c0, c1


def reproject(
    raster: Raster, grid: Grid, resampling: str = "bilinear"
) -> tuple[np.ndarray, np.ndarray]:
    """Reprojection onto the grid's points (bilinear, or as `resampling` names a
    `rasterio.warp.Resampling`: obstacle masks take the nearest), and which points the raster
    covers."""
    from pyproj import Transformer
    from rasterio.transform import Affine
    from rasterio.warp import Resampling, reproject

    local = _local_crs(grid)
    cell_m = grid.cell_km * 1e3
    x0, y0 = grid.origin
    # pixel (c, r) of the north-up destination has its centre on grid point (c, rows - 1 - r)
    dst_transform = Affine(
        cell_m, 0.0, (x0 - 0.5) * cell_m, 0.0, -cell_m, (y0 + grid.rows - 0.5) * cell_m
    )
    dst = np.full((grid.rows, grid.cols), np.nan)
    reproject(
        source=raster.values,
        destination=dst,
        src_transform=raster.transform,
        src_crs=raster.crs,
        src_nodata=np.nan,
        dst_transform=dst_transform,
        dst_crs=local,
        dst_nodata=np.nan,
        resampling=Resampling[resampling],
        # GDAL's default approximates the transform to 1/8 of a source pixel, which shifts the
        # heights of steep terrain by metres; the grid is small enough to transform exactly
        tolerance=0.0,
    )
    # coverage: a grid point is covered if it lies within the raster's sample centres
    xs = (x0 + np.arange(grid.cols)) * cell_m
    ys = (y0 + np.arange(grid.rows)) * cell_m
    gx, gy = np.meshgrid(xs, ys)
    to_src = Transformer.from_crs(local, raster.crs, always_xy=True)
    sx, sy = to_src.transform(gx, gy)
    col, row = ~raster.transform @ (np.asarray(sx), np.asarray(sy))
    rows, cols = raster.values.shape
    eps = 1e-6
    covered = (col >= 0.5 - eps) & (col <= cols - 0.5 + eps)
    covered &= (row >= 0.5 - eps) & (row <= rows - 0.5 + eps)
    return dst[::-1].copy(), covered


def _sample_grid(
    grid: Grid,
    shape: tuple[int, int],
    dem_origin: tuple[float, float] | None,
    dem_cell_km: float | None,
    source: str,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Where the grid's points fall among a raster's samples of `shape` placed on the cells:
    which points it covers, their (clipped) sample column u and row v (south first), and the
    south-west sample i0, j0 of the square each lies in."""
    ox, oy = grid.origin if dem_origin is None else dem_origin
    for name, v in (("terrain.dem_origin", ox), ("terrain.dem_origin", oy)):
        if not math.isfinite(v):
            raise scenario_error(source, name, f"must be finite cell coordinates, got {v!r}")
    step = 1.0 if dem_cell_km is None else dem_cell_km / grid.cell_km
    rows, cols = shape
    u = (grid.origin[0] + np.arange(grid.cols) - ox) / step  # sample column of each grid column
    v = (grid.origin[1] + np.arange(grid.rows) - oy) / step
    eps = 1e-9
    cu = (u >= -eps) & (u <= cols - 1 + eps)
    cv = (v >= -eps) & (v <= rows - 1 + eps)
    covered = cv[:, None] & cu[None, :]
    u = np.clip(u, 0, cols - 1)
    v = np.clip(v, 0, rows - 1)
    i0 = np.minimum(np.floor(u).astype(np.int64), cols - 2)
    j0 = np.minimum(np.floor(v).astype(np.int64), rows - 2)
    return covered, u, v, i0, j0


def _on_cells(
    raster: Raster,
    grid: Grid,
    dem_origin: tuple[float, float] | None,
    dem_cell_km: float | None,
    source: str,
) -> tuple[np.ndarray, np.ndarray]:
    """Bilinear over samples placed on the map's cells, and which grid points they cover."""
    south_first = raster.values[::-1]
    shape = raster.shape or south_first.shape
    covered, u, v, i0, j0 = _sample_grid(grid, shape, dem_origin, dem_cell_km, source)
    fu = (u - i0)[None, :]
    fv = (v - j0)[:, None]
    # the samples read may be the part the map needs: index them from its south-west one
    jr, ir = j0 - raster.offset[0], i0 - raster.offset[1]
    a = south_first[np.ix_(jr, ir)]
    b = south_first[np.ix_(jr, ir + 1)]
    c = south_first[np.ix_(jr + 1, ir)]
    d = south_first[np.ix_(jr + 1, ir + 1)]
    # a weight of exactly 0 must not let a NaN neighbour in: blend only where it counts
    with np.errstate(invalid="ignore"):
        low = np.where(fu == 0, a, np.where(fu == 1, b, a * (1 - fu) + b * fu))
        high = np.where(fu == 0, c, np.where(fu == 1, d, c * (1 - fu) + d * fu))
        heights = np.where(fv == 0, low, np.where(fv == 1, high, low * (1 - fv) + high * fv))
    return heights, covered


def _check_covered(covered: np.ndarray, grid: Grid, source: str, field: str) -> None:
    if covered.all():
        return
    js, is_ = np.nonzero(~covered)
    raise scenario_error(
        source,
        field,
        f"the DEM does not cover the map: it misses {len(js):,} of its "
        f"{_points(covered.size)}, cells x "
        f"{grid.origin[0] + is_.min():g} to {grid.origin[0] + is_.max():g}, y "
        f"{grid.origin[1] + js.min():g} to {grid.origin[1] + js.max():g}",
    )


def _check_nodata(heights: np.ndarray, grid: Grid, source: str, field: str) -> None:
    missing = ~np.isfinite(heights)
    if not missing.any():
        return
    js, is_ = np.nonzero(missing)
    raise scenario_error(
        source,
        field,
        f"no data at {_points(len(js))} inside the map, cells x "
        f"{grid.origin[0] + is_.min():g} to {grid.origin[0] + is_.max():g}, y "
        f"{grid.origin[1] + js.min():g} to {grid.origin[1] + js.max():g}; set "
        "terrain.fill_nodata = true to fill them from their neighbours",
    )
