"""
A 3D route over a DEM, with its profile
=======================================

``terrain-jacksboro`` lays the paper's problem over a real elevation model, the USGS Jacksboro
fault DEM that matplotlib ships. Over terrain a radar sees the UAV only where the ground does not
hide it, so the exact 3D optimum (``optimal``) may fly inside a radar's 2D circle, low behind a
ridge. The map shows the route coloured by its height above the ground; the profile below shows
the terrain along the track, the route's altitude and each radar's masking altitude (the lowest
altitude it sees).
"""

import matplotlib.pyplot as plt

import antroute
from antroute.viz.map import plot_result

result = antroute.plan("terrain-jacksboro", "optimal")
print(f"feasible: {result.feasible}, 3D length {result.length_km:.2f} km")
print(f"lowest height above the ground: {result.min_agl_m:.1f} m")
plot_result(result)
plt.show()
