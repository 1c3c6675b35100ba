"""Route figures in the style of the paper's: radar areas in grey over the pheromone map, the
route, start and target, axes in km. matplotlib is imported only when a figure is drawn."""

from __future__ import annotations

import json
import os
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from antroute.api import PlanResult


def _scenario_dict(result: PlanResult) -> dict[str, Any]:
    return json.loads(result.source_scenario.to_json())


def draw_map(ax: Any, scenario: dict[str, Any], pheromone: Any = None) -> None:
    """Draw the map of a scenario (as ``Scenario.to_json`` gives it) on matplotlib axes, in km."""
    from matplotlib.patches import Circle, Polygon

    km = scenario["map"]["cell_km"]
    cols, rows = scenario["map"]["cells"]
    ox, oy = scenario["map"].get("origin") or [-(cols // 2), -(rows // 2)]
    extent = [(ox - 0.5) * km, (ox + cols - 0.5) * km, (oy - 0.5) * km, (oy + rows - 0.5) * km]
    if pheromone is not None:
        image = ax.imshow(
            pheromone, origin="lower", extent=extent, cmap="YlOrBr", interpolation="nearest"
        )
        ax.figure.colorbar(image, ax=ax, shrink=0.8, label="pheromone")
    for i, radar in enumerate(scenario.get("radar", [])):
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
    sx, sy = scenario["start"]
    tx, ty = scenario["target"]
    ax.plot(sx * km, sy * km, "^", color="tab:green", markersize=11, label="start", zorder=5)
    ax.plot(tx * km, ty * km, "*", color="tab:red", markersize=15, label="target", zorder=5)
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


def finish_figure(fig: Any, ax: Any, path: Any) -> Any:
    """Legend and layout; save to ``path`` (and close) when given. Returns the figure."""
    ax.legend(loc="upper left", fontsize=8, framealpha=0.85)
    fig.tight_layout()
    if path is not None:
        import matplotlib.pyplot as plt

        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig


def plot_result(result: PlanResult, path: str | os.PathLike[str] | None = None) -> Any:
    """Draw a planned route over its threat map; save it to ``path`` if given.

    Returns the matplotlib figure.
    """
    scenario = _scenario_dict(result)
    fig, ax = new_figure(path, (7.5, 6.5))
    draw_map(ax, scenario, result.pheromone)
    if result.waypoints:
        xs = [w[0] for w in result.waypoints_km]
        ys = [w[1] for w in result.waypoints_km]
        colour = "tab:blue" if result.feasible else "magenta"
        ax.plot(xs, ys, "-o", color=colour, linewidth=2, markersize=3, label="route", zorder=4)
    trajectory = getattr(result, "trajectory", None)
    if trajectory is not None:
        km = result.cell_km
        xs = [p[0] * km for p in trajectory["points"]]
        ys = [p[1] * km for p in trajectory["points"]]
        label = f"flyable trajectory ({trajectory['length_km']:.1f} km)"
        ax.plot(xs, ys, "-", color="tab:green", linewidth=1.6, label=label, zorder=5)
    if result.status == "found":
        verdict = "feasible" if result.feasible else "INFEASIBLE"
        detail = f"{result.length_km:.1f} km, max turn {result.max_turn_deg:.1f} deg, {verdict}"
    else:
        detail = "no feasible route"
    ax.set_title(f"{result.scenario} ({result.planner}): {detail}", fontsize=10)
    return finish_figure(fig, ax, path)
