"""``POST /api/fly``: fly the route with pop-up threats, as ``antroute fly --json`` does, on one
of the server's runs (its limits, its wall-clock deadline, stopped when its client goes away)."""

from __future__ import annotations

import time
from typing import Any, Literal

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import JSONResponse
from pydantic import BaseModel, Field, model_validator

from antroute import api
from antroute.flight.fleet import FLEET_FLIGHT_PLANNERS
from antroute.serve.runs import Request as PlanRequest
from antroute.serve.runs import Run
from antroute.serve.scenario import ScenarioBody
from antroute.serve.server import ServerDep, bad

router = APIRouter()


class PopUp(BaseModel):
    at_km: float | None = Field(
        None, description="one UAV: the distance flown when the radar appears, km"
    )
    at_s: float | None = Field(
        None, description="a fleet (or one UAV): when the radar appears, s from the start"
    )
    center: list[float] = Field(min_length=2, max_length=2, description="its centre, cells")
    radius: float = Field(description="its radius, cells")

    @model_validator(mode="after")
    def _one_moment(self) -> PopUp:
        if (self.at_km is None) == (self.at_s is None):
            raise ValueError("give exactly one of at_km (one UAV) and at_s (a fleet)")
        return self

    def event(self) -> dict[str, Any]:
        when = {"at_km": self.at_km} if self.at_s is None else {"at_s": self.at_s}
        return {**when, "radar": {"center": self.center, "radius": self.radius}}


#: What a flight plans and replans with: one UAV's replanners, then the fleet planners.
FLIGHT_PLANNERS = ("aco", "optimal", *FLEET_FLIGHT_PLANNERS)


class FlyBody(ScenarioBody):
    planner: Literal[FLIGHT_PLANNERS] | None = Field(  # type: ignore[valid-type]
        None,
        description="plans and replans: aco (default) or optimal for one UAV; for a fleet a "
        "fleet planner (default prioritised), its replans prioritised",
    )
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
    from antroute.flight import fly_fleet
    from antroute.flight.fleet import check_planner

    scenario = server.checked_scenario(body.scenario)
    fleet = bool(scenario.member_names)
    try:
        planner = check_planner(body.planner, fleet)
    except ValueError as e:
        raise bad(e) from None
    parameters = dict(body.parameters)
    if planner == "aco":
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
    pop_ups = [p.event() for p in body.pop_ups]
    common = {
        "sensor_range_km": body.sensor_range_km,
        "reaction_s": body.reaction_s,
        "certify": body.certify,
        **parameters,
    }
    if fleet:
        # the fleet's engine time within the server's limit, as a plan's
        limit = server.config.time_limit_s
        common["flight_time_limit_s"] = min(limit, common.get("flight_time_limit_s", limit))
        options = common
        fly_route_of = fly_fleet
    else:
        options = {
            "replan_iterations": body.replan_iterations,
            "pheromone_strategy": body.pheromone_strategy,
            **common,
        }
        fly_route_of = fly_route

    def job(run: Run, deadline: float) -> tuple[str, Any]:
        def stop() -> bool:
            return run.stop.is_set() or time.monotonic() > deadline

        try:
            out = fly_route_of(
                scenario, pop_ups, planner=planner, seed=body.seed, stop=stop, **options
            )
        except (ValueError, TypeError) as e:
            return "error", {"message": str(e), "field": getattr(e, "field", None)}
        return "result", out

    q = PlanRequest(scenario, planner, body.seed, body.parameters, job=job)
    [(kind, data)] = await server.outcomes([server.admit(q)], request)
    if kind == "error":
        raise HTTPException(400, data)
    return JSONResponse(data)
