"""OMPL's optimising planners as baselines: RRT*, Informed RRT* and BIT* (through OMPL's Python
wheel, ``pip install 'antroute[ompl]'``) over a Dubins space of the scenario's R_min, each path
measured by antroute's own independent checker like every other planner's.

The problem OMPL is given is antroute's: the map's lattice points as the bounds, the radar areas
(radius plus margin) and no-fly zones (plus margin) as invalid states, a forward-only Dubins car
of radius R_min (eq. 3) as the motion, the start with its allowed headings and the target at any
heading, and the path length as the objective. OMPL validates a motion by checking states a
resolution ``h`` apart along it; an obstacle is inflated so that an accepted motion provably keeps
out of it with room to spare (a curve of curvature at most 1 / R_min strays at most
h^2 / (8 R_min) from the chord of two checked states, and a chord of length h between two points
outside a circle of radius r + h^2 / (8 r) keeps out of the circle of radius r; a polygon's
corner is a circle of radius 0, so zones are inflated by h). The path OMPL returns is sampled at
most ``h`` apart and that polyline is the route: the checker tests it exactly, and a route it
refuses is reported infeasible, never hidden.

OMPL's planners are anytime: ``time_limit_s`` is their budget, and they return their best path so
far when it runs out. They are seeded (``seed``), but a wall-clock budget makes the number of
iterations, and so the path, depend on the machine's speed: the same seed need not give the same
route. Give ``iterations`` as well and the run stops after that many iterations (or at the time
limit, whichever comes first): then the same seed gives the same route on any machine that is
not so slow that the time limit comes first (``termination`` says which did). PRM and PRM* are
not offered: their roadmap treats a Dubins edge as two-way, so their paths entered radar circles.
"""

from __future__ import annotations

import gc
import math
import time
from typing import Any

import numpy as np

from antroute import _core
from antroute.api.track_clearance import inside, point_edge_distances

#: antroute's planner name -> OMPL's geometric planner class.
PLANNERS = {
    "ompl:rrtstar": "RRTstar",
    "ompl:informed-rrtstar": "InformedRRTstar",
    "ompl:bitstar": "BITstar",
}
#: One line per planner, as the core's registry describes its own.
SUMMARIES = {
    "ompl:rrtstar": "OMPL's RRT* over a Dubins space of R_min (an anytime baseline, optional)",
    "ompl:informed-rrtstar": "OMPL's Informed RRT* over a Dubins space of R_min (optional)",
    "ompl:bitstar": "OMPL's BIT* over a Dubins space of R_min (optional)",
}
#: The parameters an OMPL planner takes, with their defaults and allowed ranges.
DEFAULTS = {"time_limit_s": 1.0, "iterations": None, "resolution_km": None, "headings": 16}
LIMITS = {
    "time_limit_s": (1e-3, 1e6),
    "iterations": (1, 1e9),
    "resolution_km": (1e-4, 1e3),
    "headings": (1, 64),
}
WHOLE = ("iterations", "headings")


def unavailable() -> str | None:
    """Why OMPL's planners cannot run here (one line), or None when they can."""
    try:
        import ompl.base
        import ompl.geometric  # noqa: F401
    except ImportError as e:
        return (
            f"OMPL's Python wheel is not installed ({e}); pip install 'antroute[ompl]' "
            "adds ompl:rrtstar, ompl:informed-rrtstar and ompl:bitstar"
        )
    return None


def resolve_parameters(planner: str, parameters: dict[str, Any]) -> dict[str, Any]:
    """The planner's parameters with the defaults filled in, each checked against its range."""
    if planner not in PLANNERS:
        raise _core.ParameterError(
            f"parameter `planner`: unknown planner `{planner}` (OMPL's: {', '.join(PLANNERS)})"
        )
    unknown = sorted(set(parameters) - set(DEFAULTS))
    if unknown:
        raise _core.ParameterError(
            f"parameter `{unknown[0]}`: unknown key `{unknown[0]}` for {planner} "
            f"(allowed: {', '.join(DEFAULTS)})"
        )
    out = {**DEFAULTS, **parameters}
    for name, (lo, hi) in LIMITS.items():
        value = out[name]
        if value is None:
            continue
        whole = name in WHOLE
        ok = (
            not isinstance(value, bool)
            and isinstance(value, int | float)
            and math.isfinite(value)
            and lo <= value <= hi
            and (not whole or float(value).is_integer())
        )
        if not ok:
            kind = "a whole number" if whole else "a number"
            raise _core.ParameterError(
                f"parameter `{name}`: must be {kind} from {lo:g} to {hi:g}, got {value!r}"
            )
    return out


class _World:
    """The scenario's forbidden areas in km, inflated for a validation resolution ``h``."""

    def __init__(self, definition: dict[str, Any], r_min_km: float, h: float):
        m = definition["map"]
        km = m["cell_km"]
        cols, rows = m["cells"]
        ox, oy = m.get("origin") or [-(cols // 2), -(rows // 2)]
        sag = h * h / (8.0 * r_min_km)
        margin = definition.get("threat", {}).get("margin_km", 0.0) or 0.0
        # the map: the rectangle of the lattice points, where the checker wants every waypoint
        self.bounds = (ox * km, (ox + cols - 1) * km, oy * km, (oy + rows - 1) * km)
        radars = definition.get("radar", [])
        self.centres = np.array([[r["center"][0] * km, r["center"][1] * km] for r in radars])
        radii = np.array(
            [r["radius"] * km + r.get("margin_km", margin) for r in radars], dtype=float
        )
        # the curve keeps out of r + h^2 / (8 r), so the route's chords between its samples
        # (h apart on the curve) keep out of r
        self.radii2 = (radii + sag + h * h / (4.0 * np.maximum(radii, 1e-9))) ** 2
        self.zones = []
        for z in definition.get("no_fly", []):
            poly = np.array(z["polygon"], dtype=float) * km
            self.zones.append((poly, z.get("margin_km", margin) + h + sag))

    def valid(self, x: float, y: float) -> bool:
        x0, x1, y0, y1 = self.bounds
        if not (x0 <= x <= x1 and y0 <= y <= y1):
            return False
        if len(self.centres):
            d2 = (self.centres[:, 0] - x) ** 2 + (self.centres[:, 1] - y) ** 2
            if (d2 < self.radii2).any():
                return False
        return all(not _near_polygon(poly, x, y, keep) for poly, keep in self.zones)


def _near_polygon(poly: np.ndarray, x: float, y: float, keep: float) -> bool:
    """True when (x, y) lies inside the polygon or within ``keep`` of its boundary."""
    point = np.array([[x, y]])
    if (point_edge_distances(point, poly, np.roll(poly, -1, axis=0)) < keep).any():
        return True
    return bool(inside(poly, point)[0])


def _without_repeats(waypoints: list[list[float]]) -> list[list[float]]:
    """The waypoints without a point that repeats the one before it (a leg of length 0 has no
    heading); the last point, the target, is kept as it is."""
    out = [waypoints[0]]
    for w in waypoints[1:-1]:
        if math.dist(w, out[-1]) > 1e-9:
            out.append(w)
    if len(out) > 1 and math.dist(waypoints[-1], out[-1]) <= 1e-9:
        out[-1] = waypoints[-1]
    else:
        out.append(waypoints[-1])
    return out


def _headings(definition: dict[str, Any], count: int, inset: float) -> list[float]:
    """The start headings OMPL may take (radians): the scenario's rule, sampled ``count`` times.

    The route's first leg is a chord of the curve: it heads up to half the curve's turn along
    it away from the start state's yaw, so a range's ends are moved ``inset`` radians inwards
    (h / R_min, twice that half turn for a chord of length h) to keep the first leg inside it."""
    uav = definition.get("uav", {})
    if uav.get("start_heading_deg") is not None:
        return [math.radians(uav["start_heading_deg"])]
    rule = uav.get("start_heading_range_deg")
    if rule is None or rule[1] - rule[0] >= 360.0:
        return [2 * math.pi * k / count for k in range(count)]
    lo, hi = (math.radians(v) for v in rule)
    span = (hi - lo) % (2 * math.pi)  # counter-clockwise from lo
    if span <= 2 * inset:
        return [lo + span / 2]
    lo, span = lo + inset, span - 2 * inset
    return [lo + span * k / max(1, count - 1) for k in range(count)]


def plan(
    scenario: Any, planner: str, seed: int, parameters: dict[str, Any], certify: bool
) -> dict[str, Any]:
    """Plan ``scenario`` with OMPL's ``planner``; the result as the core's JSON result dict."""
    reason = unavailable()
    if reason is not None:
        raise _core.ParameterError(f"parameter `planner`: {planner}: {reason}")
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    params = resolve_parameters(planner, parameters)
    definition = scenario.to_dict()
    if definition.get("terrain") is not None:
        raise _core.ParameterError(
            f"parameter `planner`: {planner} plans in 2D; the scenario has [terrain] (use "
            "optimal or aco, which plan over it)"
        )
    if definition.get("obstacles"):
        raise _core.ParameterError(
            f"parameter `planner`: {planner} does not take obstacle rasters yet"
        )
    if definition.get("threat", {}).get("mode") == "risk":
        raise _core.ParameterError(
            f'parameter `planner`: {planner} does not plan in risk mode (mode = "risk"); '
            "plan with optimal (the route of the exact front the budget selects) or aco (that "
            "of the colonies' front)"
        )
    km = definition["map"]["cell_km"]
    r_min = scenario.r_min_km
    h = params["resolution_km"] or min(0.2, km / 10.0)
    world = _World(definition, r_min, h)
    started = time.perf_counter()
    ou.setLogLevel(ou.LOG_NONE)
    ou.RNG.setSeed(int(seed) % 2**31)
    space = ob.DubinsStateSpace(r_min, False)
    bounds = ob.RealVectorBounds(2)
    x0, x1, y0, y1 = world.bounds
    bounds.setLow(0, x0), bounds.setHigh(0, x1), bounds.setLow(1, y0), bounds.setHigh(1, y1)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    si.setStateValidityChecker(lambda s: world.valid(s.getX(), s.getY()))
    si.setStateValidityCheckingResolution(h / space.getMaximumExtent())
    si.setup()
    pdef = ob.ProblemDefinition(si)
    sx, sy = (v * km for v in definition["start"])
    tx, ty = (v * km for v in definition["target"])
    for yaw in _headings(definition, params["headings"], h / r_min):
        s = space.allocState()
        s.setX(sx), s.setY(sy), s.setYaw(yaw)
        pdef.addStartState(s)
    goals = ob.GoalStates(si)
    for k in range(params["headings"]):
        g = space.allocState()
        g.setX(tx), g.setY(ty), g.setYaw(2 * math.pi * k / params["headings"])
        goals.addState(g)
    pdef.setGoal(goals)
    pdef.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
    algorithm = getattr(og, PLANNERS[planner])(si)
    algorithm.setProblemDefinition(pdef)
    algorithm.setup()
    asked = [0]
    if params["iterations"] is None:
        algorithm.solve(float(params["time_limit_s"]))
    else:
        # the planner asks its termination condition once an iteration: a count of those asks
        # makes the run, and so the path, the same for the same seed on any machine
        def enough() -> bool:
            asked[0] += 1
            return asked[0] > params["iterations"]

        stop = ob.plannerOrTerminationCondition(
            ob.PlannerTerminationCondition(enough),
            ob.timedPlannerTerminationCondition(float(params["time_limit_s"])),
        )
        algorithm.solve(stop)
        del stop
    waypoints: list[list[float]] = []
    if pdef.hasExactSolution():
        path = pdef.getSolutionPath()
        # the states OMPL's motion validator checked: at most h apart along the curve
        path.interpolate()
        # between two checked states the curve may stray beyond the map's edge by at most
        # h^2 / (8 R_min): such a sample is moved onto the edge
        x0, x1, y0, y1 = world.bounds
        waypoints = [[min(max(path.getState(i).getX(), x0), x1) / km,
                      min(max(path.getState(i).getY(), y0), y1) / km]
                     for i in range(path.getStateCount())]  # fmt: skip
        waypoints[0], waypoints[-1] = list(definition["start"]), list(definition["target"])
        # a planner may end its path with the goal state twice (Informed RRT* does): a leg of
        # length 0 has no heading, so repeated states are dropped
        waypoints = _without_repeats(waypoints)
    elapsed_ms = (time.perf_counter() - started) * 1e3
    # the validity checker and OMPL's objects hold each other: free them now, not at exit (where
    # the bindings would report them as leaked)
    del algorithm, pdef, goals, si, space
    gc.collect()
    counted = params["iterations"] is not None and asked[0] > params["iterations"]
    run = {
        "termination": "max_iterations" if counted else "time_limit",
        "iterations": asked[0] - 1 if counted else None,
    }
    return _result(scenario, definition, planner, seed, params, waypoints, elapsed_ms, certify,
                   run)  # fmt: skip


def _times_s(waypoints: list[list[float]], cell_km: float, speed_kmh: float) -> list[float]:
    """Seconds from the start at every waypoint, flown at ``speed_kmh`` (a result's ``time_s``)."""
    if not waypoints:
        return []
    legs = np.hypot(*np.diff(np.asarray(waypoints, dtype=np.float64), axis=0).T) * cell_km
    return [0.0, *(np.cumsum(legs) / speed_kmh * 3600.0).tolist()]


def _result(scenario, definition, planner, seed, params, waypoints, elapsed_ms, certify, run):
    """The result dict of an OMPL path, measured by antroute's independent checker."""
    km = definition["map"]["cell_km"]
    data: dict[str, Any] = {
        "scenario": definition["name"],
        "scenario_definition": definition,
        "planner": planner,
        "seed": seed,
        "parameters": params,
        "status": "found" if waypoints else "no_path",
        # why OMPL stopped (its budget of time, or of iterations when given one) and, for the
        # latter, how many it ran; the colony's figures, which a sampling planner has not, as None
        **run,
        "ants": None,
        "steps_total": None,
        "steps_first_iteration": None,
        "per_iteration": [],
        "path_source": None,
        "colony_length_cells": None,
        "refined_length_cells": None,
        "restarts": None,
        "pheromone_max": None,
        "waypoints": waypoints,
        "waypoints_km": [[x * km, y * km] for x, y in waypoints],
        "time_s": _times_s(waypoints, km, definition["uav"]["speed_kmh"]),
        "elapsed_ms": elapsed_ms,
        "threads": 1,
        "cell_km": km,
        "r_min_km": scenario.r_min_km,
        "r_min_paper_km": scenario.r_min_paper_km,
        "r_min_level_km": scenario.r_min_level_km,
        "turn_model": scenario.turn_model,
        "turn_limit_deg": definition["uav"].get("turn_limit_deg", 30.0),
        "warnings": list(scenario.warnings),
    }
    if waypoints:
        metrics = _core.check_route(scenario, [tuple(w) for w in waypoints])
        # the result has the core's fields (`_core.RESULT_FIELDS`): the checker's own keys that
        # a plan's result does not carry are dropped (its violations are counted, not listed)
        metrics.pop("endpoints_ok", None)
        metrics.pop("violations", None)
        data.update(metrics)
    else:
        data.update(feasible=False, length_km=None, length_cells=None, headings_deg=[],
                    max_turn_deg=None, turn_violations=0, threat_violations=0,
                    no_fly_violations=0, bounds_violations=0, min_clearance_km=None,
                    exposure=None, detection=None, detection_by_radar=None,
                    detection_scans=None, budget_violations=0)  # fmt: skip
    if certify:
        optimum = _core.plan(scenario, "optimal", "{}", 0, None, False, False, None, 0.05,
                             False)[0]  # fmt: skip
        best = optimum["length_km"] if optimum["status"] == "found" else None
        data["optimal_length_km"] = best
        data["optimal_status"] = optimum["status"]
        if best and data.get("length_km") is not None:
            data["optimality_gap"] = data["length_km"] / best - 1.0
    return data
