"""What the page asks for before it plans: the planners, their parameters and the server's
limits, the presets, and a scenario's derived facts (or the core's error)."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter

from antroute import api
from antroute.api import engine
from antroute.serve.downloads import EXPORT_FORMATS
from antroute.serve.scenario import ScenarioBody, read_scenario
from antroute.serve.server import ServerDep, bad

router = APIRouter()


@router.get(
    "/api/planners",
    summary="Planners (the fleet's marked `fleet`), their parameters and defaults; the limits",
)
async def planners(server: ServerDep) -> dict[str, Any]:
    config = server.config
    return {
        "planners": [
            {
                "name": name,
                "summary": summary,
                "seeded": seeded,
                "guarantee": guarantee,
                "defaults": api.resolve_parameters(name),
                "fleet": False,
            }
            for name, summary, seeded, guarantee in engine.CORE_PLANNER_INFO
        ]
        # the fleet's planners: they plan a scenario's [[member]]s together (the one-UAV
        # planners above plan each member alone); the core's list of them says no more than
        # their names and summaries (seeded: null), and each promises feasible routes kept apart
        + [
            {
                "name": name,
                "summary": summary,
                "seeded": None,
                "guarantee": "feasible",
                "defaults": api.resolve_parameters(name),
                "fleet": True,
            }
            for name, summary in engine.FLEET_PLANNER_INFO
        ],
        "choices": {
            "heuristic": engine.HEURISTICS,
            "variant": engine.VARIANTS,
            "pheromone": engine.PHEROMONES,
            "radar": engine.RADAR_MODES,
            "walk": engine.WALKS,
        },
        "limits": {
            "max_cells": config.max_cells,
            "max_walks": config.max_walks,
            "max_runs": config.max_runs,
            "max_queued": config.max_queued,
            "time_limit_s": config.time_limit_s,
            "max_body_bytes": config.max_body_bytes,
        },
        "export_formats": list(EXPORT_FORMATS),
    }


@router.get("/api/presets", summary="The built-in scenarios")
async def presets() -> list[dict[str, str]]:
    return [{"name": n, "description": d} for n, d in api.list_presets()]


@router.get("/api/presets/{name}", summary="A preset as JSON and as TOML")
async def preset(name: str) -> dict[str, Any]:
    try:
        toml = api.preset_toml(name)  # only a preset's name: never a path on this machine
        scenario = api.load_scenario(name)
    except ValueError as e:
        raise bad(e, 404) from None
    return {"name": name, "scenario": scenario.to_dict(), "toml": toml}


@router.post("/api/validate", summary="A scenario's derived facts, or the core's error")
async def validate(body: ScenarioBody) -> dict[str, Any]:
    try:
        scenario = read_scenario(body.scenario)
    except ValueError as e:
        raise bad(e) from None
    definition = scenario.to_dict()
    return {
        "name": scenario.name,
        "r_min_km": scenario.r_min_km,
        "r_min_paper_km": scenario.r_min_paper_km,
        "r_min_level_km": scenario.r_min_level_km,
        "turn_model": scenario.turn_model,
        "warnings": scenario.warnings,
        "scenario": definition,
        "toml": scenario.to_toml(),
    }
