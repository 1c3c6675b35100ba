"""
A flight replanned round a pop-up radar
=======================================

The paper's section 4.8.3: a radar pops up on the route ahead. The UAV keeps flying while it
replans from a commit point beyond its reaction distance, so the turn limit holds across the
switch; the flown path is then checked against every threat from the moment it was known.
"""

import matplotlib.pyplot as plt

from antroute.flight import fly, parse_pop_up
from antroute.viz.flight import plot_flight

pop_up = parse_pop_up("at_km=40,center=2,3,radius=3")
report = fly("paper-four-threats", [pop_up], planner="aco", seed=0)
flight = report["flight"]
event = flight["events"][0]
print(f"status: {flight['status']}, feasible: {flight['feasible']}")
print(f"event at {event['at_km']:.0f} km: {event['status']} in {event['replan_ms']:.2f} ms")
print(f"flown {flight['flown_length_km']:.1f} km (planned {flight['planned_length_km']:.1f} km)")
plot_flight(flight, "paper-four-threats", planned=report["planned_waypoints"])
plt.show()
