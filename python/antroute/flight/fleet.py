"""Flying a fleet: the fleet planned before take-off by a fleet planner (``prioritised`` or
``cbs``), each member flying its route, and at an event the members whose remaining route it
touches replanned one at a time in member order, each clear of the others' timed routes
(prioritised replanning). See docs/guide/fleet.md, "Flying a fleet".

>>> import antroute
>>> out = antroute.flight.fly_fleet("fleet-four-threats", [])
>>> out["fleet"]["status"], [m["name"] for m in out["members"]]
('arrived', ['lead', 'wing-1', 'wing-2', 'wing-3'])
"""

from __future__ import annotations

import json
from typing import Any

from antroute.api import engine, load_scenario
from antroute.errors import ParameterError
from antroute.flight import simulation
from antroute.flight.simulation import DEFAULT_REACTION_S, DEFAULT_TIME_LIMIT_S, check_finite

#: The fleet planners a fleet flies with (the first is the default).
FLEET_FLIGHT_PLANNERS = tuple(name for name, _ in engine.FLEET_PLANNER_INFO)


class FleetFlight:
    """A fleet's flight, driven in steps of time (s from the fleet's start).

    Parameters
    ----------
    scenario : Scenario, preset name or path
        A scenario with ``[[member]]`` (without, a fleet of one: today's flight, replanned by
        ``optimal``).
    planner : {"prioritised", "cbs"}
        The fleet planner of the plan before take-off; a one-UAV planner's name is refused.
    seed, sensor_range_km, reaction_s, certify, flight_time_limit_s
        As :class:`antroute.Flight`'s; the sensor range is the fleet's (a data link): a pop-up is
        known once any member in the air is within range of it. The time limit bounds the whole
        fleet's engine time, its estimated work counting every member.
    **parameters
        The fleet planner's parameters (``orders``, ``max_nodes``, ``max_labels``, ...).
    """

    def __init__(
        self,
        scenario: Any,
        planner: str = "prioritised",
        seed: int = 0,
        *,
        sensor_range_km: float | None = None,
        reaction_s: float = DEFAULT_REACTION_S,
        certify: bool = False,
        flight_time_limit_s: float = DEFAULT_TIME_LIMIT_S,
        **parameters: Any,
    ):
        self.scenario = load_scenario(scenario)
        self._inner = engine.FleetFlightEngine(
            self.scenario,
            planner,
            json.dumps(parameters),
            int(seed),
            None if sensor_range_km is None else float(sensor_range_km),
            float(reaction_s),
            bool(certify),
            float(flight_time_limit_s),
        )

    def advance_to(self, t_s: float) -> None:
        """Fly the fleet to ``t_s`` seconds from its start, taking in every event known on the
        way."""
        self._inner.advance_to(float(t_s))

    def add_event(self, event: dict[str, Any]) -> int:
        """Add an event with the ``[[event]]`` keys (a fleet's happen at ``at_s``); its index."""
        check_finite(event, "event")
        return self._inner.add_event(json.dumps(event))

    @property
    def names(self) -> list[str]:
        return self._inner.names()

    @property
    def now_s(self) -> float:
        return self._inner.now_s()

    @property
    def end_s(self) -> float:
        """When the last member is due at its target on the routes the members have now, s."""
        return self._inner.end_s()

    @property
    def arrived(self) -> bool:
        return self._inner.arrived()

    @property
    def report(self) -> dict[str, Any]:
        """The record: ``fleet`` (the fleet checker's figures of the flown paths, the replans,
        every event) and ``members`` (each a one-UAV flight's record with ``name``,
        ``departure_s``, ``speed_kmh``, ``time_s`` per flown vertex and ``replans_ms``)."""
        return self._inner.report()


def fly_fleet(
    scenario: Any,
    pop_ups: list[dict[str, Any]],
    *,
    names: list[str] | None = None,
    planner: str = "prioritised",
    seed: int = 0,
    stop: Any = None,
    **options: Any,
) -> dict[str, Any]:
    """Fly the fleet of ``scenario`` to the end with the pop-up events ``pop_ups`` (at ``at_s``):
    the JSON ``antroute fly --json`` writes for a fleet.

    ``{"fleet": {...}, "members": [...]}``: ``fleet`` has ``scenario``, ``planner``, ``seed``,
    ``status`` (``arrived``, ``unavoidable``, ``time_limit``, ``in_flight``), ``feasible``,
    ``separation_km``, ``arrival_window_s``, ``planned_cost_km``, the fleet checker's figures of
    the FLOWN paths (``min_separation_km``, ``closest``, ``separation_violations``,
    ``arrival_spread_s``, ``arrival_violations``), ``replans``, ``replan_median_ms``,
    ``replan_max_ms``, ``engine_time_s``, ``events`` (per event: ``known_at_s`` and the members
    ``replanned``, ``kept`` and ``unseparated``) and ``warnings``; each of ``members`` is today's
    flight record (``antroute fly --json``'s ``flight``) with ``name``, ``departure_s``,
    ``speed_kmh``, ``time_s`` per flown vertex and ``replans_ms``. ``stop()`` true between two
    steps ends the flight where the fleet is.
    """
    scenario = load_scenario(scenario)
    names = names or [f"pop_ups[{i}]" for i in range(len(pop_ups))]
    flight = FleetFlight(scenario, planner=planner, seed=seed, **options)
    for name, event in zip(names, pop_ups, strict=True):
        try:
            flight.add_event(event)
        except ValueError as e:
            field = getattr(e, "field", None) or ""
            rest = str(e).split(f"{field}: ", 1)[-1] if field else str(e)
            inner = field.split(".", 1)[1] if "." in field else field
            raise type(e)(f"{name}: {inner}: {rest}") from None
    # in steps, so that Ctrl-C (seen between calls into the engine) or `stop` ends a long flight
    step = max(flight.end_s / 100.0, 1e-3)
    while not flight.arrived and not (stop is not None and stop()):
        flight.advance_to(flight.now_s + step)
    out = flight.report
    out["fleet"]["warnings"] = list(scenario.warnings) + out["fleet"]["warnings"]
    return out


def fly(
    scenario: Any,
    pop_ups: list[dict[str, Any]],
    *,
    names: list[str] | None = None,
    planner: str | None = None,
    seed: int = 0,
    stop: Any = None,
    **options: Any,
) -> dict[str, Any]:
    """Fly ``scenario``: one UAV by :func:`antroute.flight.simulation.fly` (its JSON, planner
    default ``aco``), a fleet (``[[member]]``) by :func:`fly_fleet` (``{fleet, members}``,
    planner default ``prioritised``); the other kind of planner is refused naming ``planner``."""
    scenario = load_scenario(scenario)
    fleet = bool(scenario.member_names)
    planner = check_planner(planner, fleet)
    run = fly_fleet if fleet else simulation.fly
    return run(scenario, pop_ups, names=names, planner=planner, seed=seed, stop=stop, **options)


def check_planner(planner: str | None, fleet: bool) -> str:
    """The planner a flight flies with: a fleet planner for a fleet (default the first), a
    one-UAV replanner (``aco``, ``optimal``; default ``aco``) for one UAV; the other kind is
    refused naming ``planner``."""
    if fleet:
        if planner is None:
            return FLEET_FLIGHT_PLANNERS[0]
        if planner not in FLEET_FLIGHT_PLANNERS:
            raise ParameterError(
                f"parameter `planner`: `{planner}` plans one UAV; a fleet flies with a fleet "
                f"planner: {', '.join(FLEET_FLIGHT_PLANNERS)}"
            )
        return planner
    if planner is None:
        return "aco"
    if planner in FLEET_FLIGHT_PLANNERS:
        raise ParameterError(
            f"parameter `planner`: `{planner}` plans a fleet; a flight of one UAV replans with "
            "aco or optimal"
        )
    return planner
