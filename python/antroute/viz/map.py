"""Route figures in the style of the paper's: radar areas in grey over the pheromone map, the
route, start and target, axes in km (and in degrees for geo-referenced scenarios), the legend
beside the map so that it hides nothing. matplotlib is imported only when a figure is drawn."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from antroute.viz.common import (
    LIMITS_TITLE,
    UNREACHABLE_TITLE,
    draw_ends,
    finish_figure,
    map_extent,
    new_figure,
    scenario_dict,
    set_map_axes,
)

if TYPE_CHECKING:
    from antroute.api import FleetResult, PlanResult


def _informative(pheromone: Any) -> bool:
    """A pheromone map worth drawing: present and not one value everywhere (a colony that never
    ran, as on an unreachable target, leaves its initial field)."""
    import numpy as np

    if pheromone is None:
        return False
    tau = np.asarray(pheromone)
    return (
        tau.size > 0 and bool(np.isfinite(tau).any()) and float(np.nanmax(tau) - np.nanmin(tau)) > 0
    )


def draw_map(
    ax: Any,
    scenario: dict[str, Any],
    pheromone: Any = None,
    radars: bool = True,
    ends: bool = True,
) -> None:
    """Draw the map of a scenario (as ``Scenario.to_json`` gives it) on matplotlib axes, in km.

    A pheromone map is drawn under the threats, with its colour bar, only when it
    carries information (not ``None``, not the same value everywhere). A scenario with
    ``map.geo_origin`` also gets longitude and latitude axes (see :func:`add_geo_axes`).
    ``radars`` false leaves out the radars' circles (over terrain a radar's area is not its
    circle: :func:`antroute.viz.terrain.draw_radar_areas` draws it); ``ends`` false leaves out
    the scenario's start and target (a fleet's members have their own).
    """
    from matplotlib.patches import Circle, Polygon

    extent, km, _ = map_extent(scenario)
    if _informative(pheromone):
        image = ax.imshow(
            pheromone, origin="lower", extent=extent, cmap="YlOrBr", interpolation="nearest"
        )
        geo = scenario["map"].get("geo_origin") is not None
        # with degree axes, beyond the latitude axis's labels
        pad = 0.17 if geo else 0.05
        ax.figure.colorbar(image, ax=ax, shrink=0.8, pad=pad, label="pheromone")
    for i, radar in enumerate(scenario.get("radar", []) if radars else []):
        cx, cy = radar["center"]
        ax.add_patch(
            Circle(
                (cx * km, cy * km),
                radar["radius"] * km,
                facecolor="0.55",
                edgecolor="0.25",
                alpha=0.75,
                label="radar area (P > 10 %)" if i == 0 else None,
            )
        )
        ax.plot(cx * km, cy * km, "+", color="0.15", markersize=6)
    if scenario.get("obstacles"):
        import numpy as np
        from matplotlib.colors import ListedColormap

        from antroute.api.obstacles import cells_of

        cells = cells_of(scenario)
        if cells is not None:
            ax.imshow(
                np.ma.masked_where(~cells, cells),
                origin="lower",
                extent=extent,
                cmap=ListedColormap(["0.2"]),
                interpolation="nearest",
                alpha=0.85,
            )
            ax.plot([], [], "s", color="0.2", label="blocked cells (obstacles)")
    for i, zone in enumerate(scenario.get("no_fly", [])):
        ax.add_patch(
            Polygon(
                [(x * km, y * km) for x, y in zone["polygon"]],
                closed=True,
                facecolor="none",
                edgecolor="darkred",
                hatch="///",
                label="no-fly zone" if i == 0 else None,
            )
        )
    if ends:
        draw_ends(ax, scenario, extent)
    else:
        set_map_axes(ax, extent)
    if scenario["map"].get("geo_origin") is not None:
        add_geo_axes(ax, scenario)


def _degrees(value: float, positive: str, negative: str) -> str:
    return f"{abs(value):.3f}°{positive if value >= 0 else negative}"


def add_geo_axes(ax: Any, scenario: dict[str, Any]) -> tuple[Any, Any]:
    """Longitude on a top axis and latitude on a right axis of a map drawn in km.

    The map is a local azimuthal equidistant projection centred on ``map.geo_origin``, so
    meridians and parallels are only nearly straight: longitude is read along the east line
    through the origin and latitude along its meridian (exact there; elsewhere off by the
    projection's curvature, a fraction of a cell on maps of a few hundred km).
    Returns the two secondary axes.
    """
    import numpy as np
    from matplotlib.ticker import FuncFormatter

    from antroute.api.geo import GeoFrame

    frame = GeoFrame(scenario)
    km = frame.cell_km
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    # sampled well beyond the map: matplotlib asks the conversions outside the view as well
    xs = np.linspace(x0 - (x1 - x0), x1 + (x1 - x0), 401)
    ys = np.linspace(y0 - (y1 - y0), y1 + (y1 - y0), 401)
    lons = np.array([frame.to_latlon(x / km, 0.0)[1] for x in xs])
    lats = np.array([frame.to_latlon(0.0, y / km)[0] for y in ys])

    top = ax.secondary_xaxis(
        "top", functions=(lambda x: np.interp(x, xs, lons), lambda lon: np.interp(lon, lons, xs))
    )
    right = ax.secondary_yaxis(
        "right", functions=(lambda y: np.interp(y, ys, lats), lambda lat: np.interp(lat, lats, ys))
    )
    top.xaxis.set_major_formatter(FuncFormatter(lambda v, _: _degrees(v, "E", "W")))
    right.yaxis.set_major_formatter(FuncFormatter(lambda v, _: _degrees(v, "N", "S")))
    top.set_xlabel("longitude (along the east line through geo_origin)", fontsize=8)
    right.set_ylabel("latitude (along the meridian of geo_origin)", fontsize=8)
    top.tick_params(labelsize=7)
    right.tick_params(labelsize=7)
    return top, right


def _route_label(result: PlanResult) -> str:
    """ "route", and where the drawn route is the local search's improvement of the colony's
    route, that it is and how long the colony's own was."""
    refined = getattr(result, "refined_length_cells", None)
    colony = getattr(result, "colony_length_cells", None)
    if refined is None or colony is None or refined >= colony - 1e-9:
        return "route"
    source = {"pheromone": "from the pheromone trail", "best_ant": "the best ant's"}.get(
        getattr(result, "path_source", None), ""
    )
    own = f"colony's own{' ' + source if source else ''}: {colony * result.cell_km:.1f} km"
    return f"route (refined by local search; {own})"


def plot_result(result: PlanResult, path: str | os.PathLike[str] | None = None) -> Any:
    """Draw a planned route over its threat map; save it to ``path`` if given.

    The legend stands beside the map; the route's label says when it is the local search's
    refinement of the colony's route. A result without a route to an unreachable target is
    drawn as the bare map, titled ``no route: the target cannot be reached``, only when the plan
    proved it (:attr:`PlanResult.unreachable`); a plan that stopped at its limits says so. A
    scenario with terrain is drawn over its hillshade, with the vertical profile below
    (:func:`antroute.viz.terrain.plot_terrain_result`). Returns the matplotlib figure.
    """
    scenario = scenario_dict(result)
    if scenario.get("terrain") is not None:
        from antroute.viz.terrain import plot_terrain_result

        source = result.source_scenario
        return plot_terrain_result(
            result, path, source.ground_heights(), source.masking_altitudes()
        )
    unreachable = result.unreachable
    fig, ax = new_figure(path, (7.5, 6.5))
    # an unreachable target's pheromone is whatever the colony started with: not drawn
    draw_map(ax, scenario, None if unreachable else result.pheromone)
    if result.waypoints:
        xs = [w[0] for w in result.waypoints_km]
        ys = [w[1] for w in result.waypoints_km]
        colour = "tab:blue" if result.feasible else "magenta"
        ax.plot(
            xs, ys, "-o", color=colour, linewidth=2, markersize=3, label=_route_label(result),
            zorder=4,
        )  # fmt: skip
    trajectory = result.to_dict().get("trajectory")
    if trajectory is not None:
        km = result.cell_km
        xs = [p[0] * km for p in trajectory["points"]]
        ys = [p[1] * km for p in trajectory["points"]]
        label = f"flyable trajectory ({trajectory['length_km']:.1f} km)"
        ax.plot(xs, ys, "-", color="tab:green", linewidth=1.6, label=label, zorder=5)
    if result.status == "found":
        verdict = "feasible" if result.feasible else "INFEASIBLE"
        detail = f"{result.length_km:.1f} km, max turn {result.max_turn_deg:.1f} deg, {verdict}"
    elif unreachable:
        detail = UNREACHABLE_TITLE
    else:
        detail = LIMITS_TITLE
    ax.set_title(f"{result.scenario} ({result.planner}): {detail}", fontsize=10)
    return finish_figure(fig, ax, path)


#: Over terrain, the most members given a profile panel of their own (the figure grows with each).
MAX_PROFILES = 8


def member_style(k: int) -> tuple[str, str]:
    """Member ``k``'s colour (:data:`antroute.io.writers.MEMBER_COLOURS`, as in KML) and line
    style: solid for the first round of colours, then dashed, dotted and dash-dotted."""
    from antroute.io.writers import MEMBER_COLOURS

    n = len(MEMBER_COLOURS)
    return MEMBER_COLOURS[k % n], ("-", "--", ":", "-.")[k // n % 4]


def _member_label(m: PlanResult) -> str:
    if m.status != "found":
        return f"{m.name}: no route"
    verdict = "" if m.feasible else ", NOT feasible"
    return (f"{m.name}: {m.length_km:.1f} km, leaves {m.departure_s:g} s, arrives "
            f"{m.time_s[-1]:.1f} s{verdict}")  # fmt: skip


def _draw_members(ax: Any, result: FleetResult) -> None:
    """Every member's route in its colour (its name in the legend), its start and target."""
    for k, m in enumerate(result.members):
        colour, style = member_style(k)
        d = m.scenario_definition
        km = d["map"]["cell_km"]
        if m.waypoints:
            xs, ys = zip(*((x * km, y * km) for x, y in m.waypoints), strict=True)
            ax.plot(xs, ys, style, color=colour, linewidth=2, label=_member_label(m), zorder=4)
        else:
            ax.plot([], [], style, color=colour, linewidth=2, label=_member_label(m))
        (sx, sy), (tx, ty) = d["start"], d["target"]
        ax.plot(sx * km, sy * km, "^", color=colour, markeredgecolor="k", markersize=9, zorder=5)
        ax.plot(tx * km, ty * km, "*", color=colour, markeredgecolor="k", markersize=13, zorder=5)
    ax.plot([], [], "^", color="w", markeredgecolor="k", markersize=9, label="start")
    ax.plot([], [], "*", color="w", markeredgecolor="k", markersize=13, label="target")


def _draw_closest(ax: Any, result: FleetResult, km: float) -> None:
    """Where two members came closest: both points joined, labelled with the distance and when."""
    c = result.closest
    if c is None:
        return
    (xa, ya), (xb, yb) = c["points"]
    a, b = c["members"]
    text = f"{c['distance_km']:.2f} km at {c['time_s']:.1f} s"
    ax.plot([xa * km, xb * km], [ya * km, yb * km], "-", color="k", linewidth=1.5, marker="o",
            markersize=5, markerfacecolor="w", zorder=6,
            label=f"least separation: {a} and {b}, {text}")  # fmt: skip
    ax.annotate(text, ((xa + xb) / 2 * km, (ya + yb) / 2 * km), xytext=(8, 8),
                textcoords="offset points", fontsize=8, zorder=7,
                bbox={"boxstyle": "round", "facecolor": "w", "alpha": 0.85})  # fmt: skip


def plot_fleet(result: FleetResult, path: str | os.PathLike[str] | None = None) -> Any:
    """Draw a fleet's routes over its threat map; save it to ``path`` if given.

    The map as :func:`plot_result` draws it (over terrain: the hillshade and each radar's area
    at the median of the members' altitudes), each member's route in its own colour
    (:func:`member_style`) with its name, length, departure and arrival in the legend, its
    start and target, and where two members came closest (``closest``: both points joined,
    labelled with the distance and the time). Over terrain each member (up to
    :data:`MAX_PROFILES`) gets its vertical profile below. Returns the matplotlib figure.
    """
    import numpy as np

    source = result.source_scenario
    scenario = source.to_dict()
    extent, km, _ = map_extent(scenario)
    profiled: list[tuple[int, Any]] = []
    shown = profiled
    if scenario.get("terrain") is None:
        fig, ax = new_figure(path, (7.5, 6.5))
        draw_map(ax, scenario, ends=False)
    else:
        from antroute.viz.terrain import draw_radar_areas, draw_terrain

        profiled = [(k, m) for k, m in enumerate(result.members) if m.waypoints]
        shown, profiled = profiled, profiled[:MAX_PROFILES]
        fig, _ = new_figure(path, (8.0, 8.0 + 1.9 * len(profiled)))
        fig.clf()
        grid = fig.add_gridspec(1 + len(profiled), 1, height_ratios=[4.5] + [1.3] * len(profiled))
        ax = fig.add_subplot(grid[0])
        ground, masks = source.ground_heights(), source.masking_altitudes()
        image = draw_terrain(ax, scenario, ground)
        fig.colorbar(image, ax=ax, shrink=0.7, pad=0.02, label="terrain (m)")
        alts = [a for m in result.members for a in (m.altitudes_m or [])]
        level = float(np.median(alts)) if alts else float(np.max(ground))
        draw_radar_areas(ax, scenario, ground, masks, level, "the members' median")
        set_map_axes(ax, extent)
    _draw_members(ax, result)
    _draw_closest(ax, result, km)
    verdict = "feasible" if result.feasible else "NOT feasible"
    cost = "no cost" if result.cost_km is None else f"cost {result.cost_km:.1f} km"
    spread = result.arrival_spread_s
    arrivals = "" if spread is None else f", arrivals within {spread:.1f} s"
    ax.set_title(f"{result.scenario} ({result.planner}): a fleet of {len(result.members)}, "
                 f"{cost}, {verdict}\nseparation asked {result.separation_km:g} km, "
                 f"{result.separation_violations} violations{arrivals}", fontsize=10)  # fmt: skip
    if profiled:
        from antroute.viz.terrain import draw_profile

        for row, (k, m) in enumerate(profiled, 1):
            prof = fig.add_subplot(grid[row])
            draw_profile(prof, scenario, ground, masks, m.waypoints, m.altitudes_m or [],
                         route_label=m.name, route_colour=member_style(k)[0])  # fmt: skip
        if len(profiled) < len(shown):
            prof.set_xlabel(f"distance flown (km); the profiles of the first {len(profiled)} of "
                            f"{len(shown)} members with a route")  # fmt: skip
    return finish_figure(fig, ax, path)
