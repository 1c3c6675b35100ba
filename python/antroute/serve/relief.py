"""``POST /api/terrain``: a terrain scenario's hillshade and a result's vertical profile, for the
page (drawn by :mod:`antroute.serve.terrain`, imported on the first request)."""

from __future__ import annotations

import asyncio
from typing import Any

from fastapi import APIRouter, HTTPException
from pydantic import Field

from antroute.serve.scenario import SCENARIO_SOURCE, ScenarioBody
from antroute.serve.server import ServerDep

router = APIRouter()


class TerrainBody(ScenarioBody):
    hillshade: bool = Field(True, description="include the hillshade image")
    result: dict[str, Any] | None = Field(
        None, description="a result JSON: also the vertical profile of its route"
    )


@router.post(
    "/api/terrain",
    summary="A terrain scenario's hillshade and, for a result, its route's vertical profile",
)
async def terrain(body: TerrainBody, server: ServerDep) -> dict[str, Any]:
    from antroute.serve.terrain import hillshade, route_profile

    scenario = server.checked_scenario(body.scenario)
    if scenario.ground_heights() is None:
        raise HTTPException(
            400,
            {
                "message": f"{SCENARIO_SOURCE}: terrain: the scenario has no [terrain] "
                "(the presets terrain-valley-radar, terrain-ridge, terrain-jacksboro have)",
                "field": "terrain",
            },
        )
    columns, rows = scenario.to_dict()["map"]["cells"]
    work = [lambda: hillshade(scenario) if body.hillshade else None]
    work.append(lambda: route_profile(scenario, body.result) if body.result else None)
    shade, profile = await asyncio.gather(*(asyncio.to_thread(w) for w in work))
    return {"columns": columns, "rows": rows, "hillshade": shade, "profile": profile}
