"""The fleets the output tests export and draw: a fleet planned by ``cbs`` (every member's
route, its times from the fleet's start, the fleet checker's figures)."""

from __future__ import annotations

import os

import antroute
from antroute.api import FleetResult


def fleet_result(preset: str | os.PathLike[str] = "fleet-four-threats") -> FleetResult:
    """The fleet of ``preset`` (a preset's name or a scenario file) planned by ``cbs``."""
    return antroute.plan(os.fspath(preset), "cbs", seed=0)
