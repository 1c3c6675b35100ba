"""
A benchmark plot in OMPL's style
================================

OMPL's Planner Arena draws, for each planner, the distribution of solution length and of time
over repeated runs of one problem. The same plot for antroute's seeded planners over ten seeds of
``paper-four-threats``, with the lattice optimum as a line: the colony reaches it on every seed,
the sampling planners scatter above it.
"""

import matplotlib.pyplot as plt

import antroute

name = "paper-four-threats"
planners = ["aco", "rrt", "rrt-star", "hybrid-astar"]
seeds = range(10)
runs = {p: [antroute.plan(name, p, seed=s) for s in seeds] for p in planners}
optimum = antroute.plan(name, "optimal").length_km

fig, (ax_len, ax_time) = plt.subplots(1, 2, figsize=(11, 4.5), layout="constrained")
ax_len.boxplot(
    [[r.length_km for r in runs[p] if r.feasible] for p in planners], tick_labels=planners
)
ax_len.axhline(optimum, color="tab:red", linestyle="--", label=f"lattice optimum {optimum:.1f} km")
ax_len.set_ylabel("route length (km)")
ax_len.legend(fontsize=8)
ax_time.boxplot([[r.elapsed_ms for r in runs[p]] for p in planners], tick_labels=planners)
ax_time.set_yscale("log")
ax_time.set_ylabel("engine time (ms)")
fig.suptitle(f"{name}: {len(seeds)} seeds per planner")
plt.show()
