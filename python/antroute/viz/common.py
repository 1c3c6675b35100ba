"""Helpers every figure shares: the map's extent, the start and target markers, the figure
itself (a headless backend when saving), the legend beside the map and saving it whole, and the
titles of a result without a route. The map (:mod:`antroute.viz.map`), terrain
(:mod:`antroute.viz.terrain`), flight (:mod:`antroute.viz.flight`) and comparison
(:mod:`antroute.viz.compare`) figures build on these."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from antroute.api import PlanResult

#: The title of a result whose target has no route on the lattice at all.
UNREACHABLE_TITLE = "no route: the target cannot be reached"


#: The title of a plan that stopped at its limits without a route: it proved nothing.
LIMITS_TITLE = "no route found within the planner's limits"


def scenario_dict(result: PlanResult) -> dict[str, Any]:
    return result.source_scenario.to_dict()


def map_extent(scenario: dict[str, Any]) -> tuple[list[float], float, tuple[float, float]]:
    """The map's extent in km ([west, east, south, north], cell edges), its cell size in km, and
    its origin (the lower-left cell's coordinate; by default the grid is centred on (0, 0))."""
    m = scenario["map"]
    km = m["cell_km"]
    cols, rows = m["cells"]
    ox, oy = m.get("origin") or [-(cols // 2), -(rows // 2)]
    extent = [(ox - 0.5) * km, (ox + cols - 0.5) * km, (oy - 0.5) * km, (oy + rows - 0.5) * km]
    return extent, km, (ox, oy)


def draw_ends(ax: Any, scenario: dict[str, Any], extent: list[float]) -> None:
    """The start and the target on map axes in km, and the axes' extent, aspect and labels."""
    km = scenario["map"]["cell_km"]
    sx, sy = scenario["start"]
    tx, ty = scenario["target"]
    ax.plot(sx * km, sy * km, "^", color="tab:green", markersize=11, label="start", zorder=5)
    ax.plot(tx * km, ty * km, "*", color="tab:red", markersize=15, label="target", zorder=5)
    set_map_axes(ax, extent)


def set_map_axes(ax: Any, extent: list[float]) -> None:
    """Map axes' extent (km), equal aspect and labels."""
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_aspect("equal")
    ax.set_xlabel("east (km)")
    ax.set_ylabel("north (km)")


def new_figure(path: Any, size: tuple[float, float]) -> tuple[Any, Any]:
    """A figure and axes; with a file to write, on the non-interactive Agg backend."""
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=size)


def place_legend(ax: Any, fontsize: float = 8) -> Any:
    """Lay the figure out and set the legend of ``ax`` to the right of everything drawn (the
    map, its degree axes, its colour bar), so that it covers no radar.

    The legend may stand beyond the figure's canvas: save with ``bbox_inches="tight"``
    (:func:`finish_figure` does), which widens the image to hold it. Returns the legend, or
    ``None`` when nothing has a label.
    """
    fig = ax.figure
    fig.tight_layout()
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    right = max(a.get_tightbbox(renderer).x1 for a in fig.axes)
    top = ax.get_window_extent(renderer).y1
    anchor = fig.transFigure.inverted().transform((right + 0.1 * fig.dpi, top))
    return fig.legend(
        handles, labels, loc="upper left", bbox_to_anchor=tuple(anchor), borderaxespad=0.0,
        fontsize=fontsize, framealpha=0.85,
    )  # fmt: skip


def finish_figure(fig: Any, ax: Any, path: Any) -> Any:
    """Layout and the legend beside the map (:func:`place_legend`); save to ``path`` (and
    close) when given. Returns the figure."""
    place_legend(ax)
    if path is not None:
        import matplotlib.pyplot as plt

        from antroute.io import atomic

        try:
            atomic.save_figure(fig, path, dpi=110, bbox_inches="tight")
        finally:
            plt.close(fig)
    return fig
