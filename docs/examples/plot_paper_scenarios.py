"""
The paper's scenarios
=====================

The six flat scenarios of the paper's section 4 (Figures 2 and 5 to 9), each planned by the
default colony (a MAX-MIN ant system on the turn-limited lattice) at the paper's budget of 50
ants and 200 iterations, beside the proven lattice optimum (``--certify``).
"""

import json

import matplotlib.pyplot as plt

import antroute
from antroute.viz.map import draw_map

presets = [
    "paper-threat-free",
    "paper-two-transverse",
    "paper-two-longitudinal",
    "paper-two-adjusted",
    "paper-three-threats",
    "paper-four-threats",
]
fig, axes = plt.subplots(2, 3, figsize=(13, 8.5), layout="constrained")
for name, ax in zip(presets, axes.flat, strict=True):
    result = antroute.plan(name, "aco", seed=0, ants=50, iterations=200, certify=True)
    scenario = json.loads(antroute.load_scenario(name).to_json())
    draw_map(ax, scenario)
    route = result.waypoints_km_array
    ax.plot(route[:, 0], route[:, 1], color="tab:purple", linewidth=2, label="colony route")
    gap = 100 * result.optimality_gap
    ax.set_title(f"{name}\n{result.length_km:.1f} km, gap to the optimum {gap:.2f} %", fontsize=9)
axes.flat[0].legend(loc="upper left", fontsize=7)
plt.show()
