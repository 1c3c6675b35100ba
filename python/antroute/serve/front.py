"""``POST /api/pareto``: the exact front (or with ``planner`` ``aco`` the colonies' front) of
(length, detection) routes of a flat scenario, as
``antroute pareto --json`` writes it (:func:`antroute.api.front.pareto`: the radar areas open,
as in risk mode), computed on one of the server's runs: its admission (``--max-runs``,
``--max-queued``), its wall-clock limit, and stopped in the engine when its client goes away."""

from __future__ import annotations

import time
from typing import Any, Literal

from fastapi import APIRouter, HTTPException, Request
from fastapi.responses import JSONResponse
from pydantic import Field

from antroute.api.front import pareto
from antroute.serve.runs import Cancelled, Run
from antroute.serve.runs import Request as PlanRequest
from antroute.serve.scenario import ScenarioBody
from antroute.serve.server import ServerDep

router = APIRouter()


class FrontBody(ScenarioBody):
    max_length_km: float | None = Field(
        None, gt=0, description="seek routes at most this long, km (default: any length)"
    )
    planner: Literal["optimal", "aco"] = Field(
        "optimal",
        description="optimal: the exact front; aco: the colonies' front, with its hypervolume "
        "against the exact front's",
    )
    seed: int = Field(0, ge=0, le=2**63 - 1, description="the colonies' seed (planner aco)")


@router.post(
    "/api/pareto",
    summary="The exact front of route length against detection (as `antroute pareto --json`)",
)
async def front(body: FrontBody, request: Request, server: ServerDep) -> JSONResponse:
    scenario = server.checked_scenario(body.scenario)
    # the front is one UAV's routes, from the scenario's start to its target
    if scenario.member_names:
        raise HTTPException(
            400,
            {
                "message": f"scenario: a fleet of {len(scenario.member_names)} members "
                "([[member]]) has no one front; the front is one UAV's (remove the members)",
                "field": "member",
            },
        )
    limit = server.config.time_limit_s

    def job(run: Run, deadline: float) -> tuple[str, Any]:
        # the core calls this between rounds of the search's expansions: raising stops it there
        def progress(_done: int, _total: int, _best: float | None) -> None:
            if run.stop.is_set():
                raise Cancelled("the front's search was cancelled (stopped in the engine)")
            if time.monotonic() > deadline:
                raise Cancelled(
                    f"the front's search was stopped at the server's limit of {limit:g} s "
                    "(--time-limit)"
                )

        try:
            report = pareto(
                scenario,
                max_length_km=body.max_length_km,
                progress=progress,
                planner=body.planner,
                seed=body.seed,
                # the engine's own stop at the limit: the hazard table of a front over
                # terrain calls no progress while it is made
                time_limit_s=limit,
            )
        except Cancelled as e:
            return "error", {"message": str(e), "field": None}
        except ValueError as e:  # the core's ScenarioError, ParameterError, LimitError
            return "error", {"message": str(e), "field": getattr(e, "field", None)}
        if not report["complete"]:
            # the engine stopped itself at the limit
            return "error", {
                "message": f"the front's search was stopped at the server's limit of {limit:g} s "
                "(--time-limit)",
                "field": None,
            }
        return "result", report

    q = PlanRequest(scenario, "pareto", body.seed, {}, job=job)
    [(kind, data)] = await server.outcomes([server.admit(q)], request)
    if kind == "error":
        raise HTTPException(400, data)
    return JSONResponse(data)
