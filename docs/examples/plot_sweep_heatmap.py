"""
A parameter sweep's heat map
============================

The paper's Table 7 varies the colony's exponents. Here the paper's own algorithm
(``variant="paper"``) on ``paper-three-threats`` over a grid of alpha (pheromone) and beta
(visibility), three seeds each, with the mean route length in each cell. ``antroute sweep``
runs such grids at scale (resumable, on a process pool or a Dask cluster) into SQLite; this
script runs a small one in process.
"""

import matplotlib.pyplot as plt
import numpy as np

import antroute

alphas = [0.5, 1, 2, 4]
betas = [0.25, 0.5, 1, 2]
seeds = range(3)
mean_km = np.zeros((len(betas), len(alphas)))
for i, beta in enumerate(betas):
    for j, alpha in enumerate(alphas):
        lengths = [
            antroute.plan(
                "paper-three-threats",
                "aco",
                seed=s,
                variant="paper",
                alpha=alpha,
                beta=beta,
                ants=20,
                iterations=50,
            ).length_km
            for s in seeds
        ]
        mean_km[i, j] = np.mean(lengths)

fig, ax = plt.subplots(figsize=(6.5, 5), layout="constrained")
image = ax.imshow(mean_km, origin="lower", cmap="viridis_r")
ax.set_xticks(range(len(alphas)), [str(a) for a in alphas])
ax.set_yticks(range(len(betas)), [str(b) for b in betas])
ax.set_xlabel("alpha (pheromone exponent)")
ax.set_ylabel("beta (visibility exponent)")
for i in range(len(betas)):
    for j in range(len(alphas)):
        ax.text(j, i, f"{mean_km[i, j]:.0f}", ha="center", va="center", color="w", fontsize=9)
fig.colorbar(image, ax=ax, label="mean route length (km)")
ax.set_title("variant=paper on paper-three-threats, 3 seeds a cell")
plt.show()
