"""What the layers above the API use of the engine besides scenarios and plans: its vocabularies
and limits, the route check, the trajectory's waypoints and the flight's engine.

Everything here is the core's (``antroute._core``), with its JSON read into Python values, so that
no module above :mod:`antroute.api` imports the binding.

>>> "tabu" in WALKS and MAX_MAP_CELLS > 0
True
"""

from __future__ import annotations

from typing import Any

from antroute import _core
from antroute._core import FleetFlight as FleetFlightEngine
from antroute._core import Flight as FlightEngine

#: The colony's options, as the core names them (``--heuristic``, ``--pheromone``, ...).
HEURISTICS: list[str] = list(_core.HEURISTICS)
PHEROMONES: list[str] = list(_core.PHEROMONES)
RADAR_MODES: list[str] = list(_core.RADAR_MODES)
VARIANTS: list[str] = list(_core.VARIANTS)
WALKS: list[str] = list(_core.WALKS)
#: What a warm colony may do with its pheromone after a change in flight.
PHEROMONE_STRATEGIES: list[str] = list(_core.PHEROMONE_STRATEGIES)
#: The engine's limits: the most cells of a map, the most ant walks of a run.
MAX_MAP_CELLS: int = _core.MAX_MAP_CELLS
MAX_WALKS: int = _core.MAX_WALKS
MAX_RADARS: int = _core.MAX_RADARS
MAX_NO_FLY_ZONES: int = _core.MAX_NO_FLY_ZONES
#: The heights a terrain may have and a radar's antenna may stand above it, m.
HEIGHT_RANGE_M: tuple[float, float] = tuple(_core.HEIGHT_RANGE_M)
RADAR_HEIGHT_RANGE_M: tuple[float, float] = tuple(_core.RADAR_HEIGHT_RANGE_M)
#: The core's planners only, as (name, summary, seeded, guarantee); OMPL's are
#: :data:`antroute.api.PLANNER_INFO`'s.
CORE_PLANNER_INFO: list[tuple[str, str, bool, str]] = list(_core.PLANNER_INFO)
#: The fleet's planners as (name, summary), in :data:`antroute.api.FLEET_PLANNERS`' order.
FLEET_PLANNER_INFO: list[tuple[str, str]] = list(_core.FLEET_PLANNER_INFO)


def check_route(
    scenario: _core.Scenario,
    waypoints: list[tuple[float, float]],
    altitudes_m: list[float] | None = None,
) -> dict[str, Any]:
    """The checker's metrics of a route over ``scenario`` (length, turns, clearance, exposure,
    violations), as the core's route checker reports them. Over ``[terrain]`` they are the 3D
    checker's (with ``altitudes_m``), the detection too: integrated where the terrain lets each
    radar see the route, at the slant distance from its antenna, as in a plan's result."""
    return _core.check_route(scenario, waypoints, altitudes_m)


def check_fleet(
    routes: list[tuple[str, list[tuple[float, float, float]], list[float]]],
    separation_km: float,
    arrival_window_s: float | None = None,
) -> dict[str, Any]:
    """The fleet checker's figures of timed routes (each its member's name, its points in km,
    3D, and the time at each, s): the least separation and where, the pairs closer than
    ``separation_km``, the arrival spread and the members outside ``arrival_window_s``."""
    return _core.check_fleet(routes, separation_km, arrival_window_s)


def trajectory_waypoints(
    scenario: _core.Scenario, waypoints: list[tuple[float, float]], max_deviation_cells: float
) -> Any:
    """The core's trajectory through ``waypoints`` sampled so that it strays at most
    ``max_deviation_cells`` from its arcs (``{"trajectory": ..., "waypoints": [...]}``)."""
    return _core.trajectory_waypoints(scenario, waypoints, max_deviation_cells)


__all__ = [
    "CORE_PLANNER_INFO",
    "FLEET_PLANNER_INFO",
    "HEIGHT_RANGE_M",
    "HEURISTICS",
    "MAX_MAP_CELLS",
    "MAX_NO_FLY_ZONES",
    "MAX_RADARS",
    "MAX_WALKS",
    "PHEROMONES",
    "PHEROMONE_STRATEGIES",
    "RADAR_HEIGHT_RANGE_M",
    "RADAR_MODES",
    "VARIANTS",
    "WALKS",
    "FleetFlightEngine",
    "FlightEngine",
    "check_fleet",
    "check_route",
    "trajectory_waypoints",
]
