"""The terrain of a scenario for the page of ``antroute serve``: its hillshade as a PNG of at
most :data:`HILLSHADE_SIDE` pixels a side, and the vertical profile of a route at most
:data:`PROFILE_SAMPLES` samples long. Both are :mod:`antroute.viz.terrain`'s, which the CLI's
figure draws: the page only shows them."""

from __future__ import annotations

import base64
import io
import itertools
import math
from typing import Any

import numpy as np

from antroute.api import Scenario
from antroute.viz.terrain import profile, shaded_relief

#: The hillshade image is at most this many pixels a side (a larger map is resampled).
HILLSHADE_SIDE = 512
#: The profile has at most this many samples along the route.
PROFILE_SAMPLES = 2000


def hillshade(scenario: Scenario) -> dict[str, Any] | None:
    """The shaded relief of the scenario's ground as a PNG data URL, north up, covering the
    map's cells edge to edge; None without ``[terrain]``."""
    from PIL import Image

    ground = scenario.ground_heights()
    if ground is None:
        return None
    km = scenario.to_dict()["map"]["cell_km"]
    rgb, _vmin, _vmax = shaded_relief(ground, km)
    # row 0 of the grid is the south edge; the image's first row is its top (north)
    pixels = np.clip(np.rint(rgb[::-1, :, :3] * 255), 0, 255).astype(np.uint8)
    image = Image.fromarray(np.ascontiguousarray(pixels), "RGB")
    side = max(image.size)
    if side > HILLSHADE_SIDE:
        k = HILLSHADE_SIDE / side
        size = (max(1, round(image.width * k)), max(1, round(image.height * k)))
        image = image.resize(size, Image.Resampling.LANCZOS)
    buffer = io.BytesIO()
    image.save(buffer, "PNG", optimize=True)
    return {
        "png": "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii"),
        "width": image.width,
        "height": image.height,
        "min_m": float(np.min(ground)),
        "max_m": float(np.max(ground)),
    }


def route_profile(scenario: Scenario, result: dict[str, Any]) -> dict[str, Any] | None:
    """The vertical profile of a result's route over the scenario's ground (terrain, the
    route's altitude at its waypoints, each radar's masking altitude where it reaches the
    track); None without ``[terrain]`` or without a route. Numbers that are not finite are
    null."""
    ground = scenario.ground_heights()
    waypoints = result.get("waypoints") or []
    if ground is None or not waypoints:
        return None
    definition = scenario.to_dict()
    cells = sum(math.dist(a, b) for a, b in itertools.pairwise(waypoints))
    per_cell = max(1, min(8, int(PROFILE_SAMPLES // max(cells, 1.0))))
    p = profile(
        definition,
        ground,
        scenario.masking_altitudes(),
        waypoints,
        result.get("altitudes_m") or [],
        per_cell,
    )
    keep = np.arange(len(p["distance_km"]))
    if len(keep) > PROFILE_SAMPLES:  # a route longer than PROFILE_SAMPLES cells
        keep = np.unique(np.linspace(0, len(keep) - 1, PROFILE_SAMPLES).round().astype(int))

    def listed(values: Any) -> list[float | None] | None:
        if values is None:
            return None
        return [float(v) if math.isfinite(v) else None for v in np.asarray(values, float)]

    return {
        "distance_km": listed(p["distance_km"][keep]),
        "terrain_m": listed(p["terrain_m"][keep]),
        "route_distance_km": listed(p["route_distance_km"]),
        "route_altitude_m": listed(p["route_altitude_m"]),
        "masks_m": [{"radar": r, "altitude_m": listed(m[keep])} for r, m in p["masks_m"].items()],
    }
