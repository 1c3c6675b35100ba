"""antroute: threat-avoiding UAV route planning on a turn-limited lattice.

The engine is Rust (``antroute._core``); this package holds the Python API, the CLI and the plots.

>>> import antroute
>>> result = antroute.plan("paper-four-threats", seed=7, ants=20, iterations=40)
>>> result.feasible
True
"""

from antroute._core import InternalError, LimitError, ParameterError, Scenario, ScenarioError
from antroute.api import (
    PLANNERS,
    PlanResult,
    generate_scenario,
    list_presets,
    load_scenario,
    plan,
    preset_toml,
)
from antroute.flight import Flight

__version__ = "0.1.0"

# errors raised in Python (the geography, the CLI's own checks) may not know every part of their
# place: the class supplies None, so that `.path`, `.line` and `.field` always exist
for _cls in (ScenarioError, ParameterError, LimitError, InternalError):
    _cls.path = _cls.line = _cls.field = None
del _cls

__all__ = [
    "PLANNERS",
    "Flight",
    "InternalError",
    "LimitError",
    "ParameterError",
    "PlanResult",
    "Scenario",
    "ScenarioError",
    "generate_scenario",
    "list_presets",
    "load_scenario",
    "plan",
    "preset_toml",
]
