"""``POST /api/fly``: fly the route with pop-up threats, as ``antroute fly --json`` does, on one
of the server's runs (its limits, its wall-clock deadline, stopped when its client goes away)."""

from __future__ import annotations

import time
from typing import Any, Literal

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field

from antroute import api
from antroute.serve.runs import Request as PlanRequest
from antroute.serve.runs import Run
from antroute.serve.scenario import ScenarioBody
from antroute.serve.server import ServerDep, bad

router = APIRouter()


class PopUp(BaseModel):
    at_km: float = Field(description="the distance flown when the radar appears, km")
    center: list[float] = Field(min_length=2, max_length=2, description="its centre, cells")
    radius: float = Field(description="its radius, cells")


class FlyBody(ScenarioBody):
    planner: Literal["aco", "optimal"] = Field("aco", description="plans and replans")
    seed: int = Field(0, ge=0, lt=2**64, description="the colony's seed (default 0)")
    parameters: dict[str, Any] = Field(
        default_factory=dict, description="the colony's parameters before take-off"
    )
    pop_ups: list[PopUp] = Field(default_factory=list, max_length=64)
    replan_iterations: int = Field(40, ge=1, le=100_000)
    pheromone_strategy: str = Field("keep", description="keep, eta, restart or cold")
    sensor_range_km: float | None = Field(None, gt=0)
    reaction_s: float = Field(0.1, ge=0)
    certify: bool = False


@router.post("/api/fly", summary="Fly the route with pop-up threats, as `antroute fly --json`")
async def fly(body: FlyBody, request: Request, server: ServerDep) -> JSONResponse:
    from antroute.flight import fly as fly_route

    scenario = server.checked_scenario(body.scenario)
    if scenario.member_names:  # the flight flies one UAV: a fleet's would fly none of them
        raise HTTPException(
            400,
            {
                "message": f"scenario: a fleet of {len(scenario.member_names)} members "
                "([[member]]) is not flown on the page yet; fly one member's scenario",
                "field": "member",
            },
        )
    parameters = dict(body.parameters)
    if body.planner == "aco":
        try:
            resolved = api.resolve_parameters("aco", **parameters)
        except ValueError as e:
            raise bad(e) from None
        # a replan walks as many ants for replan_iterations
        most = max(resolved["iterations"], body.replan_iterations)
        server.check_walks({**resolved, "iterations": most})
        # the colony's plan before take-off ends at the server's limit as at its own
        own = parameters.get("time_limit_s")
        limit = server.config.time_limit_s
        parameters["time_limit_s"] = limit if own is None else min(own, limit)
    pop_ups = [
        {"at_km": p.at_km, "radar": {"center": p.center, "radius": p.radius}} for p in body.pop_ups
    ]
    options = {
        "replan_iterations": body.replan_iterations,
        "pheromone_strategy": body.pheromone_strategy,
        "sensor_range_km": body.sensor_range_km,
        "reaction_s": body.reaction_s,
        "certify": body.certify,
        **parameters,
    }

    def job(run: Run, deadline: float) -> tuple[str, Any]:
        def stop() -> bool:
            return run.stop.is_set() or time.monotonic() > deadline

        try:
            out = fly_route(
                scenario, pop_ups, planner=body.planner, seed=body.seed, stop=stop, **options
            )
        except (ValueError, TypeError) as e:
            return "error", {"message": str(e), "field": getattr(e, "field", None)}
        return "result", out

    q = PlanRequest(scenario, body.planner, body.seed, body.parameters, job=job)
    [(kind, data)] = await server.outcomes([server.admit(q)], request)
    if kind == "error":
        raise HTTPException(400, data)
    return JSONResponse(data)
