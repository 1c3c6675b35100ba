"""A plan: answered whole (``POST /api/plan``) or run with its events streamed (``POST
/api/runs``, then ``GET /api/runs/{id}/events``), its status and its cancelling."""

from __future__ import annotations

from typing import Any

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import JSONResponse
from pydantic import Field

from antroute import api
from antroute.serve.events import EventStream
from antroute.serve.runs import Request as PlanRequest
from antroute.serve.scenario import ScenarioBody
from antroute.serve.server import Server, ServerDep, abandon, bad

router = APIRouter()


class PlanBody(ScenarioBody):
    planner: str = Field("aco", description="a planner of GET /api/planners")
    seed: int = Field(0, ge=0, lt=2**64, description="the seed (default 0, as `antroute plan`)")
    parameters: dict[str, Any] = Field(default_factory=dict, description="planner parameters")
    certify: bool = Field(False, description="also solve the optimum and report the gap")
    trajectory: bool = Field(False, description="also add the flyable trajectory")


def plan_request(server: Server, body: PlanBody, streamed: bool = False) -> PlanRequest:
    """The checked run of a plan body: its scenario, parameters and walks within the limits."""
    scenario = server.checked_scenario(body.scenario)
    try:
        resolved = api.resolve_parameters(body.planner, **body.parameters)
    except ValueError as e:
        raise bad(e) from None
    server.check_walks(resolved, max(1, len(scenario.member_names)))
    return PlanRequest(
        scenario,
        body.planner,
        body.seed,
        body.parameters,
        body.certify,
        body.trajectory,
        resolved.get("iterations"),
        streamed=streamed,
    )


@router.post("/api/plan", summary="Plan and answer the result JSON of `antroute plan --json`")
async def plan(body: PlanBody, request: Request, server: ServerDep) -> JSONResponse:
    [(kind, data)] = await server.outcomes([server.admit(plan_request(server, body))], request)
    if kind == "error":
        raise HTTPException(400, data)
    return JSONResponse(data)


@router.post("/api/runs", status_code=202, summary="Start a run; its events stream from /events")
async def start(body: PlanBody, server: ServerDep) -> dict[str, Any]:
    run = server.admit(plan_request(server, body, streamed=True))
    return {"id": run.id, "status": run.status, "ahead": server.runs.ahead(run)}


@router.get("/api/runs/{run_id}", summary="A run's status")
async def status(run_id: str, server: ServerDep) -> dict[str, Any]:
    run = server.find(run_id)
    return {"id": run.id, "status": run.status, "ahead": server.runs.ahead(run)}


@router.get(
    "/api/runs/{run_id}/events",
    summary="Server-Sent Events: status, iteration (about 30 a second at most), then one "
    "result or error",
)
async def events(run_id: str, server: ServerDep) -> EventStream:
    run = server.find(run_id)
    if run.mailbox is None:
        raise HTTPException(
            409, {"message": f"run {run_id!r}: it is answered whole, its events not streamed"}
        )
    if run.reader:
        raise HTTPException(409, {"message": f"run {run_id!r}: its events are already read"})
    run.reader = True
    # ended, or the reader went away or stalled: then the engine stops
    return EventStream(
        run,
        ("status", {"status": run.status, "ahead": server.runs.ahead(run)}),
        server.config.stall_timeout_s,
        lambda: abandon(server.runs, run),
    )


@router.delete("/api/runs/{run_id}", status_code=202, summary="Cancel a run in the engine")
async def cancel(run_id: str, server: ServerDep) -> dict[str, Any]:
    run = server.find(run_id)
    run.stop.set()
    return {"id": run.id, "status": "cancelling" if not run.done.done() else run.status}
