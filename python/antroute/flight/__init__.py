"""Flying a plan: the simulation with threats that appear in flight
(:mod:`~antroute.flight.simulation`; a fleet's, :mod:`~antroute.flight.fleet`) and a flight
dynamics model's track (:mod:`~antroute.flight.dynamics`). The pictures of a flight are
:mod:`antroute.viz.flight`'s."""

from antroute.flight.fleet import FleetFlight, fly, fly_fleet
from antroute.flight.simulation import (
    DEFAULT_REACTION_S,
    DEFAULT_TIME_LIMIT_S,
    PHEROMONE_STRATEGIES,
    Flight,
    parse_pop_up,
)

__all__ = [
    "DEFAULT_REACTION_S",
    "DEFAULT_TIME_LIMIT_S",
    "PHEROMONE_STRATEGIES",
    "FleetFlight",
    "Flight",
    "fly",
    "fly_fleet",
    "parse_pop_up",
]
