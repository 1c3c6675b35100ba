"""
Planners compared on one problem
================================

Every planner of antroute on ``paper-four-threats``, each measured by the same independent
checker and against the same certificate, the exact lattice optimum (``optimal``). The
continuous planners (``theta-star``, ``rrt-star``) leave the lattice and may come out slightly
shorter than its optimum; ``astar`` ignores the turn limit and its violations are counted.
``antroute compare`` prints the same figures as a table.
"""

import json

import matplotlib.pyplot as plt

import antroute
from antroute.viz.map import draw_map

name = "paper-four-threats"
planners = ["aco", "optimal", "astar", "theta-star", "hybrid-astar", "rrt-star"]
results = {p: antroute.plan(name, p, seed=0, certify=True) for p in planners}

fig, (ax_map, ax_bar) = plt.subplots(1, 2, figsize=(13, 5.5), layout="constrained")
draw_map(ax_map, json.loads(antroute.load_scenario(name).to_json()))
for (planner, r), colour in zip(results.items(), plt.cm.tab10.colors, strict=False):
    route = r.waypoints_km_array
    ax_map.plot(route[:, 0], route[:, 1], color=colour, linewidth=1.8, label=planner)
ax_map.legend(loc="upper left", fontsize=8)
ax_map.set_title("each planner's route")

gaps = [100 * results[p].optimality_gap for p in planners]
bars = ax_bar.bar(planners, gaps, color=plt.cm.tab10.colors[: len(planners)])
for bar, p in zip(bars, planners, strict=True):
    r = results[p]
    note = "feasible" if r.feasible else f"{r.turn_violations} turn viol."
    ax_bar.annotate(
        note,
        (bar.get_x() + bar.get_width() / 2, bar.get_height()),
        ha="center",
        va="bottom",
        fontsize=8,
    )
ax_bar.axhline(0, color="0.3", linewidth=0.8)
ax_bar.set_ylabel("gap to the lattice optimum (%)")
ax_bar.set_title("length against the certificate")
plt.show()
