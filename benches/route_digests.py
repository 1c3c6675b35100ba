"""Digests of every route: each preset x core planner x seed, planned and reduced to what a
redesign must keep (the waypoints, the step counts, the per-iteration statistics, the measured
length and the refusal text where a planner does not apply), one line of JSON each.

    python benches/route_digests.py > before.jsonl      # on the old tree
    python benches/route_digests.py > after.jsonl       # on the new one
    diff before.jsonl after.jsonl                       # empty: every route identical

Timings (``elapsed_ms``) and thread counts are left out: they are the machine's, not the route's.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys

import antroute

#: the fields that describe the route and the work that found it, not the machine
KEPT = (
    "status", "termination", "waypoints", "length_km", "steps_total", "steps_first_iteration",
    "per_iteration", "iterations", "path_source", "colony_length_cells", "refined_length_cells",
    "restarts", "feasible", "exposure", "optimal_length_km", "optimality_gap", "warnings",
)  # fmt: skip


def digest(preset: str, planner: str, seed: int, certify: bool) -> dict:
    try:
        r = antroute.plan(preset, planner, seed=seed, certify=certify)
    except antroute.ParameterError as e:
        return {"preset": preset, "planner": planner, "seed": seed, "refused": str(e)}
    d = r.to_dict()
    kept = {k: d.get(k) for k in KEPT}
    text = json.dumps(kept, sort_keys=True, default=repr)
    return {
        "preset": preset, "planner": planner, "seed": seed, "status": d.get("status"),
        "length_km": d.get("length_km"), "steps_total": d.get("steps_total"),
        "sha256": hashlib.sha256(text.encode()).hexdigest()[:16],
    }  # fmt: skip


#: keys left out of every digest (``--drop``): fields a change adds, so that a tree before it
#: and one after give the same lines where nothing else changed
DROPPED: set[str] = set()


def _untimed(value):
    """``value`` without its timings (keys ending in ``_ms`` or ``_s``, ``elapsed``, and ``late``,
    a replan slower than the flight allows, which is the machine's load), nor the keys of
    ``--drop``."""
    if isinstance(value, dict):
        timed = ("threads", "late")
        return {k: _untimed(v) for k, v in value.items()
                if not (k.endswith(("_ms", "_s")) or "elapsed" in k or k in timed
                        or k in DROPPED)}  # fmt: skip
    if isinstance(value, list):
        return [_untimed(v) for v in value]
    return value


def flight_digest(preset: str, planner: str, seed: int) -> dict:
    """A flight of ``preset`` with a pop-up radar on the planned route half way along it, replanned
    by ``planner`` and certified."""
    from antroute.flight import fly, parse_pop_up

    plan = antroute.plan(preset, planner, seed=seed)
    if plan.status != "found":
        return {"preset": preset, "planner": planner, "seed": seed, "status": plan.status}
    middle = plan.waypoints[len(plan.waypoints) // 2]
    event = parse_pop_up(
        f"at_km={plan.length_km / 4:.3f},center={middle[0]},{middle[1]},radius=0.6"
    )
    try:
        out = fly(preset, [event], planner=planner, seed=seed, certify=True)
    except (antroute.ParameterError, antroute.ScenarioError) as e:
        return {"preset": preset, "planner": planner, "seed": seed, "refused": str(e)}
    report = out["flight"]
    text = json.dumps(_untimed(out), sort_keys=True, default=repr)
    return {
        "preset": preset, "planner": planner, "seed": seed, "flight": True,
        "feasible": report.get("feasible"), "flown_km": report.get("flown_km"),
        "sha256": hashlib.sha256(text.encode()).hexdigest()[:16],
    }  # fmt: skip


def one_uav_presets() -> list[str]:
    """The presets of one UAV (the fleets have digests of their own, `fleet_digest`)."""
    return [p for p, _ in antroute.list_presets() if not antroute.load_scenario(p).member_names]


def fleet_digest(preset: str, planner: str) -> dict:
    """A fleet preset planned by ``planner``: every member's route and the fleet's figures."""
    r = antroute.plan(preset, planner, seed=0)
    kept = {"fleet": {k: getattr(r, k) for k in ("status", "cost_km", "min_separation_km",
                                                   "separation_violations", "arrival_spread_s",
                                                   "termination")},
            "members": [{k: m.to_dict().get(k) for k in KEPT} for m in r.members]}  # fmt: skip
    text = json.dumps(kept, sort_keys=True, default=repr)
    return {
        "preset": preset, "planner": planner, "fleet": True, "cost_km": r.cost_km,
        "sha256": hashlib.sha256(text.encode()).hexdigest()[:16],
    }  # fmt: skip


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=2, help="seeds 0 .. N-1 (default 2)")
    ap.add_argument("--certify", action="store_true", help="also certify each route")
    ap.add_argument(
        "--flights", action="store_true", help="also fly each preset with a pop-up (aco, optimal)"
    )
    ap.add_argument(
        "--drop", default="", metavar="KEYS",
        help="comma-separated keys left out of every digest (fields a change adds)",
    )  # fmt: skip
    args = ap.parse_args()
    DROPPED.update(k for k in args.drop.split(",") if k)
    if args.flights:
        for preset in one_uav_presets():
            for planner in ("aco", "optimal"):
                for seed in range(args.seeds):
                    print(json.dumps(flight_digest(preset, planner, seed), sort_keys=True),
                          flush=True)  # fmt: skip
    for preset in one_uav_presets():
        for planner in antroute.PLANNERS:
            for seed in range(args.seeds):
                line = digest(preset, planner, seed, args.certify)
                print(json.dumps(line, sort_keys=True), flush=True)
    for preset, _ in antroute.list_presets():
        if antroute.load_scenario(preset).member_names:
            for planner in (*antroute.FLEET_PLANNERS, "optimal"):
                print(json.dumps(fleet_digest(preset, planner), sort_keys=True), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
