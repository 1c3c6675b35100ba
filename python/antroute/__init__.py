"""antroute: threat-avoiding UAV route planning on a turn-limited lattice.

The engine is Rust (``antroute._core``); this package holds the Python API, the CLI and the plots,
in layers that import only from below: :mod:`antroute.errors`, :mod:`antroute.api` (the only one
that speaks to the engine), :mod:`antroute.io`, :mod:`antroute.flight`, :mod:`antroute.viz`,
:mod:`antroute.experiments`, then :mod:`antroute.cli` and :mod:`antroute.serve`. This module
re-exports the public API; no module below the CLI imports it.

>>> import antroute
>>> result = antroute.plan("paper-four-threats", seed=7, ants=20, iterations=40)
>>> result.feasible
True
"""

from antroute.api import (
    FLEET_PLANNERS,
    PLANNERS,
    FleetResult,
    PlanResult,
    Scenario,
    budget_point,
    generate_scenario,
    list_presets,
    load_scenario,
    pareto,
    plan,
    preset_toml,
    track_clearance,
)
from antroute.errors import InternalError, LimitError, ParameterError, ScenarioError
from antroute.flight import Flight
from antroute.version import __version__

__all__ = [
    "FLEET_PLANNERS",
    "PLANNERS",
    "FleetResult",
    "Flight",
    "InternalError",
    "LimitError",
    "ParameterError",
    "PlanResult",
    "Scenario",
    "ScenarioError",
    "__version__",
    "budget_point",
    "generate_scenario",
    "list_presets",
    "load_scenario",
    "pareto",
    "plan",
    "preset_toml",
    "track_clearance",
]
