"""Obstacle rasters onto the planning grid: the `[[obstacles]]` layers of a scenario.

Each layer names a `raster` file; what it blocks becomes one boolean per grid point of the map
(row 0 at the south edge), attached to the scenario with `Scenario.with_obstacle_cells`, where
the engine holds it as a bitmap. A blocked cell is the closed unit square centred on its grid
point, and no route may touch it. Files read:

- numpy `.npy` arrays of booleans (rows x columns, row 0 at the south edge, as for a DEM);
- MovingAI `.map` files (`type octile`, `height`, `width`, `map`, then rows, the first row
  the north one since MovingAI's y runs downward): `@ O T W` blocked, `. G S` free;
- GeoTIFF and anything else GDAL reads (through rasterio), blocked where the value is one of
  `blocked_values` or above `threshold` (default: any non-zero value); with `map.geo_origin` a
  geo-referenced raster is reprojected onto the grid (nearest neighbour, in the frame of
  `antroute.api.dem`);
- images Pillow reads (PNG, BMP, ...): pixels darker than `threshold` (0 to 255 on the grey
  level, default 128), or of exactly the colour `color` [r, g, b], are blocked.

A raster that is not geo-referenced lies on the map's cells: its south-west pixel at `origin`
(cells, default the map's origin), pixels `cell_km` apart (default the map's cell size); each
grid point takes the pixel it falls in, and grid points off the raster are free. Every refusal is
a `ScenarioError` naming the scenario file, `obstacles[i].raster` and what is wrong.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from antroute import _core
from antroute.api.dem import Grid, Raster, check_file, reproject, resolve
from antroute.errors import scenario_error

#: The largest raster read, pixels per side (the map's own limit), checked before reading.
MAX_SIDE = 4096
#: The MovingAI terrain letters that block (`@ O T W`) and those that are free (`. G S`).
MOVINGAI_BLOCKED = frozenset("@OTW")
MOVINGAI_FREE = frozenset(".GS")
#: The largest MovingAI `.map` file read (a MAX_SIDE x MAX_SIDE map with CRLF line ends is
#: about 16 MiB).
MAP_TEXT_BYTES = 32 << 20
IMAGE_SUFFIXES = (".png", ".bmp", ".gif", ".jpg", ".jpeg", ".pgm", ".ppm", ".pbm", ".webp")


def load_layers(scenario: _core.Scenario, path: str) -> _core.Scenario:
    """The scenario with the cells of each of its `[[obstacles]]` read and attached (unchanged
    without any); `path` is the scenario file (relative rasters are relative to it)."""

    definition = scenario.to_dict()
    layers = definition.get("obstacles") or []
    if not layers:
        return scenario
    grid = Grid.of(definition)
    for k, layer in enumerate(layers):
        if layer.get("cells") is not None:
            continue
        field = f"obstacles[{k}].raster"
        cells = load(resolve(layer["raster"], path), grid, layer, source=path, field=field)
        scenario = scenario.with_obstacle_cells(k, cells)
    return scenario


def load(path: str, grid: Grid, layer: dict[str, Any], *, source: str, field: str) -> np.ndarray:
    """The blocked grid points (booleans of shape (rows, cols), row 0 south) of the raster file
    `path` (already resolved), read as `layer` (the `[[obstacles]]` keys) says."""
    check_file(path, source, field, "an obstacle raster")
    name = path.lower()
    if name.endswith(".npy"):
        raster = _read_npy(path, source, field)
    elif name.endswith(".map"):
        raster = Raster(read_movingai_map(path, source=source, field=field))
    elif name.endswith(IMAGE_SUFFIXES):
        raster = _read_image(path, layer, source, field)
    else:
        raster = _read_gdal(path, layer, source, field)
    values = raster.values
    if values.all():
        raise scenario_error(
            source, field, f"{path}: every pixel is blocked; nothing could be flown"
        )
    georeferenced = raster.crs is not None and raster.transform is not None
    if grid.geo_origin is not None and georeferenced:
        if layer.get("origin") is not None or layer.get("cell_km") is not None:
            raise scenario_error(
                source,
                f"{field[: -len('.raster')]}.origin",
                "a geo-referenced raster is placed by its own coordinates under map.geo_origin; "
                "remove origin / cell_km",
            )
        as_float = Raster(values.astype(np.float64), raster.transform, raster.crs)
        on_grid, _ = reproject(as_float, grid, resampling="nearest")
        cells = np.nan_to_num(on_grid, nan=0.0) > 0.5
    else:
        cells = _on_cells(values, grid, layer.get("origin"), layer.get("cell_km"))
    if cells.all():
        raise scenario_error(source, field, f"{path}: it blocks every cell of the map")
    return cells


def _check_size(rows: int, cols: int, path: str, source: str, field: str) -> None:
    if rows < 1 or cols < 1:
        raise scenario_error(source, field, f"{path}: an empty raster ({rows} x {cols} pixels)")
    if rows > MAX_SIDE or cols > MAX_SIDE:
        raise scenario_error(
            source,
            field,
            f"{path}: {cols} x {rows} pixels; at most {MAX_SIDE} x {MAX_SIDE} are read",
        )


def _read_npy(path: str, source: str, field: str) -> Raster:
    try:
        mm = np.load(path, mmap_mode="r", allow_pickle=False)
    except (OSError, ValueError, EOFError) as e:
        raise scenario_error(source, field, f"{path}: not a numpy .npy array ({e})") from None
    if mm.ndim != 2:
        raise scenario_error(
            source, field, f"{path}: must be a 2-D array of booleans, got shape {mm.shape}"
        )
    _check_size(mm.shape[0], mm.shape[1], path, source, field)
    if mm.dtype != np.bool_:
        raise scenario_error(
            source, field, f"{path}: must be an array of booleans (True blocked), got {mm.dtype}"
        )
    # row 0 at the south edge, as a DEM's .npy; rasters list the north row first
    return Raster(np.asarray(mm)[::-1].copy())


def read_movingai_map(path: str, *, source: str | None = None, field: str = "map") -> np.ndarray:
    """The blocked pixels of a MovingAI `.map` file as booleans, first row the file's first
    (north, y = 0) row; refused with a one-line error naming the file and line."""
    import io

    from antroute.api import inputs

    source = source or path
    try:
        text = inputs.read_text(path, "a MovingAI map", MAP_TEXT_BYTES, encoding="ascii")
        with io.StringIO(text, newline=None) as f:
            header = [f.readline() for _ in range(4)]
            keys = [h.split() for h in header]
            if (
                len(keys[0]) != 2
                or keys[0][0] != "type"
                or [k[0] if k else "" for k in keys[1:]] != ["height", "width", "map"]
            ):
                raise scenario_error(
                    source,
                    field,
                    f"{path}: not a MovingAI map: it starts 'type octile', 'height H', "
                    "'width W', 'map'",
                )
            try:
                height, width = int(keys[1][1]), int(keys[2][1])
            except (IndexError, ValueError):
                raise scenario_error(
                    source, field, f"{path}: height and width must be whole numbers"
                ) from None
            _check_size(height, width, path, source, field)
            rows = []
            for r in range(height):
                line = f.readline().rstrip("\r\n")
                if len(line) != width:
                    raise scenario_error(
                        source,
                        field,
                        f"{path}:{5 + r}: a row of {width} letters expected, got {len(line)}",
                    )
                rows.append(line)
    except UnicodeDecodeError:
        raise scenario_error(
            source, field, f"{path}: not a MovingAI map (not ASCII text)"
        ) from None
    except inputs.FileRefused as e:
        raise scenario_error(source, field, str(e)) from None
    except OSError as e:
        raise scenario_error(source, field, f"{path}: {e.strerror or e}") from None
    grid = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(height, width)
    blocked = np.isin(grid, np.frombuffer("".join(MOVINGAI_BLOCKED).encode(), np.uint8))
    free = np.isin(grid, np.frombuffer("".join(MOVINGAI_FREE).encode(), np.uint8))
    unknown = ~(blocked | free)
    if unknown.any():
        r, c = np.argwhere(unknown)[0]
        raise scenario_error(
            source,
            field,
            f"{path}:{5 + r}: letter {chr(grid[r, c])!r} at x = {c} is neither blocked "
            "(@ O T W) nor free (. G S)",
        )
    return blocked


def movingai_text(cells: np.ndarray) -> str:
    """The MovingAI `.map` text of blocked cells (booleans, row 0 south): `@` blocked, `.` free,
    the north row first, as :func:`read_movingai_map` reads it back."""
    rows, cols = cells.shape
    letters = np.where(cells[::-1], ord("@"), ord(".")).astype(np.uint8)
    lines = np.hstack([letters, np.full((rows, 1), ord("\n"), np.uint8)])
    return f"type octile\nheight {rows}\nwidth {cols}\nmap\n" + lines.tobytes().decode("ascii")


def _read_image(path: str, layer: dict[str, Any], source: str, field: str) -> Raster:
    from PIL import Image, UnidentifiedImageError

    if layer.get("blocked_values"):
        raise scenario_error(
            source,
            field[: -len("raster")] + "blocked_values",
            "is for GeoTIFFs; an image blocks by threshold or color",
        )
    import warnings

    try:
        # the size is checked from the header before decoding; Pillow's own bomb check
        # (Image.MAX_IMAGE_PIXELS) would only warn below twice its limit
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            img = Image.open(path)
        with img:
            cols, rows = img.size
            _check_size(rows, cols, path, source, field)
            if layer.get("color") is not None:
                rgb = np.asarray(img.convert("RGB"))
                blocked = (rgb == np.asarray(layer["color"], dtype=np.uint8)).all(axis=2)
            else:
                grey = np.asarray(img.convert("L"))
                threshold = layer.get("threshold", 128.0)
                blocked = grey < threshold
    except Image.DecompressionBombError as e:
        raise scenario_error(
            source, field, f"{path}: at most {MAX_SIDE} x {MAX_SIDE} pixels are read ({e})"
        ) from None
    except (UnidentifiedImageError, OSError) as e:
        raise scenario_error(source, field, f"{path}: not an image Pillow reads ({e})") from None
    return Raster(blocked)


def _read_gdal(path: str, layer: dict[str, Any], source: str, field: str) -> Raster:
    import rasterio
    from rasterio.errors import RasterioError

    if layer.get("color") is not None:
        raise scenario_error(
            source,
            field[: -len("raster")] + "color",
            "is for images; a GeoTIFF blocks by blocked_values or threshold",
        )
    import warnings

    from rasterio.errors import NotGeoreferencedWarning

    try:
        # a raster without coordinates lies on the cells: nothing to warn about
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", NotGeoreferencedWarning)
            src = rasterio.open(path)
        with src:
            _check_size(src.height, src.width, path, source, field)
            kind = np.dtype(src.dtypes[0])
            if kind.kind not in "biuf":
                raise scenario_error(source, field, f"{path}: values must be numbers, got {kind}")
            # checked before reading: one float64 array and the band's mask (RFC 15)
            values = src.read(1, out_dtype=np.float64)
            valid = src.read_masks(1) != 0
            crs = src.crs if src.crs else None
            transform = src.transform if crs is not None else None
    except RasterioError as e:
        raise scenario_error(source, field, f"{path}: not a raster GDAL reads ({e})") from None
    if layer.get("blocked_values"):
        blocked = np.isin(values, np.asarray(layer["blocked_values"], dtype=np.float64))
    else:
        blocked = values > float(layer.get("threshold", 0.0))
    blocked &= valid
    return Raster(blocked, transform, crs)


def _on_cells(
    blocked: np.ndarray,
    grid: Grid,
    origin: list[float] | None,
    cell_km: float | None,
) -> np.ndarray:
    """Each grid point takes the pixel it falls in (pixels south first from `origin`); grid
    points off the raster are free."""
    south_first = blocked[::-1]
    ox, oy = grid.origin if origin is None else (float(origin[0]), float(origin[1]))
    step = 1.0 if cell_km is None else float(cell_km) / grid.cell_km
    rows, cols = south_first.shape
    u = np.floor((grid.origin[0] + np.arange(grid.cols) - ox) / step + 0.5).astype(np.int64)
    v = np.floor((grid.origin[1] + np.arange(grid.rows) - oy) / step + 0.5).astype(np.int64)
    inside_u = (u >= 0) & (u < cols)
    inside_v = (v >= 0) & (v < rows)
    out = south_first[np.ix_(np.clip(v, 0, rows - 1), np.clip(u, 0, cols - 1))]
    return out & inside_v[:, None] & inside_u[None, :]


def merged_polygons(cells: np.ndarray, origin: tuple[float, float]) -> list[list[list[float]]]:
    """The blocked squares as merged polygons (outer rings, in cell coordinates), for exports
    and plots: one ring per connected region's outline (`rasterio.features.shapes`), not one
    per cell. Holes are dropped (exports list forbidden areas, a hole is a free pocket inside)."""
    from rasterio.features import shapes
    from rasterio.transform import Affine

    if not cells.any():
        return []
    rows = cells.shape[0]
    # pixel (c, r) of the north-first array is the square centred on cell (ox + c, oy + rows-1-r)
    transform = Affine(1.0, 0.0, origin[0] - 0.5, 0.0, -1.0, origin[1] + rows - 0.5)
    out = []
    for geometry, value in shapes(
        cells[::-1].astype(np.uint8), mask=cells[::-1], transform=transform, connectivity=4
    ):
        if value == 1:
            ring = geometry["coordinates"][0]
            out.append([[float(x), float(y)] for x, y in ring[:-1]])
    return out


def cells_of(definition: dict[str, Any], index: int | None = None) -> np.ndarray | None:
    """The blocked cells a JSON definition carries (`obstacles[index].cells`, every layer
    together by default) as booleans of shape (rows, cols), row 0 south; None without any."""
    import base64

    layers = definition.get("obstacles") or []
    chosen = layers if index is None else layers[index : index + 1]
    out = None
    for layer in chosen:
        bits = layer.get("cells")
        if not bits:
            continue
        packed = np.frombuffer(base64.b64decode(bits["bits"]), dtype=np.uint8)
        count = bits["rows"] * bits["cols"]
        cells = np.unpackbits(packed, count=count, bitorder="little").astype(bool)
        cells = cells.reshape(bits["rows"], bits["cols"])
        out = cells if out is None else out | cells
    return out


def obstacle_polygons(definition: dict[str, Any]) -> list[tuple[int, list[list[float]]]]:
    """(layer index, merged polygon in cell coordinates) of every `[[obstacles]]` layer a JSON
    definition carries, for the exports."""
    grid = Grid.of(definition)
    out = []
    for k in range(len(definition.get("obstacles") or [])):
        cells = cells_of(definition, k)
        if cells is not None:
            out += [(k, ring) for ring in merged_polygons(cells, grid.origin)]
    return out


__all__ = [
    "MAX_SIDE",
    "cells_of",
    "load",
    "load_layers",
    "merged_polygons",
    "movingai_text",
    "obstacle_polygons",
    "read_movingai_map",
]
