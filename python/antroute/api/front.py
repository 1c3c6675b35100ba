"""The exact front of (length, detection) routes: :func:`pareto`, a thin layer over the core's
``_core.pareto`` (``planner::pareto_report``). The radar areas are open, as in risk mode
(``[threat] mode = "risk"``); every point is measured by the independent checker."""

from __future__ import annotations

import json
import os
from typing import Any

from antroute import _core
from antroute._core import Scenario
from antroute.api.scenario import load_scenario


def pareto(
    scenario: str | os.PathLike[str] | Scenario,
    *,
    max_length_km: float | None = None,
    progress: Any = None,
    planner: str = "optimal",
    seed: int = 0,
    exact: bool = True,
    time_limit_s: float | None = None,
    **parameters: Any,
) -> dict[str, Any]:
    """Every non-dominated (length, detection) route of the scenario's lattice.

    The state space is ``optimal``'s ((cell, heading), the turn limit and the start heading
    rule), with the radar areas open and the no-fly zones closed. ``planner="optimal"`` (the
    default) gives the exact front; ``planner="aco"`` the colonies' front (colonies spread over
    the weight of risk, each with ``parameters`` and a seed of its own drawn from ``seed``),
    with the exact front's hypervolume beside it when ``exact``. Returns a dict: ``front``
    (shortest first, each point ``length_km``, ``detection``, ``detection_by_radar``,
    ``detection_scans``, ``exposure``, ``feasible``, ``waypoints``, all the checker's), ``knee``
    (an index, or ``None``), ``labels`` (the search's work), ``forbid_route`` (the paper's
    shortest route outside every radar area, measured the same way, or ``None``),
    ``hypervolume`` and ``hypervolume_reference`` (and for a colony ``exact_hypervolume``,
    ``hypervolume_ratio``, ``colonies``, ``steps_total``, ``seed``), ``planner``,
    ``max_length_km``, ``complete`` (False when stopped: Ctrl-C, or the exact front's
    ``time_limit_s``), ``elapsed_ms``, ``scenario`` (its name) and
    ``scenario_definition`` (``Scenario.to_dict``), for plots and files.

    >>> import antroute
    >>> front = antroute.pareto("paper-four-threats")
    >>> front["front"][0]["detection"] > front["front"][-1]["detection"]
    True
    """
    s = load_scenario(scenario)
    if parameters and planner != "aco":
        raise ValueError(
            f"parameters {sorted(parameters)}: only the colony's front (planner='aco') reads them"
        )
    report = _core.pareto(
        s,
        max_length_km=max_length_km,
        progress=progress,
        planner=planner,
        parameters_json=json.dumps(parameters),
        seed=seed,
        exact=exact,
        time_limit_s=time_limit_s,
    )
    report["scenario_definition"] = s.to_dict()
    return report


def budget_point(
    report: dict[str, Any],
    *,
    max_length_km: float | None = None,
    max_detection: float | None = None,
) -> dict[str, Any] | None:
    """The front point a budget selects: the least detection within ``max_length_km``, or the
    shortest within ``max_detection`` (one of them); None when no point keeps it."""
    if (max_length_km is None) == (max_detection is None):
        raise ValueError("give one of max_length_km and max_detection")
    front = report["front"]
    if max_length_km is not None:
        within = [p for p in front if p["length_km"] <= max_length_km]
        return within[-1] if within else None
    within = [p for p in front if p["detection"] <= max_detection]
    return within[0] if within else None
