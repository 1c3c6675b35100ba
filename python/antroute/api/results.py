"""What a plan gives back: :class:`PlanResult` (the core's result, its fields as attributes,
numpy views, pickling and JSON) and :class:`LiveUpdate` (what a live viewer is shown)."""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from antroute import _core
from antroute._core import Scenario

#: Every field of a result, in the order of its JSON: the core's schema (``_core.RESULT_FIELDS``,
#: read off its result), and the waypoints' latitudes and longitudes this package adds where the
#: scenario is geo-referenced (:func:`result_of`).
RESULT_FIELDS = (*(name for name, _ in _core.RESULT_FIELDS), "waypoints_latlon")

#: Result fields that only some results have: ``None`` when absent, never ``AttributeError``.
OPTIONAL_FIELDS = (
    "waypoints_latlon",
    *(name for name, optional in _core.RESULT_FIELDS if optional),
)


class PlanResult:
    """A planned route and its metrics.

    Every key of the JSON result (see the README) is an attribute: ``status``, ``feasible``,
    ``length_km``, ``waypoints``, ``per_iteration`` and so on; the optional ones
    (:data:`OPTIONAL_FIELDS`, e.g. ``trajectory`` or ``optimal_length_km``) are ``None`` when the
    result does not have them. ``pheromone`` is the final pheromone map as a ``(rows, columns)``
    float64 array, row 0 at the bottom of the map, or ``None``. Results pickle and deep-copy, so
    they travel through process pools.

    Examples
    --------
    >>> from antroute.api import plan
    >>> r = plan("paper-threat-free", seed=1, ants=10, iterations=10)
    >>> r.trajectory is None, r.waypoints_array.shape[1]
    (True, 2)
    """

    def __init__(self, data: dict[str, Any], pheromone: np.ndarray | None, scenario: Scenario):
        self._data = data
        self.pheromone = pheromone
        self.source_scenario = scenario

    def __getattr__(self, name: str) -> Any:
        data = self.__dict__.get("_data")
        if data is None:  # during unpickling, before __setstate__
            raise AttributeError(name)
        if name in data:
            return data[name]
        if name in OPTIONAL_FIELDS:
            return None
        raise AttributeError(f"PlanResult has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._data) | set(OPTIONAL_FIELDS))

    def __getstate__(self) -> dict[str, Any]:
        return {
            "data": self._data,
            "pheromone": self.pheromone,
            "scenario": self.source_scenario,
        }

    def __setstate__(self, state: dict[str, Any]) -> None:
        self._data = state["data"]
        self.pheromone = state["pheromone"]
        self.source_scenario = state["scenario"]

    @property
    def unreachable(self) -> bool:
        """True only when the plan proved that no route to the target exists on the lattice: the
        engine's reachability proof (``termination == "unreachable"``), the exact search run to
        its end without a route (``optimal``, or the certificate's ``optimal_status``). A planner
        that stopped at its limits (steps, iterations, time) proved nothing."""
        d = self._data
        if d.get("status") == "found":
            return False
        if d.get("termination") == "unreachable" or d.get("optimal_status") == "no_path":
            return True
        stopped = d.get("termination") in ("time_limit", "interrupted")
        return d.get("planner") == "optimal" and not stopped

    @property
    def waypoints_array(self) -> np.ndarray:
        """The waypoints in cell units as an ``(n, 2)`` float64 array (``(0, 2)`` for no route)."""
        return np.asarray(self._data["waypoints"], dtype=np.float64).reshape(-1, 2)

    @property
    def waypoints_km_array(self) -> np.ndarray:
        """The waypoints in km from cell (0, 0) as an ``(n, 2)`` float64 array."""
        return np.asarray(self._data["waypoints_km"], dtype=np.float64).reshape(-1, 2)

    @property
    def headings_array(self) -> np.ndarray:
        """The heading of every segment, degrees, as an ``(n - 1,)`` float64 array."""
        return np.asarray(self._data["headings_deg"], dtype=np.float64)

    @property
    def per_iteration_array(self) -> np.ndarray:
        """The per-iteration table as a numpy structured array, one record per iteration
        (missing lengths are NaN)."""
        fields = [
            (name, np.int64 if name in _COUNT_FIELDS else np.float64) for name in ITERATION_FIELDS
        ]
        rows = self._data.get("per_iteration") or []
        out = np.empty(len(rows), dtype=fields)
        for name, _ in fields:
            out[name] = [np.nan if row[name] is None else row[name] for row in rows]
        return out

    def per_iteration_frame(self) -> Any:
        """The per-iteration table as a pandas ``DataFrame`` (needs pandas installed)."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError(
                "per_iteration_frame() needs pandas (pip install pandas); "
                "per_iteration_array gives the same table as a numpy array"
            ) from None
        return pd.DataFrame(self.per_iteration_array)

    def to_dict(self) -> dict[str, Any]:
        """The result as the JSON object ``antroute plan --json`` writes."""
        return dict(self._data)

    def to_json(self, indent: int | None = 2) -> str:
        """The result as JSON text."""
        return json.dumps(self._data, indent=indent)

    def __repr__(self) -> str:
        length = self._data.get("length_km")
        shown = "none" if length is None else f"{length:.2f} km"
        return (
            f"PlanResult(scenario={self._data['scenario']!r}, planner={self._data['planner']!r}, "
            f"status={self._data['status']!r}, feasible={self._data['feasible']}, length={shown})"
        )


#: The figures of one iteration as a live observer sees them (the rows of ``per_iteration``):
#: the core's schema (``_core.ITERATION_FIELDS``), in order.
ITERATION_FIELDS = tuple(name for name, _ in _core.ITERATION_FIELDS)

#: The per-iteration figures that are counts (int64 in :attr:`PlanResult.per_iteration_array`);
#: the others are lengths, float64 with NaN where a row has none.
_COUNT_FIELDS = frozenset({"iteration", "steps", "arrived"})


class LiveUpdate:
    """What a live observer of :func:`plan` is shown (at most every ``live_every_s``).

    Attributes
    ----------
    iterations : list of dict
        The figures of every iteration since the last update (keys :data:`ITERATION_FIELDS`),
        so that no iteration is missed; empty while the world is being set up.
    route : list of [x, y] or None
        The best route of the last of them, cells (the colony's shortest ant route).
    best_route : list of [x, y] or None
        The shortest of those routes seen so far.
    pheromone : numpy.ndarray or None
        The pheromone map now, ``(rows, columns)``, when ``live_pheromone=True`` (the colony).
    """

    __slots__ = ("best_route", "iterations", "pheromone", "route")

    def __init__(self, rows, route, best_route, pheromone, shape):
        self.iterations = list(rows)  # the core's rows, a dict each
        self.route = None if route is None else [list(p) for p in route]
        self.best_route = None if best_route is None else [list(p) for p in best_route]
        self.pheromone = (
            None if pheromone is None else np.frombuffer(pheromone, dtype=np.float64).reshape(shape)
        )


def result_of(data: dict[str, Any], tau: np.ndarray | None, scenario: Scenario) -> PlanResult:
    """A result dict as a PlanResult, with the waypoints' latitudes and longitudes where the
    scenario is geo-referenced."""
    if data["scenario_definition"]["map"].get("geo_origin") is not None:
        from antroute.api.geo import GeoFrame

        frame = GeoFrame(data["scenario_definition"])
        data["waypoints_latlon"] = [list(frame.to_latlon(x, y)) for x, y in data["waypoints"]]
    return PlanResult(data, tau, scenario)


class FleetResult:
    """A fleet's plan: the fleet's figures as attributes (``cost_km``, ``min_separation_km``,
    ``closest``, ``separation_violations``, ``arrival_spread_s``, ``arrival_violations``,
    ``feasible`` and the rest of ``antroute plan --json``'s ``fleet`` object) and ``members``,
    one :class:`PlanResult` a member (today's result, with ``name``, ``departure_s``,
    ``speed_kmh``, ``loiter_turns``, ``loiter_at`` and ``time_s`` from the fleet's start).

    Examples
    --------
    >>> from antroute.api import plan
    >>> r = plan("fleet-four-threats", "prioritised")
    >>> [m.name for m in r.members], r.separation_violations
    (['lead', 'wing-1', 'wing-2', 'wing-3'], 0)
    """

    def __init__(self, data: dict[str, Any], scenario: Scenario):
        self._fleet = {k: v for k, v in data.items() if k != "members"}
        self.members = [result_of(m, None, scenario) for m in data["members"]]
        self.source_scenario = scenario

    def __getattr__(self, name: str) -> Any:
        fleet = self.__dict__.get("_fleet")
        if fleet is None:  # during unpickling
            raise AttributeError(name)
        if name in fleet:
            return fleet[name]
        raise AttributeError(f"FleetResult has no attribute {name!r}")

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._fleet))

    def member(self, name: str) -> PlanResult:
        """The result of the member called ``name``."""
        for m in self.members:
            if m.name == name:
                return m
        names = ", ".join(m.name for m in self.members)
        raise KeyError(f"no member {name!r}; the members are {names}")

    def to_dict(self) -> dict[str, Any]:
        """The result as the JSON object ``antroute plan --json`` writes for a fleet: ``fleet``
        (the fleet's figures) and ``members`` (each member's result)."""
        return {"fleet": dict(self._fleet), "members": [m.to_dict() for m in self.members]}

    def to_json(self, indent: int | None = 2) -> str:
        """The result as JSON text."""
        return json.dumps(self.to_dict(), indent=indent)

    def __repr__(self) -> str:
        cost = self._fleet.get("cost_km")
        shown = "none" if cost is None else f"{cost:.2f} km"
        return (
            f"FleetResult(scenario={self._fleet['scenario']!r}, "
            f"planner={self._fleet['planner']!r}, members={len(self.members)}, "
            f"feasible={self._fleet['feasible']}, cost={shown})"
        )
