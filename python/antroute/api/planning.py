"""Planning: :func:`plan` (the core's planners and OMPL's), the planners' registry and their
parameters with the core's defaults. A thin layer over the Rust core: defaults and validation
live in the core."""

from __future__ import annotations

import json
import operator
import os
import secrets
from collections.abc import Callable
from typing import Any

import numpy as np

from antroute import _core
from antroute._core import Scenario
from antroute.api import ompl_planners
from antroute.api.results import FleetResult, LiveUpdate, PlanResult, result_of
from antroute.api.scenario import load_scenario

ProgressCallback = Callable[[int, int, "float | None"], Any]
LiveCallback = Callable[["LiveUpdate"], "bool | None"]

#: The planners :func:`plan` accepts.
PLANNERS: list[str] = list(_core.PLANNERS)
#: The fleet's planners (a scenario with ``[[member]]``): ``prioritised`` (members one at a time,
#: each clear of the earlier ones' timed routes) and ``cbs`` (conflict-based search, the fleet's
#: optimum). Any of :data:`PLANNERS` plans a fleet's members each alone, uncoordinated.
FLEET_PLANNERS: list[str] = list(_core.FLEET_PLANNERS)
#: OMPL's planners, offered as baselines through OMPL's Python wheel (``antroute[ompl]``); each
#: says why it cannot run where the wheel is missing
#: (:func:`antroute.api.ompl_planners.unavailable`).
OMPL_PLANNERS: list[str] = list(ompl_planners.PLANNERS)
#: Every planner's (name, summary, seeded, guarantee): the core's registry, then OMPL's.
PLANNER_INFO: list[tuple[str, str, bool, str]] = list(_core.PLANNER_INFO) + [
    (name, ompl_planners.SUMMARIES[name], True, "clear_of_threats") for name in OMPL_PLANNERS
]


def _jsonable(value: Any) -> Any:
    if hasattr(value, "item"):  # numpy scalars
        return value.item()
    raise TypeError(f"parameter value {value!r} is not a number, string or boolean")


def plan(
    scenario: str | os.PathLike[str] | Scenario,
    planner: str = "aco",
    *,
    seed: int | None = None,
    progress: ProgressCallback | None = None,
    certify: bool = False,
    trajectory: bool = False,
    live: LiveCallback | None = None,
    live_every_s: float = 0.05,
    live_pheromone: bool = False,
    **parameters: Any,
) -> PlanResult | FleetResult:
    """Plan a threat-avoiding route, or a fleet's routes.

    Parameters
    ----------
    scenario : str, path or Scenario
        A scenario, a path to a scenario TOML file, or a preset name.
    planner : str, default "aco"
        One of :data:`PLANNERS`: ``"aco"`` (the ant colony), ``"optimal"`` (the exact lattice
        optimum), ``"astar"``, ``"theta-star"``, ``"hybrid-astar"``, ``"rrt"``, ``"rrt-star"``.
    seed : int or None
        Seed of the random streams; ``None`` draws one (recorded in ``result.seed``). The same
        scenario, parameters and seed give the identical route.
    progress : callable, optional
        Called as ``progress(iteration, total, best_length_cells)`` about every 50 ms.
    certify : bool, default False
        Also solve ``optimal`` and add ``optimal_length_km`` and ``optimality_gap``
        (length / optimum - 1) to the result.
    live : callable, optional
        A live viewer: called as ``live(update)`` with a :class:`LiveUpdate` at most every
        ``live_every_s`` seconds and after the last iteration. Returning ``False`` stops the
        planner in the engine: the result then says ``termination == "interrupted"`` and holds
        the best route found until then. It never changes the route a seed gives.
    live_every_s : float, default 0.05
        The least time between two live updates, seconds (0 to 3600).
    live_pheromone : bool, default False
        Also show the live viewer the pheromone map (the colony only).
    trajectory : bool, default False
        Also add the flyable ``trajectory`` (straight segments and arcs of at least R_min),
        ``trajectory_length_km`` and the continuous lower bound ``bound_length_km``.
    **parameters
        Planner parameters, e.g. ``ants=50, iterations=200, alpha=2, beta=0.5, gamma=5, rho=0.2,
        heuristic="improved"``. Unknown names raise ``ParameterError``.

    Returns
    -------
    PlanResult or FleetResult
        A :class:`FleetResult` for a scenario with ``[[member]]`` or a fleet planner
        (:data:`FLEET_PLANNERS`; a scenario without members is then a fleet of one).

    Raises
    ------
    ScenarioError, ParameterError, LimitError
        On bad input; each names the field and what is allowed.

    Examples
    --------
    >>> r = plan("paper-threat-free", seed=1, ants=20, iterations=50)
    >>> r.status, r.feasible
    ('found', True)
    """
    scenario = load_scenario(scenario)
    if seed is None:
        seed = secrets.randbits(63)
    given = seed
    try:
        seed = None if isinstance(seed, bool) else operator.index(seed)  # int or numpy integer
    except TypeError:
        seed = None
    if seed is None or not 0 <= seed < 2**64:
        raise _core.ParameterError(
            f"parameter `seed`: must be an integer in [0, 2^64), got {given!r}"
        )
    if plans_fleet(scenario, planner):
        return _plan_fleet(scenario, planner, seed, progress, certify, trajectory, live, parameters)
    if planner in ompl_planners.PLANNERS:
        if trajectory:
            raise _core.ParameterError(
                f"parameter `trajectory`: {planner}'s path is a Dubins path of R_min, flyable "
                "as it is; a trajectory does not apply"
            )
        data = ompl_planners.plan(scenario, planner, seed, parameters, certify)
        return result_of(data, None, scenario)
    watch = None
    if live is not None:
        columns, rows = scenario.to_dict()["map"]["cells"]
        shape = (rows, columns)

        def watch(rows, route, best_route, tau):
            return live(LiveUpdate(rows, route, best_route, tau, shape))

    data, pheromone, shape = _core.plan(
        scenario,
        planner,
        json.dumps(parameters, default=_jsonable),
        seed,
        progress,
        certify,
        trajectory,
        watch,
        live_every_s,
        live_pheromone,
    )
    tau = None if pheromone is None else np.frombuffer(pheromone, dtype=np.float64).reshape(shape)
    return result_of(data, tau, scenario)


def plans_fleet(scenario: Scenario, planner: str) -> bool:
    """True if :func:`plan` plans ``scenario`` as a fleet (a :class:`FleetResult`): a scenario
    with ``[[member]]``, or a fleet planner (:data:`FLEET_PLANNERS`)."""
    return planner in FLEET_PLANNERS or bool(scenario.member_names)


def _plan_fleet(scenario, planner, seed, progress, certify, trajectory, live, parameters):
    """A fleet's plan (:func:`plan` with a fleet planner or a scenario of members)."""
    if planner in ompl_planners.PLANNERS:
        raise _core.ParameterError(
            f"parameter `planner`: {planner} plans one UAV; a fleet plans with one of "
            f"{', '.join(FLEET_PLANNERS + PLANNERS)}"
        )
    for name, given in (("trajectory", trajectory), ("live", live is not None)):
        if given:
            raise _core.ParameterError(
                f"parameter `{name}`: not offered for a fleet yet; plan a member's scenario "
                "alone for it"
            )
    data = _core.plan_fleet(
        scenario, planner, json.dumps(parameters, default=_jsonable), seed, progress, certify
    )
    return FleetResult(data, scenario)


def resolve_parameters(planner: str = "aco", **parameters: Any) -> dict[str, Any]:
    """Return the planner's parameters with the core's defaults filled in, after validation.

    Examples
    --------
    >>> resolve_parameters(ants=10)["iterations"]
    200
    """
    if planner in ompl_planners.PLANNERS:
        return ompl_planners.resolve_parameters(planner, parameters)
    return json.loads(_core.resolve_parameters(planner, json.dumps(parameters, default=_jsonable)))
