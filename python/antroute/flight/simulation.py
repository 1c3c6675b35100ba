"""Flying a plan in simulation, with threats that appear in flight (the paper's section 4.8.3).

:class:`Flight` flies a scenario's route at the UAV's speed, takes in its events (``[[event]]``,
or added with :meth:`Flight.add_radar`) and replans from the commit state; :func:`animate` draws
a flight as a GIF or MP4 and :func:`plot_flight` as a still (both in :mod:`antroute.viz.flight`);
:func:`parse_pop_up` reads a pop-up's text (the CLI's ``--pop-up``).

>>> import antroute
>>> flight = antroute.Flight("paper-four-threats", planner="optimal")
>>> flight.advance(40.0)
>>> flight.add_radar([2, 3], 3.0)
0
>>> flight.advance(1000.0)
>>> flight.report["feasible"], flight.report["events"][0]["status"]
(True, 'replanned')
"""

from __future__ import annotations

import json
import math
import re
from typing import Any

import numpy as np

from antroute.api import engine
from antroute.api.scenario import load_scenario
from antroute.errors import ParameterError, ScenarioError

__all__ = ["DEFAULT_REACTION_S", "PHEROMONE_STRATEGIES", "Flight", "fly", "parse_pop_up"]

#: One autopilot guidance cycle (10 Hz): the default time a replan may take, s.
DEFAULT_REACTION_S = 0.1

#: The most engine time a whole flight may take when no ``flight_time_limit_s`` is given, s.
DEFAULT_TIME_LIMIT_S = 600.0

#: What the warm colony may do with its pheromone after a change (``pheromone_strategy``).
PHEROMONE_STRATEGIES: list[str] = list(engine.PHEROMONE_STRATEGIES)


class Flight:
    """A flight of a scenario's route that a simulator or a ground station drives step by step.

    The events known at the same moment (the same ``at_km``) are one world update and one
    replan. A flight may be shared between threads: one call runs at a time, and a call from
    another thread waits until it ends.

    Over terrain (a scenario with ``[terrain]``) the route and every replan are 3D, from the
    commit state (cell, heading and altitude): :attr:`altitude_m` and :attr:`route_altitudes_m`
    give the altitudes (``None`` on flat scenarios, whose API is unchanged), and
    :meth:`add_radar` takes the pop-up antenna's ``height_m``.

    Parameters
    ----------
    scenario : Scenario, preset name or path
        What to fly; its ``[[event]]`` entries happen on the way.
    planner : {"aco", "optimal"}
        Plans the route before take-off and every replan: the colony (warm-started, with
        ``replan_iterations`` iterations a replan) or the exact lattice optimum.
    seed : int
        The colony's seed; a flight is deterministic for a seed.
    replan_iterations : int
        The colony's iterations per replan (default 40).
    pheromone_strategy : {"keep", "eta", "restart", "cold"}
        What the colony does with its pheromone where the world changed (default ``keep``,
        chosen by measurement: docs/benchmarks.md, "Replanning").
    sensor_range_km : float or None
        A pop-up radar is known once the UAV is within this many km of its centre; ``None``:
        at once.
    reaction_s : float
        The time a replan may take (default 0.1 s, one autopilot cycle).
    certify : bool
        Also find the optimum from each commit state and the gap to it.
    flight_time_limit_s : float
        The most engine time the whole flight may take (the plan before take-off and every
        replan; default 600 s; the colony's own ``time_limit_s`` bounds its plan before
        take-off within it). Its work is estimated before take-off (and again for each event
        added) and refused (LimitError naming ``event``) when it would take longer; once the limit
        passes, the UAV flies on along the route it has and each event learned of from then on
        says ``time_limit``.
    **parameters
        The colony's parameters for the plan before take-off (``ants``, ``iterations``, ...).

    Examples
    --------
    >>> flight = Flight("paper-four-threats", planner="aco", seed=0, ants=20, iterations=40)
    >>> round(flight.position[0][0]), round(flight.position[0][1])
    (-11, -14)
    """

    def __init__(
        self,
        scenario: Any,
        planner: str = "aco",
        seed: int = 0,
        *,
        replan_iterations: int = 40,
        pheromone_strategy: str = "keep",
        sensor_range_km: float | None = None,
        reaction_s: float = DEFAULT_REACTION_S,
        certify: bool = False,
        flight_time_limit_s: float = DEFAULT_TIME_LIMIT_S,
        **parameters: Any,
    ):
        self.scenario = load_scenario(scenario)
        self._inner = engine.FlightEngine(
            self.scenario,
            planner,
            json.dumps(parameters),
            int(seed),
            int(replan_iterations),
            pheromone_strategy,
            None if sensor_range_km is None else float(sensor_range_km),
            float(reaction_s),
            bool(certify),
            float(flight_time_limit_s),
        )

    def advance(self, km: float) -> None:
        """Fly ``km`` further (to the target at most), taking in the events learned of."""
        self._inner.advance(float(km))

    def add_radar(self, center: Any, radius: float, height_m: float | None = None) -> int:
        """A radar appears now at ``center`` (cells) with ``radius`` (cells) and, over terrain,
        its antenna ``height_m`` above the ground (default 10 m; refused on flat scenarios);
        gives its event's index. It is taken in at the next :meth:`advance` (``advance(0)``
        takes it at once)."""
        x, y = (float(v) for v in center)
        radar: dict[str, Any] = {"center": [x, y], "radius": float(radius)}
        if height_m is not None:
            radar["height_m"] = float(height_m)
        event = {"at_km": self.flown_km, "radar": radar}
        return self.add_event(event)

    def add_event(self, event: dict[str, Any]) -> int:
        """An event with the ``[[event]]`` keys (``at_km`` and one of ``radar``,
        ``remove_radar``, ``no_fly``); one at or before the distance flown happens now. A
        number that is not finite is refused (ScenarioError naming its key)."""
        check_finite(event, "event")
        return self._inner.add_event(json.dumps(event))

    @property
    def route(self) -> np.ndarray:
        """The route flown and still to fly, start to target, as an (n, 2) array in cells."""
        return np.array(self._inner.route(), dtype=float).reshape(-1, 2)

    @property
    def position(self) -> tuple[np.ndarray, float]:
        """Where the UAV is (cells) and its heading (deg)."""
        p, h = self._inner.position()
        return np.array(p), h

    @property
    def route_altitudes_m(self) -> np.ndarray | None:
        """Over terrain: the altitude of each point of :attr:`route`, m above sea level;
        ``None`` on flat scenarios."""
        z = self._inner.route_altitudes()
        return None if z is None else np.array(z, dtype=float)

    @property
    def altitude_m(self) -> float | None:
        """Over terrain: the UAV's altitude, m above sea level (straight between the route's
        points); ``None`` on flat scenarios, where :attr:`position` says all."""
        return self._inner.altitude()

    @property
    def flown_km(self) -> float:
        return self._inner.flown_km()

    @property
    def arrived(self) -> bool:
        return self._inner.arrived()

    def fly_dynamics(self, aircraft: str = "c172x", look_ahead_m: float = 250.0) -> dict[str, Any]:
        """Fly the route flown so far on JSBSim's ``aircraft`` (``pip install 'antroute[flight]'``)
        with pure-pursuit guidance of ``look_ahead_m``: the ``flight.dynamics`` object of
        ``antroute fly --dynamics`` (see :func:`antroute.flight.dynamics.fly_flight`)."""
        from antroute.flight.dynamics import fly_flight

        return fly_flight(self.scenario, self.report, aircraft, look_ahead_m=look_ahead_m)

    @property
    def report(self) -> dict[str, Any]:
        """The flight's record (the JSON ``flight`` object): flown waypoints and length,
        ``feasible`` against every threat from the moment it was known, and every event."""
        return self._inner.report()


def check_finite(value: Any, field: str) -> None:
    """Refuse a number in ``value`` (dicts and lists within) that is not finite, naming its key
    path from ``field`` (JSON, which carries the event to the engine, has no NaN)."""
    if isinstance(value, dict):
        for key, item in value.items():
            check_finite(item, f"{field}.{key}")
    elif isinstance(value, (list, tuple)):
        for i, item in enumerate(value):
            check_finite(item, f"{field}[{i}]")
    elif isinstance(value, float) and not math.isfinite(value):
        error = ScenarioError(f"{field}: must be a finite number, got {value}")
        error.path, error.line, error.field = None, None, field
        raise error


def fly(
    scenario: Any,
    pop_ups: list[dict[str, Any]],
    *,
    names: list[str] | None = None,
    planner: str = "aco",
    seed: int = 0,
    stop: Any = None,
    **options: Any,
) -> dict[str, Any]:
    """Fly ``scenario`` to its target with the pop-up events ``pop_ups`` (the ``[[event]]``
    keys, as :func:`parse_pop_up` gives them): the JSON ``antroute fly --json`` writes, with the
    route planned before take-off (``planned_waypoints``), the scenario's ``warnings`` and the
    flight's record (``flight``).
    ``options`` are :class:`Flight`'s; ``names[i]`` names pop-up i in messages (default
    ``pop_ups[i]``); ``stop()`` true between two steps of flight ends it where the UAV is
    (``flight.status`` then says so). One UAV: :func:`antroute.flight.fly` flies a fleet too.

    >>> out = fly("paper-four-threats", [parse_pop_up("at_km=40,center=2,3,radius=3")],
    ...           planner="optimal")
    >>> out["flight"]["events"][0]["status"], out["flight"]["feasible"]
    ('replanned', True)
    """
    scenario = load_scenario(scenario)
    names = names or [f"pop_ups[{i}]" for i in range(len(pop_ups))]
    flight = Flight(scenario, planner=planner, seed=seed, **options)
    planned, planned_z = flight.route, flight.route_altitudes_m
    length = float(flight.report["planned_length_km"])
    speed = float(scenario.to_dict()["uav"]["speed_kmh"])
    for name, event in zip(names, pop_ups, strict=True):
        if "at_s" in event and "at_km" not in event:
            if not 0 <= event["at_s"] * speed / 3600.0 <= length:
                raise ParameterError(
                    f"{name}: at_s must be within the flight of the route planned before "
                    f"take-off (0 to {length / speed * 3600.0:.3f} s at {speed:g} km/h), got "
                    f"{event['at_s']:g}"
                )
        elif not 0 <= event["at_km"] <= length:
            raise ParameterError(
                f"{name}: at_km must be within the route planned before take-off (0 to "
                f"{length:.3f} km), got {event['at_km']:g}"
            )
        try:
            flight.add_event(event)
        except ValueError as e:
            field = getattr(e, "field", None) or ""
            rest = str(e).split(f"{field}: ", 1)[-1] if field else str(e)
            # the pop-up is the event: name the field within it
            inner = re.sub(r"^event\[\d+\]\.?", "", field)
            raise type(e)(f"{name}: {inner}: {rest}") from None
    # in steps, so that Ctrl-C (seen between calls into the engine) or `stop` ends a long flight
    step = max(length / 100.0, 1e-6)
    while not flight.arrived and not (stop is not None and stop()):
        flight.advance(step)
    return {
        "scenario": scenario.name,
        "scenario_definition": scenario.to_dict(),
        "planner": planner,
        "seed": seed,
        "planned_waypoints": planned.tolist(),
        **({} if planned_z is None else {"planned_altitudes_m": planned_z.tolist()}),
        "warnings": list(scenario.warnings),
        "flight": flight.report,
    }


#: What each key of a pop-up's text takes, for its messages.
_POP_UP_MEANS = {
    "at_km": "a finite distance flown, km",
    "at_s": "a finite time from the start, s",
    "center": "two finite numbers (the radar's place on the map, cells)",
    "radius": "a finite radius, cells",
    "height_m": "a finite height of the antenna above the ground, from {:g} to {:g} m".format(
        *engine.RADAR_HEIGHT_RANGE_M
    ),
}


def parse_pop_up(text: str) -> dict[str, Any]:
    """An event from a pop-up's text (the CLI's ``--pop-up``): ``at_km=40,center=2,3,radius=3``,
    or at a time, ``at_s=40,...`` (seconds from the start; a fleet's pop-ups take ``at_s``),
    over terrain optionally with the antenna's ``height_m`` above the ground (refused on flat
    scenarios). Its errors name the parameter ``pop_up`` and the text.

    >>> parse_pop_up("at_km=40,center=2,3,radius=3")
    {'at_km': 40.0, 'radar': {'center': [2.0, 3.0], 'radius': 3.0}}
    >>> parse_pop_up("at_km=10,center=2,3,radius=3,height_m=20")["radar"]["height_m"]
    20.0
    >>> parse_pop_up("at_s=12.5,center=2,3,radius=3")
    {'at_s': 12.5, 'radar': {'center': [2.0, 3.0], 'radius': 3.0}}
    """
    fields: dict[str, list[str]] = {}
    key = None
    for part in text.split(","):
        name, sep, value = part.partition("=")
        if sep:
            key = name.strip()
            if key in fields:
                raise ParameterError(f"parameter `pop_up` {text!r}: `{key}` is given twice")
            fields[key] = [value.strip()]
        elif key is not None:
            fields[key].append(part.strip())
        else:
            raise ParameterError(
                f"parameter `pop_up` {text!r}: expected at_km=KM,center=X,Y,radius=R"
            )
    allowed = {"at_km": 1, "at_s": 1, "center": 2, "radius": 1, "height_m": 1}
    for name, values in fields.items():
        if name not in allowed:
            raise ParameterError(
                f"parameter `pop_up` {text!r}: unknown key `{name}` (allowed: at_km, at_s, "
                "center, radius, height_m)"
            )
        if len(values) != allowed[name]:
            raise ParameterError(
                f"parameter `pop_up` {text!r}: `{name}` takes {allowed[name]} number(s), "
                f"got {len(values)}"
            )
    if ("at_km" in fields) == ("at_s" in fields):
        raise ParameterError(
            f"parameter `pop_up` {text!r}: give exactly one of at_km (distance flown, km) and "
            "at_s (seconds from the start)"
        )
    missing = [name for name in ("center", "radius") if name not in fields]
    if missing:
        raise ParameterError(f"parameter `pop_up` {text!r}: missing {', '.join(missing)}")
    try:
        numbers = {name: [float(v) for v in values] for name, values in fields.items()}
    except ValueError as e:
        raise ParameterError(f"parameter `pop_up` {text!r}: {e}") from None
    for name, values in numbers.items():
        if not all(math.isfinite(v) for v in values):
            shown = ",".join(fields[name])
            raise ParameterError(
                f"parameter `pop_up` {text!r}: `{name}` must be {_POP_UP_MEANS[name]}, got {shown}"
            )
    radar: dict[str, Any] = {"center": numbers["center"], "radius": numbers["radius"][0]}
    if "height_m" in numbers:
        radar["height_m"] = numbers["height_m"][0]
    when = "at_km" if "at_km" in numbers else "at_s"
    return {when: numbers[when][0], "radar": radar}
