"""The web application of ``antroute serve``: the page (``antroute/web``) and its JSON API over
the Python API. Every scenario and parameter is checked by the core, whose message a 400 carries;
the server's own limits (cells, walks, runs at once, wall-clock time) only lower the core's."""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, Literal

from fastapi import FastAPI, HTTPException, Query, Request
from fastapi.responses import FileResponse, JSONResponse, Response, StreamingResponse
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field

from antroute import _core, api
from antroute.serve.guard import MAX_BODY_BYTES, Guard, host_names
from antroute.serve.runs import Request as PlanRequest
from antroute.serve.runs import Run, Runs

#: The formats of `POST /api/export`: `antroute export`'s, and the result JSON itself.
EXPORT_FORMATS = ("qgc-plan", "wpl", "kml", "geojson", "csv", "json")
#: The file name suffix and media type of each export.
EXPORT_FILES = {
    "qgc-plan": ("plan", "application/json"),
    "wpl": ("waypoints", "text/plain"),
    "kml": ("kml", "application/vnd.google-earth.kml+xml"),
    "geojson": ("geojson", "application/geo+json"),
    "csv": ("csv", "text/csv"),
    "json": ("json", "application/json"),
}
#: What messages name as the file of a scenario sent in a request.
SCENARIO_SOURCE = "<scenario>"


@dataclass
class ServeConfig:
    """The settings of ``antroute serve`` (its options)."""

    host: str = "127.0.0.1"
    port: int = 8765
    max_cells: int = _core.MAX_MAP_CELLS
    max_walks: int = _core.MAX_WALKS
    max_runs: int = field(default_factory=lambda: os.cpu_count() or 1)
    max_queued: int = 32
    time_limit_s: float = 60.0
    max_body_bytes: int = MAX_BODY_BYTES
    allow_hosts: list[str] = field(default_factory=list)
    #: a run whose events nobody asks for this long is cancelled (its client went away)
    attach_timeout_s: float = 15.0

    def check(self) -> None:
        """Refuse settings out of range, naming the option (ParameterError)."""

        def need(ok: bool, option: str, allowed: str, got: Any) -> None:
            if not ok:
                raise _core.ParameterError(f"--{option}: must be {allowed}, got {got!r}")

        need(1 <= self.port <= 65535, "port", "from 1 to 65535", self.port)
        need(
            1 <= self.max_cells <= _core.MAX_MAP_CELLS,
            "max-cells",
            f"from 1 to the core's {_core.MAX_MAP_CELLS:,}",
            self.max_cells,
        )
        need(
            1 <= self.max_walks <= _core.MAX_WALKS,
            "max-walks",
            f"from 1 to the core's {_core.MAX_WALKS:,}",
            self.max_walks,
        )
        need(1 <= self.max_runs <= 1024, "max-runs", "from 1 to 1024", self.max_runs)
        need(0 <= self.max_queued <= 10_000, "max-queued", "from 0 to 10000", self.max_queued)
        need(
            0 < self.time_limit_s <= 86_400,
            "time-limit",
            "in (0, 86400] seconds",
            self.time_limit_s,
        )


class ScenarioBody(BaseModel):
    scenario: str | dict[str, Any] = Field(
        description="the scenario: TOML text, GeoJSON, or the JSON object of the TOML's keys"
    )


class PlanBody(ScenarioBody):
    planner: str = Field("aco", description="a planner of GET /api/planners")
    seed: int = Field(0, ge=0, lt=2**64, description="the seed (default 0, as `antroute plan`)")
    parameters: dict[str, Any] = Field(default_factory=dict, description="planner parameters")
    certify: bool = Field(False, description="also solve the optimum and report the gap")
    trajectory: bool = Field(False, description="also add the flyable trajectory")


def _bad(e: Exception, status: int = 400) -> HTTPException:
    """An HTTP error carrying the core's message and, when it has them, its field and line: the
    body is ``{"detail": {"message": ..., "field": ..., "line": ...}}``."""
    return HTTPException(
        status,
        {"message": str(e), "field": getattr(e, "field", None), "line": getattr(e, "line", None)},
    )


def read_scenario(value: str | dict[str, Any]) -> _core.Scenario:
    """The scenario of a request, read as its file would be (ScenarioError on bad input)."""
    if isinstance(value, dict):
        geo = value.get("type") in ("FeatureCollection", "Feature")
        text, fmt = json.dumps(value), "geojson" if geo else "json"
    else:
        text = value
        fmt = "toml"
        if text.lstrip().startswith("{"):
            try:
                kind = json.loads(text).get("type")
            except (json.JSONDecodeError, AttributeError):
                kind = None
            fmt = "geojson" if kind in ("FeatureCollection", "Feature") else "json"
    scenario = api.scenario_from_text(text, SCENARIO_SOURCE, fmt)
    terrain = json.loads(scenario.to_json()).get("terrain") or {}
    if terrain.get("dem") is not None and scenario.terrain_heights() is None:
        raise _core.ScenarioError(
            f"{SCENARIO_SOURCE}: terrain.dem: the server reads no file a request names; send the "
            "scenario with its heights (terrain.heights_m, as GET /api/presets/NAME gives it)"
        )
    return scenario


def create_app(config: ServeConfig | None = None) -> Guard:
    """The ASGI application: the page at ``/``, the API under ``/api`` (OpenAPI page at
    ``/docs``), behind the :class:`~antroute.serve.guard.Guard`; the FastAPI app is its
    ``.app``."""
    config = config or ServeConfig()
    config.check()
    runs = Runs(config.max_runs, config.max_queued, config.time_limit_s)

    @contextlib.asynccontextmanager
    async def lifespan(_app):
        yield
        for run in list(runs.runs.values()):  # shutdown: stop every run in the engine
            run.stop.set()
        runs.pool.shutdown(wait=True, cancel_futures=True)

    app = FastAPI(
        title="antroute",
        summary="Threat-avoiding UAV route planning: the live planning page and its JSON API",
        version=_version(),
        lifespan=lifespan,
    )
    app.state.runs = runs
    app.state.config = config
    web = resources.files("antroute") / "web"

    def plan_request(body: PlanBody) -> PlanRequest:
        try:
            scenario = read_scenario(body.scenario)
            resolved = api.resolve_parameters(body.planner, **body.parameters)
        except ValueError as e:
            raise _bad(e) from None
        definition = json.loads(scenario.to_json())
        columns, rows = definition["map"]["cells"]
        if columns * rows > config.max_cells:
            raise HTTPException(
                400,
                {
                    "message": f"{SCENARIO_SOURCE}: map.cells: {columns} x "
                    f"{rows} = {columns * rows:,} cells; this server plans at most "
                    f"{config.max_cells:,} (--max-cells)",
                    "field": "map.cells",
                    "line": None,
                },
            )
        walks = resolved.get("ants", 1) * resolved.get("iterations", 1)
        if "ants" in resolved and walks > config.max_walks:
            raise HTTPException(
                400,
                {
                    "message": f"parameter `ants x iterations`: {walks:,} walks;"
                    f" this server runs at most {config.max_walks:,} (--max-walks)",
                    "field": "ants x iterations",
                    "line": None,
                },
            )
        return PlanRequest(
            scenario,
            body.planner,
            body.seed,
            body.parameters,
            body.certify,
            body.trajectory,
            resolved.get("iterations"),
        )

    def admit(request: PlanRequest) -> Run:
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
            config.attach_timeout_s, lambda: None if run.reader else _abandon(runs, run)
        )
        return run

    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        with resources.as_file(web / "index.html") as page:
            return FileResponse(page, media_type="text/html")

    with resources.as_file(web) as folder:
        app.mount("/static", StaticFiles(directory=folder), name="static")

    @app.get("/api/planners", summary="Planners, their parameters and defaults; the limits")
    async def planners() -> dict[str, Any]:
        return {
            "planners": [
                {
                    "name": name,
                    "summary": summary,
                    "seeded": seeded,
                    "guarantee": guarantee,
                    "defaults": api.resolve_parameters(name),
                }
                for name, summary, seeded, guarantee in _core.PLANNER_INFO
            ],
            "choices": {
                "heuristic": _core.HEURISTICS,
                "variant": _core.VARIANTS,
                "pheromone": _core.PHEROMONES,
                "radar": _core.RADAR_MODES,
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

    @app.get("/api/presets", summary="The built-in scenarios")
    async def presets() -> list[dict[str, str]]:
        return [{"name": n, "description": d} for n, d in api.list_presets()]

    @app.get("/api/presets/{name}", summary="A preset as JSON and as TOML")
    async def preset(name: str) -> dict[str, Any]:
        try:
            toml = api.preset_toml(name)  # only a preset's name: never a path on this machine
            scenario = api.load_scenario(name)
        except ValueError as e:
            raise _bad(e, 404) from None
        return {"name": name, "scenario": json.loads(scenario.to_json()), "toml": toml}

    @app.post("/api/validate", summary="A scenario's derived facts, or the core's error")
    async def validate(body: ScenarioBody) -> dict[str, Any]:
        try:
            scenario = read_scenario(body.scenario)
        except ValueError as e:
            raise _bad(e) from None
        definition = json.loads(scenario.to_json())
        return {
            "name": scenario.name,
            "r_min_km": scenario.r_min_km,
            "r_min_paper_km": scenario.r_min_paper_km,
            "r_min_level_km": scenario.r_min_level_km,
            "warnings": scenario.warnings,
            "scenario": definition,
            "toml": scenario.to_toml(),
        }

    @app.post("/api/plan", summary="Plan and answer the result JSON of `antroute plan --json`")
    async def plan(body: PlanBody, request: Request) -> JSONResponse:
        run = admit(plan_request(body))
        run.reader = True
        while not run.done.done():
            await asyncio.wait({run.done}, timeout=0.25)
            if not run.done.done() and await request.is_disconnected():
                run.stop.set()  # the client went away: stop the engine
        runs.forget(run)
        kind, data = run.done.result()
        if kind == "error":
            raise HTTPException(400, data)
        return JSONResponse(data)

    @app.post("/api/runs", status_code=202, summary="Start a run; its events stream from /events")
    async def start(body: PlanBody) -> dict[str, Any]:
        run = admit(plan_request(body))
        return {"id": run.id, "status": run.status, "ahead": runs.ahead(run)}

    def find(run_id: str) -> Run:
        run = runs.runs.get(run_id)
        if run is None:
            raise HTTPException(
                404,
                {
                    "message": f"run {run_id!r}: no such run (it ended and was "
                    "read, or never existed)"
                },
            )
        return run

    @app.get("/api/runs/{run_id}", summary="A run's status")
    async def status(run_id: str) -> dict[str, Any]:
        run = find(run_id)
        return {"id": run.id, "status": run.status, "ahead": runs.ahead(run)}

    @app.get(
        "/api/runs/{run_id}/events",
        summary="Server-Sent Events: status, iteration (about 30 a second at most), then one "
        "result or error",
    )
    async def events(run_id: str) -> StreamingResponse:
        run = find(run_id)
        if run.reader:
            raise HTTPException(409, {"message": f"run {run_id!r}: its events are already read"})
        run.reader = True

        async def stream():
            try:
                yield _sse("status", {"status": run.status, "ahead": runs.ahead(run)})
                while True:
                    kind, data = await run.events.get()
                    yield _sse(kind, data)
                    if kind in ("result", "error"):
                        return
            finally:
                # ended, or the reader went away: then the engine stops
                _abandon(runs, run)

        return StreamingResponse(
            stream(),
            media_type="text/event-stream",
            headers={"Cache-Control": "no-store", "X-Accel-Buffering": "no"},
        )

    @app.delete("/api/runs/{run_id}", status_code=202, summary="Cancel a run in the engine")
    async def cancel(run_id: str) -> dict[str, Any]:
        run = find(run_id)
        run.stop.set()
        return {"id": run.id, "status": "cancelling" if not run.done.done() else run.status}

    @app.post("/api/export", summary="A result JSON as a mission file, as `antroute export` writes")
    async def export_route(
        request: Request,
        format: Literal["qgc-plan", "wpl", "kml", "geojson", "csv", "json"] = Query(),
        path: Literal["lattice", "trajectory"] | None = None,
        every_point: bool = False,
        allow_infeasible: bool = False,
        max_deviation_m: float | None = None,
    ) -> Response:
        from antroute import export

        try:
            result = json.loads(await request.body())
        except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as e:
            raise HTTPException(400, {"message": f"<result>: not a result JSON: {e}"}) from None
        name = str(result.get("scenario", "route")) if isinstance(result, dict) else "route"
        suffix, media = EXPORT_FILES[format]
        if format == "json":
            if not isinstance(result, dict) or "scenario_definition" not in result:
                raise HTTPException(400, {"message": "<result>: not a result of `antroute plan`"})
            text = json.dumps(result, indent=2) + "\n"
        else:
            try:
                mission = export.prepare(
                    result,
                    source="<result>",
                    path=path,
                    every_point=every_point,
                    max_deviation_m=(
                        export.DEFAULT_MAX_DEVIATION_M
                        if max_deviation_m is None
                        else max_deviation_m
                    ),
                    allow_infeasible=allow_infeasible,
                )
                text = export.WRITERS[format](mission)
            except ValueError as e:
                raise _bad(e) from None
        safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in name)[:80] or "route"
        return Response(
            text,
            media_type=media,
            headers={"Content-Disposition": f'attachment; filename="{safe}.{suffix}"'},
        )

    allowed = host_names(config.host, config.allow_hosts)
    return Guard(app, allowed, config.max_body_bytes)


def _sse(event: str, data: Any) -> str:
    return f"event: {event}\ndata: {json.dumps(data, allow_nan=False)}\n\n"


def _abandon(runs: Runs, run: Run) -> None:
    """Stop a run in the engine (nothing when it has ended) and forget it once it has."""
    if not run.done.done():
        run.stop.set()
    run.done.add_done_callback(lambda _: runs.forget(run))


def _version() -> str:
    from antroute import __version__

    return __version__
