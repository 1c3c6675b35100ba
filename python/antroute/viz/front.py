"""The figure of an exact front (:func:`antroute.pareto`): the front itself (length against
detection probability, its knee and the paper's forbid-mode route marked), and the map with a
few of the front's routes, coloured from the shortest to the least detected."""

from __future__ import annotations

import os
from typing import Any

from antroute.viz.common import finish_figure, map_extent, new_figure
from antroute.viz.map import draw_map


def shown_routes(front: list[dict[str, Any]], count: int) -> list[int]:
    """The indices of at most ``count`` routes spread along the front: both ends, and between
    them evenly by index."""
    n = len(front)
    if n <= count:
        return list(range(n))
    if count <= 1:
        return [0][:count]
    return sorted({round(i * (n - 1) / (count - 1)) for i in range(count)})


def plot_front(
    report: dict[str, Any], path: str | os.PathLike[str] | None = None, routes: int = 5
) -> Any:
    """The front of ``report`` (as :func:`antroute.pareto` gives it) beside the map with
    ``routes`` of its routes; saved to ``path`` when given. Returns the figure."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    fig, ax_front = new_figure(path, (12.5, 5.5))
    fig.clf()
    ax_front = fig.add_subplot(1, 2, 1)
    ax_map = fig.add_subplot(1, 2, 2)
    front = report["front"]
    lengths = [p["length_km"] for p in front]
    detections = [p["detection"] for p in front]
    ax_front.step(lengths, detections, where="post", color="0.3", linewidth=1)
    ax_front.plot(lengths, detections, ".", color="0.2", markersize=3,
                  label=f"exact front ({len(front)} routes)")  # fmt: skip
    knee = report.get("knee")
    if knee is not None:
        p = front[knee]
        ax_front.plot(p["length_km"], p["detection"], "o", color="tab:purple", markersize=9,
                      label="knee")  # fmt: skip
    forbid = report.get("forbid_route")
    if forbid is not None:
        ax_front.plot(forbid["length_km"], forbid["detection"], "s", color="tab:red",
                      markersize=8, label="forbid mode (the paper's constraint)")  # fmt: skip
    ax_front.set_xlabel("route length (km)")
    ax_front.set_ylabel("detection probability")
    ax_front.set_title(f"{report['scenario']}: length against detection")
    ax_front.grid(True, alpha=0.3)
    ax_front.legend(fontsize=8)
    scenario = report["scenario_definition"]
    draw_map(ax_map, scenario)
    _, km, _ = map_extent(scenario)
    chosen = shown_routes(front, routes)
    colours = plt.colormaps["viridis"]
    norm = Normalize(0, max(len(front) - 1, 1))
    for i in chosen:
        p = front[i]
        xs = [w[0] * km for w in p["waypoints"]]
        ys = [w[1] * km for w in p["waypoints"]]
        ax_map.plot(xs, ys, "-", color=colours(norm(i)), linewidth=1.8,
                    label=f"{p['length_km']:.1f} km, P(detect) {p['detection']:.3f}")  # fmt: skip
        ax_front.plot(p["length_km"], p["detection"], "o", color=colours(norm(i)), markersize=6)
    ax_map.set_title("routes of the front")
    return finish_figure(fig, ax_map, path)
