"""The API layer: the only part of the package that speaks to the engine (``antroute._core``).

The scenario (:mod:`~antroute.api.scenario`) and its inputs (:mod:`~antroute.api.dem`,
:mod:`~antroute.api.obstacles`, :mod:`~antroute.api.layers`, :mod:`~antroute.api.geo`,
:mod:`~antroute.api.inputs`), planning (:mod:`~antroute.api.planning`, OMPL's baselines in
:mod:`~antroute.api.ompl_planners`, the exact front of length and detection in
:mod:`~antroute.api.front`), the result (:mod:`~antroute.api.results`), the engine's
route checks and vocabularies (:mod:`~antroute.api.engine`) and a flown track's clearance
(:mod:`~antroute.api.track_clearance`). The layers above (io, flight, viz, experiments, cli,
serve) import from here, never from the engine.
"""

from antroute.api.front import budget_point, pareto
from antroute.api.planning import (
    FLEET_PLANNERS,
    OMPL_PLANNERS,
    PLANNER_INFO,
    PLANNERS,
    plan,
    plans_fleet,
    resolve_parameters,
)
from antroute.api.results import (
    ITERATION_FIELDS,
    OPTIONAL_FIELDS,
    RESULT_FIELDS,
    FleetResult,
    LiveUpdate,
    PlanResult,
)
from antroute.api.scenario import (
    TEXT_FORMATS,
    Scenario,
    generate_scenario,
    list_presets,
    load_scenario,
    preset_toml,
    scenario_from_text,
)

__all__ = [
    "FLEET_PLANNERS",
    "ITERATION_FIELDS",
    "OMPL_PLANNERS",
    "OPTIONAL_FIELDS",
    "PLANNERS",
    "PLANNER_INFO",
    "RESULT_FIELDS",
    "TEXT_FORMATS",
    "FleetResult",
    "LiveUpdate",
    "PlanResult",
    "Scenario",
    "budget_point",
    "generate_scenario",
    "list_presets",
    "load_scenario",
    "pareto",
    "plan",
    "plans_fleet",
    "preset_toml",
    "resolve_parameters",
    "scenario_from_text",
]
