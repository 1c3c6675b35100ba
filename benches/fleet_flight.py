"""The replan times of a fleet's flight: each fleet preset flown with a pop-up radar on the
lead's planned route (at several places along it, each known when the lead is half way there),
every member it touches replanned by the space-time search clear of the others' timed routes.
Prints one JSON line per preset: the replans' median and longest time (ms), how many, and how
many flights stayed separated and feasible.

    PYTHONPATH=python .venv/bin/python benches/fleet_flight.py [--places 5]
"""

from __future__ import annotations

import argparse
import json
import statistics

import antroute
from antroute.flight import fly_fleet

PRESETS = {"fleet-four-threats": 1.0, "fleet-terrain-ridge": 2.0}


def flights(preset: str, radius: float, places: int) -> dict:
    plan = antroute.plan(preset, "prioritised")
    lead = plan.members[0]
    n = len(lead.waypoints)
    times, feasible, touched = [], 0, []
    for k in range(places):
        i = int(n * (0.3 + 0.4 * k / max(places - 1, 1)))
        x, y = lead.waypoints[i]
        event = {"at_s": lead.time_s[i] / 2, "radar": {"center": [x, y], "radius": radius}}
        out = fly_fleet(preset, [event])
        for m in out["members"]:
            times += m["replans_ms"]
        touched.append(len(out["fleet"]["events"][0]["replanned"]))
        feasible += out["fleet"]["feasible"]
    return {
        "preset": preset,
        "flights": places,
        "feasible": feasible,
        "replans": len(times),
        "members_replanned": touched,
        "median_ms": round(statistics.median(times), 1) if times else None,
        "worst_ms": round(max(times), 1) if times else None,
    }


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--places", type=int, default=5, help="pop-up places per preset (default 5)")
    args = p.parse_args()
    for preset, radius in PRESETS.items():
        print(json.dumps(flights(preset, radius, args.places)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
