"""What every router of ``antroute serve`` shares: the settings and the run registry of the
server (:class:`Server`, a request's dependency), the server's own limits on a request (cells,
walks, runs at once) and the waiting for runs answered whole."""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from typing import Annotated, Any

from fastapi import Depends, HTTPException, Request

from antroute.api import Scenario
from antroute.serve.config import ServeConfig
from antroute.serve.runs import Request as PlanRequest
from antroute.serve.runs import Run, Runs
from antroute.serve.scenario import SCENARIO_SOURCE, read_scenario


def bad(e: Exception, status: int = 400) -> HTTPException:
    """An HTTP error carrying the core's message and, when it has them, its field and line: the
    body is ``{"detail": {"message": ..., "field": ..., "line": ...}}``."""
    return HTTPException(
        status,
        {"message": str(e), "field": getattr(e, "field", None), "line": getattr(e, "line", None)},
    )


def abandon(runs: Runs, run: Run) -> None:
    """Stop a run in the engine (nothing when it has ended) and forget it once it has."""
    if not run.done.done():
        run.stop.set()
    run.done.add_done_callback(lambda _: runs.forget(run))


@dataclass
class Server:
    """The settings and the runs of one application (its ``app.state.server``)."""

    config: ServeConfig
    runs: Runs

    def checked_scenario(self, value: str | dict[str, Any]) -> Scenario:
        """The scenario of a request, within the server's --max-cells (400 otherwise)."""
        try:
            scenario = read_scenario(value)
        except ValueError as e:
            raise bad(e) from None
        definition = scenario.to_dict()
        columns, rows = definition["map"]["cells"]
        if columns * rows > self.config.max_cells:
            raise HTTPException(
                400,
                {
                    "message": f"{SCENARIO_SOURCE}: map.cells: {columns} x "
                    f"{rows} = {columns * rows:,} cells; this server plans at most "
                    f"{self.config.max_cells:,} (--max-cells)",
                    "field": "map.cells",
                    "line": None,
                },
            )
        return scenario

    def check_walks(self, resolved: dict[str, Any], members: int = 1) -> None:
        """Refuse parameters whose colony walks more ants than the server's --max-walks (400);
        a fleet's ``members`` each walk them (a one-UAV planner plans each member alone)."""
        walks = resolved.get("ants", 1) * resolved.get("iterations", 1)
        if "ants" in resolved and walks * members > self.config.max_walks:
            each = f" for each of {members} members, {walks * members:,}" if members > 1 else ""
            raise HTTPException(
                400,
                {
                    "message": f"parameter `ants x iterations`: {walks:,} walks{each};"
                    f" this server runs at most {self.config.max_walks:,} (--max-walks)",
                    "field": "ants x iterations",
                    "line": None,
                },
            )

    def admit(self, request: PlanRequest, room: int = 1) -> Run:
        """Start a run (429 when the server has no room for ``room`` more)."""
        config, runs = self.config, self.runs
        run = None
        if runs.active() + room <= config.max_runs + config.max_queued:
            run = runs.start(request)
        if run is None:
            raise HTTPException(
                429,
                {
                    "message": f"this server runs {config.max_runs} plans at "
                    f"once and queues {config.max_queued}; all are taken, try again shortly "
                    "(--max-runs, --max-queued)"
                },
            )
        # a run nobody reads is cancelled: its client went away before asking for its events
        run.loop.call_later(
            config.attach_timeout_s, lambda: None if run.reader else abandon(runs, run)
        )
        return run

    async def outcomes(self, started: list[Run], request: Request) -> list[tuple[str, Any]]:
        """Wait for runs read by this request; a client that goes away stops them all."""
        for run in started:
            run.reader = True
        pending = {run.done for run in started}
        while pending:
            _, pending = await asyncio.wait(pending, timeout=0.25)
            if pending and await request.is_disconnected():
                for run in started:
                    run.stop.set()  # the client went away: stop the engine
        for run in started:
            self.runs.forget(run)
        return [run.done.result() for run in started]

    def find(self, run_id: str) -> Run:
        """The run of an id (404 when there is none)."""
        run = self.runs.runs.get(run_id)
        if run is None:
            raise HTTPException(
                404,
                {
                    "message": f"run {run_id!r}: no such run (it ended and was "
                    "read, or never existed)"
                },
            )
        return run


def server(request: Request) -> Server:
    """The :class:`Server` of the application answering ``request``."""
    return request.app.state.server


#: An endpoint's parameter of this type is given the application's :class:`Server`.
ServerDep = Annotated[Server, Depends(server)]
