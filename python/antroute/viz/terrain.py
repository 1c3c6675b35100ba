"""Figures of routes over terrain (docs/guide/terrain.md): the map with hillshade and contours,
each radar's area at the route's altitude, the route coloured by its height above ground, and the
vertical profile (terrain, route, each radar's masking altitude along the track); and a 3D view.

The terrain and the masking altitudes come from the core (`Scenario.ground_heights()`,
`Scenario.masking_altitudes()`); everything here only draws them. matplotlib is imported only
when a figure is drawn."""

from __future__ import annotations

import itertools
import os
from typing import TYPE_CHECKING, Any

import numpy as np

from antroute.api.dem import bilinear
from antroute.viz.common import (
    LIMITS_TITLE,
    UNREACHABLE_TITLE,
    draw_ends,
    map_extent,
    new_figure,
    scenario_dict,
)

if TYPE_CHECKING:
    from antroute.api import PlanResult

#: Samples per cell along the track of the profile.
PROFILE_SAMPLES_PER_CELL = 8


def track(waypoints: list[list[float]], per_cell: int = PROFILE_SAMPLES_PER_CELL) -> np.ndarray:
    """Points along a polyline (cells), at most 1 / per_cell apart, with the distance flown
    (cells) of each: an (n, 3) array of x, y, s. Each waypoint is a sample."""
    pts = np.asarray(waypoints, dtype=float)
    out = [np.array([[pts[0, 0], pts[0, 1], 0.0]])]
    flown = 0.0
    for a, b in itertools.pairwise(pts):
        length = float(np.hypot(*(b - a)))
        n = max(1, int(np.ceil(length * per_cell)))
        t = np.arange(1, n + 1) / n
        seg = a + (b - a) * t[:, None]
        out.append(np.column_stack([seg, flown + length * t]))
        flown += length
    return np.concatenate(out)


def shaded_relief(ground: np.ndarray, cell_km: float) -> tuple[np.ndarray, float, float]:
    """The hillshade of the ground (m, rows x cols at the grid points, cells `cell_km` apart):
    an RGBA float array of the same rows and columns (row 0 south), lit from the north-west
    over the land colours of matplotlib's "terrain" map (:func:`land_cmap`), and the heights
    the colours run between (vmin, vmax): the ground's own lowest and highest points.
    The CLI's figure and the page of `antroute serve` both show this one."""
    from matplotlib.colors import LightSource

    ls = LightSource(azdeg=315, altdeg=45)
    vmin, vmax = height_range(ground)
    cell_m = cell_km * 1e3
    rgb = ls.shade(ground, cmap=land_cmap(), vert_exag=2.0, dx=cell_m, dy=cell_m,
                   blend_mode="overlay", vmin=vmin, vmax=vmax)  # fmt: skip
    return rgb, vmin, vmax


def height_range(ground: np.ndarray) -> tuple[float, float]:
    """The heights a terrain colour scale spans: the ground's lowest and highest points (one
    metre above the lowest on flat ground, so that the scale has a span)."""
    lo, hi = float(np.min(ground)), float(np.max(ground))
    return lo, hi if hi > lo else lo + 1.0


def draw_terrain(ax: Any, scenario: dict[str, Any], ground: np.ndarray) -> Any:
    """Hillshade and contours of the ground (m, rows x cols at the grid points) on map axes in
    km; returns the shaded image (for a colour bar of height)."""
    extent, km, _ = map_extent(scenario)
    lo, hi = float(np.min(ground)), float(np.max(ground))
    rgb, vmin, vmax = shaded_relief(ground, km)
    image = ax.imshow(rgb, origin="lower", extent=extent, interpolation="bilinear")
    # the colour bar's scale is the ground's: from its lowest point to its highest
    image.set_cmap(land_cmap())
    image.set_clim(vmin, vmax)
    xs = np.linspace(extent[0] + 0.5 * km, extent[1] - 0.5 * km, ground.shape[1])
    ys = np.linspace(extent[2] + 0.5 * km, extent[3] - 0.5 * km, ground.shape[0])
    if hi > lo:
        cs = ax.contour(xs, ys, ground, levels=10, colors="0.25", linewidths=0.5, alpha=0.7)
        ax.clabel(cs, fontsize=6, fmt="%d m")
    return image


#: Where matplotlib's "terrain" map turns from its sea blues to its land greens.
LAND_FROM = 0.25


def land_cmap() -> Any:
    """matplotlib's "terrain" colours without its sea blues: land from its lowest point up,
    so that a colour scale over the ground's own range shows no sea and no heights below it."""
    import matplotlib
    from matplotlib.colors import ListedColormap

    terrain = matplotlib.colormaps["terrain"]
    return ListedColormap(terrain(np.linspace(LAND_FROM, 1.0, 256)), name="terrain_land")


def radar_area_at(
    scenario: dict[str, Any], ground: np.ndarray, masks: np.ndarray, radar: int, altitude_m: float
) -> np.ndarray:
    """Where radar `radar` detects a UAV at `altitude_m` (AMSL): within its detection radius
    by the 3D slant distance from its antenna and above its masking altitude. A bool array of
    the grid points."""
    _, km, (ox, oy) = map_extent(scenario)
    rd = scenario["radar"][radar]
    rows, cols = ground.shape
    cx, cy = rd["center"]
    gi, gj = cx - ox, cy - oy
    antenna = float(bilinear(ground, np.array([gi]), np.array([gj]))[0]) + rd.get("height_m", 10)
    jj, ii = np.mgrid[0:rows, 0:cols]
    horizontal_km = np.hypot(ii - gi, jj - gj) * km
    slant_km = np.hypot(horizontal_km, (altitude_m - antenna) / 1e3)
    return (slant_km <= rd["radius"] * km) & (altitude_m >= masks[radar])


def draw_radar_areas(
    ax: Any,
    scenario: dict[str, Any],
    ground: np.ndarray,
    masks: np.ndarray,
    level_m: float,
    level_is: str,
    radars: Any = None,
    label: bool = True,
    colour: str = "red",
) -> list[list[Any]]:
    """Each radar's area at ``level_m`` (AMSL; :func:`radar_area_at`), filled red, over its
    circle of the 2D model, dashed, on map axes in km: a route drawn over them crosses the red
    only where that radar sees it at that altitude, while the dashed circle says nothing over
    terrain. ``radars`` picks the radars (default all); ``level_is`` says in the legend what
    the altitude is (e.g. ``median``); ``label`` false leaves them out of the legend; ``colour``
    fills the areas. Gives the artists of each radar drawn (to show or hide them, as the
    animation of a flight does)."""
    from matplotlib.patches import Circle

    extent, km, _ = map_extent(scenario)
    xs = np.linspace(extent[0] + 0.5 * km, extent[1] - 0.5 * km, ground.shape[1])
    ys = np.linspace(extent[2] + 0.5 * km, extent[3] - 0.5 * km, ground.shape[0])
    drawn = []
    picked = range(len(scenario.get("radar", []))) if radars is None else radars
    for n, r in enumerate(picked):
        rd = scenario["radar"][r]
        artists = []
        area = radar_area_at(scenario, ground, masks, r, level_m).astype(float)
        if area.any():
            artists.append(ax.contourf(xs, ys, area, levels=[0.5, 1.5], colors=[colour],
                                       alpha=0.45))  # fmt: skip
            artists.append(ax.contour(xs, ys, area, levels=[0.5], colors=["darkred"],
                                      linewidths=1.0))  # fmt: skip
        cx, cy = rd["center"]
        first = label and n == 0
        artists.append(ax.add_patch(Circle(
            (cx * km, cy * km), rd["radius"] * km, fill=False, linestyle="--", edgecolor="0.1",
            linewidth=0.9, label="radar circle of the 2D model" if first else None)))  # fmt: skip
        artists.extend(ax.plot(cx * km, cy * km, "+", color="k", markersize=7))
        drawn.append(artists)
    if label and drawn:
        ax.plot([], [], "s", color=colour, alpha=0.45,
                label=f"radar area at {level_m:.0f} m ({level_is})")  # fmt: skip
    return drawn


def plot_terrain_result(
    result: PlanResult,
    path: str | os.PathLike[str] | None,
    ground: np.ndarray,
    masks: np.ndarray,
) -> Any:
    """The map (terrain, radar areas at the route's median altitude, the 2D model's circles
    dashed, the route coloured by height above ground) over the vertical profile (terrain, the
    route's altitude, each radar's masking altitude where it reaches the track)."""
    from matplotlib.collections import LineCollection

    scenario = scenario_dict(result)
    extent, _km, (_ox, _oy) = map_extent(scenario)
    fig, _ = new_figure(path, (8.0, 10.0))
    fig.clf()
    grid = fig.add_gridspec(2, 1, height_ratios=[3, 1.3])
    ax = fig.add_subplot(grid[0])
    prof = fig.add_subplot(grid[1])
    image = draw_terrain(ax, scenario, ground)
    fig.colorbar(image, ax=ax, shrink=0.7, pad=0.02, label="terrain (m)")
    d = result.to_dict()
    alts = d.get("altitudes_m") or []
    level = float(np.median(alts)) if alts else float(np.max(ground))
    draw_radar_areas(ax, scenario, ground, masks, level, "median")
    if result.waypoints:
        pts = np.asarray(result.waypoints_km, dtype=float)
        agl = np.asarray(d.get("agl_m") or np.zeros(len(pts)), dtype=float)
        segs = np.stack([pts[:-1], pts[1:]], axis=1)
        lc = LineCollection(segs, cmap="viridis", linewidths=2.5, zorder=4)
        lc.set_array((agl[:-1] + agl[1:]) / 2 if len(agl) == len(pts) else np.zeros(len(segs)))
        ax.add_collection(lc)
        fig.colorbar(lc, ax=ax, shrink=0.7, pad=0.08, label="route height above ground (m)")
    draw_ends(ax, scenario, extent)
    ax.legend(loc="upper left", fontsize=7, framealpha=0.85)
    verdict = "feasible" if d.get("feasible") else "INFEASIBLE"
    if result.status == "found":
        detail = f"{result.length_km:.1f} km, {verdict}"
    else:
        detail = UNREACHABLE_TITLE if result.unreachable else LIMITS_TITLE
    ax.set_title(f"{result.scenario} ({result.planner}): {detail}", fontsize=10)
    draw_profile(prof, scenario, ground, masks, result.waypoints, alts)
    fig.tight_layout()
    if path is not None:
        import matplotlib.pyplot as plt

        from antroute.io import atomic

        try:
            atomic.save_figure(fig, path, dpi=110, bbox_inches="tight")
        finally:
            plt.close(fig)
    return fig


def draw_profile(
    ax: Any,
    scenario: dict[str, Any],
    ground: np.ndarray,
    masks: np.ndarray,
    waypoints: list[list[float]],
    altitudes_m: list[float],
    route_label: str = "route",
    route_colour: str = "tab:blue",
) -> None:
    """The vertical profile along the route: terrain (filled), the route's altitude (straight
    between waypoints, as flown; labelled ``route_label`` in ``route_colour``), and each
    radar's masking altitude where it reaches."""
    ax.set_xlabel("distance flown (km)")
    ax.set_ylabel("altitude (m)")
    if not waypoints:
        return
    p = profile(scenario, ground, masks, waypoints, altitudes_m)
    s_km, terrain = p["distance_km"], p["terrain_m"]
    ax.fill_between(s_km, np.min(terrain) - 50, terrain, color="tan", alpha=0.8, label="terrain")
    if p["route_distance_km"] is not None:
        ax.plot(p["route_distance_km"], p["route_altitude_m"], "-o", color=route_colour,
                markersize=2, linewidth=1.8, label=route_label)  # fmt: skip
    colours = ["tab:red", "tab:purple", "tab:orange", "tab:brown", "tab:pink"]
    for r, mask in p["masks_m"].items():
        # a sample with no finite neighbour has no segment to draw: it gets a marker
        ax.plot(s_km, mask, "--", linewidth=1, color=colours[r % len(colours)],
                marker="o", markersize=3, markevery=isolated(mask).nonzero()[0].tolist(),
                label=f"radar {r} sees above")  # fmt: skip
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    ax.set_xlim(0, float(s_km[-1]) or 1.0)


def isolated(values: np.ndarray) -> np.ndarray:
    """Where a sampled line has a finite value between two that are not (or the line's end):
    the samples a line through the finite values leaves undrawn."""
    finite = np.isfinite(np.asarray(values, dtype=float))
    before = np.concatenate([[False], finite[:-1]])
    after = np.concatenate([finite[1:], [False]])
    return finite & ~before & ~after


def profile(
    scenario: dict[str, Any],
    ground: np.ndarray,
    masks: np.ndarray,
    waypoints: list[list[float]],
    altitudes_m: list[float],
    per_cell: int = PROFILE_SAMPLES_PER_CELL,
) -> dict[str, Any]:
    """The vertical profile along a route (at least one waypoint): ``distance_km`` and
    ``terrain_m`` at samples at most 1 / per_cell cells apart; ``route_distance_km`` and
    ``route_altitude_m`` at the waypoints (None without one altitude per waypoint); and
    ``masks_m``, for each radar that reaches the track, its masking altitude at the samples
    (NaN where it does not reach)."""
    _, km, (ox, oy) = map_extent(scenario)
    samples = track(waypoints, per_cell)
    gx, gy = samples[:, 0] - ox, samples[:, 1] - oy
    out: dict[str, Any] = {
        "distance_km": samples[:, 2] * km,
        "terrain_m": bilinear(ground, gx, gy),
        "route_distance_km": None,
        "route_altitude_m": None,
        "masks_m": {},
    }
    if altitudes_m and len(altitudes_m) == len(waypoints):
        flown = [0.0]
        for a, b in itertools.pairwise(waypoints):
            flown.append(flown[-1] + float(np.hypot(b[0] - a[0], b[1] - a[1])))
        out["route_distance_km"] = np.asarray(flown) * km
        out["route_altitude_m"] = np.asarray(altitudes_m, dtype=float)
    for r in range(masks.shape[0]):
        mask = bilinear(masks[r], gx, gy)
        if np.isfinite(mask).any():
            out["masks_m"][r] = np.where(np.isfinite(mask), mask, np.nan)
    return out


def plot_3d(result: PlanResult, path: str | os.PathLike[str] | None, ground: np.ndarray) -> Any:
    """A 3D view of the terrain (surface), the radar antennas, the route (line) and its start
    and target, matplotlib's mplot3d."""
    scenario = scenario_dict(result)
    _, km, (ox, oy) = map_extent(scenario)
    fig, _ = new_figure(path, (9.0, 7.0))
    fig.clf()
    # mplot3d sorts its artists by depth, which buries a route flown over a peak behind the
    # surface; drawn in the order given, the route stays on top
    ax = fig.add_subplot(projection="3d", computed_zorder=False)
    rows, cols = ground.shape
    gx, gy = np.meshgrid((ox + np.arange(cols)) * km, (oy + np.arange(rows)) * km)
    step = max(1, max(rows, cols) // 120)
    lo, hi = height_range(ground)
    ax.plot_surface(gx[::step, ::step], gy[::step, ::step], ground[::step, ::step],
                    cmap=land_cmap(), vmin=lo, vmax=hi, linewidth=0, antialiased=False,
                    alpha=0.85)  # fmt: skip
    for r, rd in enumerate(scenario.get("radar", [])):
        cx, cy = rd["center"]
        ground_m = float(bilinear(ground, np.array([cx - ox]), np.array([cy - oy]))[0])
        ax.scatter([cx * km], [cy * km], [ground_m + rd.get("height_m", 10)], marker="^",
                   color="black", s=40, depthshade=False, zorder=4,
                   label="radar antenna" if r == 0 else None)  # fmt: skip
    d = result.to_dict()
    alts = d.get("altitudes_m") or []
    if result.waypoints and len(alts) == len(result.waypoints):
        pts = np.asarray(result.waypoints_km, dtype=float)
        ax.plot(pts[:, 0], pts[:, 1], alts, "-", color="tab:red", linewidth=2.2, label="route",
                zorder=3)  # fmt: skip
    # the start and the target as on the map, at the route's ends (without a route, on the
    # ground)
    ends = (("start", alts[0] if alts else None, "^", "tab:green", 90),
            ("target", alts[-1] if alts else None, "*", "tab:red", 200))  # fmt: skip
    for end, z, marker, colour, size in ends:
        x, y = scenario[end]
        if z is None:
            z = float(bilinear(ground, np.array([x - ox]), np.array([y - oy]))[0])
        ax.scatter([x * km], [y * km], [z], marker=marker, color=colour, s=size,
                   edgecolors="black", linewidths=0.5, depthshade=False, zorder=5,
                   label=end)  # fmt: skip
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", fontsize=8)
    ax.set_xlabel("east (km)")
    ax.set_ylabel("north (km)")
    ax.set_zlabel("altitude (m)")
    ax.set_title(f"{result.scenario} ({result.planner})", fontsize=10)
    if path is not None:
        import matplotlib.pyplot as plt

        from antroute.io import atomic

        try:
            atomic.save_figure(fig, path, dpi=110, bbox_inches="tight")
        finally:
            plt.close(fig)
    return fig
