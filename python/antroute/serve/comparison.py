"""``POST /api/compare``: several planners on one scenario, as ``antroute compare``. The
comparison is :func:`antroute.experiments.compare.compare` itself; the server gives it its
limits (``check``) and plans its runs at once on the server's runs (``runner``): all of them
admitted or none, each within the wall-clock limit, all stopped when the client goes away."""

from __future__ import annotations

import asyncio
import contextlib
import threading
from collections.abc import Callable, Iterator
from functools import partial
from typing import Any, TypeVar

from fastapi import APIRouter, HTTPException, Request
from pydantic import Field

from antroute import api
from antroute.experiments.compare import PlannedRun, table_rows
from antroute.experiments.compare import compare as compare_runs
from antroute.serve.runs import Request as PlanRequest
from antroute.serve.runs import Run
from antroute.serve.scenario import ScenarioBody
from antroute.serve.server import Server, ServerDep, abandon, bad

router = APIRouter()
T = TypeVar("T")


class CompareBody(ScenarioBody):
    planners: list[str] = Field(
        min_length=1, max_length=32, description="planners of GET /api/planners"
    )
    seeds: int = Field(1, ge=1, le=100, description="seeds 0 .. seeds-1 of each seeded planner")
    parameters: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="parameters of each planner, by its name"
    )


async def run_all(
    server: Server, requests: list[PlanRequest], request: Request
) -> list[tuple[str, Any]]:
    """Start every run at once, as the server's --max-runs allows (the rest queue), or none of
    them (429), and wait for their outcomes."""
    started: list[Run] = [server.admit(requests[0], room=len(requests))]
    try:
        started += [server.admit(q) for q in requests[1:]]
    except HTTPException:  # another client took the room meanwhile: none of them runs
        for run in started:
            abandon(server.runs, run)
        raise
    return await server.outcomes(started, request)


async def in_own_thread(work: Callable[..., T], *args: Any, **kwargs: Any) -> T:
    """``work(*args, **kwargs)`` on a thread of its own (not the loop's default pool, which
    the terrain shares: a comparison waits there for its runs as long as they take)."""
    loop = asyncio.get_running_loop()
    future: asyncio.Future[T] = loop.create_future()

    def settle(outcome: Callable[[], None]) -> None:
        if not future.done():  # not when the request was cancelled meanwhile
            outcome()

    def thread() -> None:
        try:
            value = work(*args, **kwargs)
        except BaseException as e:  # the request is told, as by asyncio.to_thread
            outcome = partial(future.set_exception, e)
        else:
            outcome = partial(future.set_result, value)
        with contextlib.suppress(RuntimeError):  # the loop closed: the server has shut down
            loop.call_soon_threadsafe(settle, outcome)

    threading.Thread(target=thread, name="antroute-compare", daemon=True).start()
    return await future


@router.post(
    "/api/compare",
    summary="Plan with several planners at once (as `antroute compare`): the table, the runs",
)
async def compare(body: CompareBody, request: Request, server: ServerDep) -> dict[str, Any]:
    scenario = server.checked_scenario(body.scenario)
    # a comparison's table and routes are one UAV's: a fleet is planned by Run (/api/runs)
    if scenario.member_names:
        raise HTTPException(
            400,
            {
                "message": f"scenario: a fleet of {len(scenario.member_names)} members "
                "([[member]]) is not compared; plan it with a planner (Run, /api/plan)",
                "field": "member",
            },
        )
    fleet = [name for name in body.planners if api.plans_fleet(scenario, name)]
    if fleet:
        raise HTTPException(
            400,
            {
                "message": f"planners: {', '.join(fleet)}: a fleet's planner; compare plans "
                "one UAV (give the scenario [[member]]s and Run it)",
                "field": "planners",
            },
        )
    twice = sorted({name for name in body.planners if body.planners.count(name) > 1})
    if twice:
        raise HTTPException(
            400,
            {"message": f"planners: {', '.join(twice)}: given twice", "field": "planners"},
        )
    unknown = set(body.parameters) - set(body.planners)
    if unknown:
        raise HTTPException(
            400,
            {
                "message": f"parameters: {', '.join(sorted(unknown))}: not among the "
                f"planners compared ({', '.join(body.planners)})",
                "field": "parameters",
            },
        )
    loop = asyncio.get_running_loop()

    def check(_planner: str, resolved: dict[str, Any]) -> None:
        server.check_walks(resolved)

    def runner(scenario: Any, runs: Iterator[PlannedRun], total: int) -> list[api.PlanResult]:
        # called by compare on its thread: the runs start and are awaited on the loop
        most = server.config.max_runs + server.config.max_queued
        if total > most:
            raise HTTPException(
                400,
                {
                    "message": f"seeds: {total} runs compared; this server takes at "
                    f"most {most} at once (--max-runs + --max-queued)",
                    "field": "seeds",
                },
            )
        requests = [
            PlanRequest(scenario, r.planner, r.seed, r.parameters, certify=True) for r in runs
        ]
        done = asyncio.run_coroutine_threadsafe(run_all(server, requests, request), loop).result()
        for q, (kind, data) in zip(requests, done, strict=True):
            if kind == "error":
                raise HTTPException(400, {**data, "message": f"{q.planner}: {data['message']}"})
        return [api.PlanResult(data, None, scenario) for _, data in done]

    try:
        comparison = await in_own_thread(
            compare_runs,
            scenario,
            body.planners,
            body.seeds,
            body.parameters,
            check=check,
            runner=runner,
            keep_results=True,
        )
    except ValueError as e:  # a planner or its parameters refused by the core
        raise bad(e) from None
    columns, rows = table_rows(comparison)
    out = comparison.to_dict()
    out["heading"] = comparison.heading()
    out["table"] = {"columns": columns, "rows": rows}
    out["routes"] = [
        {
            "planner": s.planner,
            "seed": r.seed,
            "waypoints": r.waypoints,
            "feasible": r.feasible,
        }
        for s in comparison.summaries
        if (r := s.representative()) is not None
    ]
    return out
