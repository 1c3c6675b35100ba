"""The comparison figure: every planner's median-length route over the threat map, as the
paper's Figures 14 and 15 draw them, from a :class:`antroute.experiments.compare.Comparison`."""

from __future__ import annotations

import os
from typing import Any

from antroute.viz.common import finish_figure, new_figure
from antroute.viz.map import draw_map


def plot_comparison(comparison: Any, path: str | os.PathLike[str] | None = None) -> Any:
    """Draw every planner's median-length route over the threat map, as the paper's Figures 14
    and 15 do; save to ``path`` if given. Returns the figure."""
    from matplotlib import colormaps

    scenario = comparison.scenario.to_dict()
    fig, ax = new_figure(path, (8, 7))
    draw_map(ax, scenario)
    colours = colormaps["tab10"]
    for i, s in enumerate(comparison.summaries):
        r = s.representative()
        if r is None:
            continue
        xs = [w[0] for w in r.waypoints_km]
        ys = [w[1] for w in r.waypoints_km]
        style = "-" if r.feasible else "--"
        label = f"{s.planner}: {r.length_km:.1f} km" + ("" if r.feasible else " (breaks a limit)")
        ax.plot(xs, ys, style, color=colours(i % 10), linewidth=1.8, label=label, zorder=4)
    ax.set_title(f"{comparison.scenario.name}: planners compared (median-length run each)")
    return finish_figure(fig, ax, path)
