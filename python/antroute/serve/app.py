"""The web application of ``antroute serve``: the page (``antroute/web``) and its JSON API over
the Python API. Every scenario and parameter is checked by the core, whose message a 400 carries;
the server's own limits (cells, walks, runs at once, wall-clock time) only lower the core's."""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import time
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, Literal

from fastapi import FastAPI, HTTPException, Query, Request
from fastapi.responses import FileResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field

from antroute import api
from antroute.api import Scenario, engine
from antroute.errors import ParameterError
from antroute.serve.events import EventStream
from antroute.serve.guard import MAX_BODY_BYTES, Guard, host_names
from antroute.serve.runs import Request as PlanRequest
from antroute.serve.runs import Run, Runs
from antroute.serve.scenario import SCENARIO_SOURCE, read_scenario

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
#: The environment variable that hands `antroute serve`'s settings to its worker process.
CONFIG_VARIABLE = "ANTROUTE_SERVE_CONFIG"


@dataclass
class ServeConfig:
    """The settings of ``antroute serve`` (its options)."""

    host: str = "127.0.0.1"
    port: int = 8765
    max_cells: int = engine.MAX_MAP_CELLS
    max_walks: int = engine.MAX_WALKS
    max_runs: int = field(default_factory=lambda: os.cpu_count() or 1)
    max_queued: int = 32
    time_limit_s: float = 60.0
    max_body_bytes: int = MAX_BODY_BYTES
    allow_hosts: list[str] = field(default_factory=list)
    #: a run whose events nobody asks for this long is cancelled (its client went away)
    attach_timeout_s: float = 15.0
    #: a request's head and its body must each arrive within this many seconds, and a
    #: keep-alive connection is closed when it has been idle this long
    request_timeout_s: float = 30.0
    #: an event reader that takes nothing for this long is dropped and its run stopped
    stall_timeout_s: float = 30.0
    #: most connections held at once; more wait to be accepted
    max_connections: int = 1024

    def check(self) -> None:
        """Refuse settings out of range, naming the option (ParameterError)."""

        def need(ok: bool, option: str, allowed: str, got: Any) -> None:
            if not ok:
                raise ParameterError(f"--{option}: must be {allowed}, got {got!r}")

        need(1 <= self.port <= 65535, "port", "from 1 to 65535", self.port)
        need(
            1 <= self.max_cells <= engine.MAX_MAP_CELLS,
            "max-cells",
            f"from 1 to the core's {engine.MAX_MAP_CELLS:,}",
            self.max_cells,
        )
        need(
            1 <= self.max_walks <= engine.MAX_WALKS,
            "max-walks",
            f"from 1 to the core's {engine.MAX_WALKS:,}",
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
        need(
            0 < self.request_timeout_s <= 3600,
            "request-timeout",
            "in (0, 3600] seconds",
            self.request_timeout_s,
        )
        need(
            1 <= self.max_connections <= 65_535,
            "max-connections",
            "from 1 to 65535",
            self.max_connections,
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


class CompareBody(ScenarioBody):
    planners: list[str] = Field(
        min_length=1, max_length=32, description="planners of GET /api/planners"
    )
    seeds: int = Field(1, ge=1, le=100, description="seeds 0 .. seeds-1 of each seeded planner")
    parameters: dict[str, dict[str, Any]] = Field(
        default_factory=dict, description="parameters of each planner, by its name"
    )


class TerrainBody(ScenarioBody):
    hillshade: bool = Field(True, description="include the hillshade image")
    result: dict[str, Any] | None = Field(
        None, description="a result JSON: also the vertical profile of its route"
    )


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


def _bad(e: Exception, status: int = 400) -> HTTPException:
    """An HTTP error carrying the core's message and, when it has them, its field and line: the
    body is ``{"detail": {"message": ..., "field": ..., "line": ...}}``."""
    return HTTPException(
        status,
        {"message": str(e), "field": getattr(e, "field", None), "line": getattr(e, "line", None)},
    )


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

    def checked_scenario(value: str | dict[str, Any]) -> Scenario:
        """The scenario of a request, within the server's --max-cells (400 otherwise)."""
        try:
            scenario = read_scenario(value)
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
        return scenario

    def check_walks(resolved: dict[str, Any]) -> None:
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

    def plan_request(
        body: PlanBody, scenario: Scenario | None = None, streamed: bool = False
    ) -> PlanRequest:
        scenario = scenario or checked_scenario(body.scenario)
        try:
            resolved = api.resolve_parameters(body.planner, **body.parameters)
        except ValueError as e:
            raise _bad(e) from None
        check_walks(resolved)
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

    def admit(request: PlanRequest, room: int = 1) -> Run:
        """Start a run (429 when the server has no room for ``room`` more)."""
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
            config.attach_timeout_s, lambda: None if run.reader else _abandon(runs, run)
        )
        return run

    @app.get("/", include_in_schema=False)
    async def index() -> FileResponse:
        with resources.as_file(web / "index.html") as page:
            return FileResponse(page, media_type="text/html")

    @app.get("/favicon.ico", include_in_schema=False)
    async def favicon() -> FileResponse:
        # the page links its icon; this answers the browsers and tools that ask for it anyway
        with resources.as_file(web / "favicon.svg") as icon:
            return FileResponse(icon, media_type="image/svg+xml")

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
                for name, summary, seeded, guarantee in engine.CORE_PLANNER_INFO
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
            "turn_model": scenario.turn_model,
            "warnings": scenario.warnings,
            "scenario": definition,
            "toml": scenario.to_toml(),
        }

    async def outcomes(started: list[Run], request: Request) -> list[tuple[str, Any]]:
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
            runs.forget(run)
        return [run.done.result() for run in started]

    @app.post("/api/plan", summary="Plan and answer the result JSON of `antroute plan --json`")
    async def plan(body: PlanBody, request: Request) -> JSONResponse:
        [(kind, data)] = await outcomes([admit(plan_request(body))], request)
        if kind == "error":
            raise HTTPException(400, data)
        return JSONResponse(data)

    @app.post(
        "/api/compare",
        summary="Plan with several planners at once (as `antroute compare`): the table, the runs",
    )
    async def compare(body: CompareBody, request: Request) -> dict[str, Any]:
        from antroute.experiments.compare import STOCHASTIC, Comparison, PlannerSummary, table_rows

        scenario = checked_scenario(body.scenario)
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
        requests = [
            plan_request(
                PlanBody(
                    scenario=body.scenario,
                    planner=name,
                    seed=seed,
                    parameters=body.parameters.get(name, {}),
                    certify=True,
                ),
                scenario,
            )
            for name in body.planners
            for seed in range(body.seeds if name in STOCHASTIC else 1)
        ]
        # every run at once, as the server's --max-runs allows (the rest queue): all or none
        most = config.max_runs + config.max_queued
        if len(requests) > most:
            raise HTTPException(
                400,
                {
                    "message": f"seeds: {len(requests)} runs compared; this server takes at "
                    f"most {most} at once (--max-runs + --max-queued)",
                    "field": "seeds",
                },
            )
        started = [admit(requests[0], room=len(requests))]
        try:
            started += [admit(q) for q in requests[1:]]
        except HTTPException:  # another client took the room meanwhile: none of them runs
            for run in started:
                _abandon(runs, run)
            raise
        done = await outcomes(started, request)
        summaries = {name: PlannerSummary(name) for name in body.planners}
        for q, (kind, data) in zip(requests, done, strict=True):
            if kind == "error":
                raise HTTPException(400, {**data, "message": f"{q.planner}: {data['message']}"})
            summaries[q.planner].runs.append(api.PlanResult(data, None, scenario))
        last = summaries[body.planners[-1]].runs[-1]
        optimum = last.optimal_length_km
        status = last.optimal_status or ("found" if optimum is not None else "no_path")
        comparison = Comparison(scenario, optimum, list(summaries.values()), status)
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

    @app.post(
        "/api/terrain",
        summary="A terrain scenario's hillshade and, for a result, its route's vertical profile",
    )
    async def terrain(body: TerrainBody) -> dict[str, Any]:
        from antroute.serve.terrain import hillshade, route_profile

        scenario = checked_scenario(body.scenario)
        if scenario.ground_heights() is None:
            raise HTTPException(
                400,
                {
                    "message": f"{SCENARIO_SOURCE}: terrain: the scenario has no [terrain] "
                    "(the presets terrain-valley-radar, terrain-ridge, terrain-jacksboro have)",
                    "field": "terrain",
                },
            )
        columns, rows = json.loads(scenario.to_json())["map"]["cells"]
        work = [lambda: hillshade(scenario) if body.hillshade else None]
        work.append(lambda: route_profile(scenario, body.result) if body.result else None)
        shade, profile = await asyncio.gather(*(asyncio.to_thread(w) for w in work))
        return {"columns": columns, "rows": rows, "hillshade": shade, "profile": profile}

    @app.post("/api/fly", summary="Fly the route with pop-up threats, as `antroute fly --json`")
    async def fly(body: FlyBody, request: Request) -> JSONResponse:
        from antroute.flight import fly as fly_route

        scenario = checked_scenario(body.scenario)
        parameters = dict(body.parameters)
        if body.planner == "aco":
            try:
                resolved = api.resolve_parameters("aco", **parameters)
            except ValueError as e:
                raise _bad(e) from None
            # a replan walks as many ants for replan_iterations
            most = max(resolved["iterations"], body.replan_iterations)
            check_walks({**resolved, "iterations": most})
            # the colony's plan before take-off ends at the server's limit as at its own
            own = parameters.get("time_limit_s")
            limit = config.time_limit_s
            parameters["time_limit_s"] = limit if own is None else min(own, limit)
        pop_ups = [
            {"at_km": p.at_km, "radar": {"center": p.center, "radius": p.radius}}
            for p in body.pop_ups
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
        [(kind, data)] = await outcomes([admit(q)], request)
        if kind == "error":
            raise HTTPException(400, data)
        return JSONResponse(data)

    @app.post("/api/runs", status_code=202, summary="Start a run; its events stream from /events")
    async def start(body: PlanBody) -> dict[str, Any]:
        run = admit(plan_request(body, streamed=True))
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
    async def events(run_id: str) -> EventStream:
        run = find(run_id)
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
            ("status", {"status": run.status, "ahead": runs.ahead(run)}),
            config.stall_timeout_s,
            lambda: _abandon(runs, run),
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
        from antroute.io import export

        try:
            result = json.loads(await request.body(), parse_constant=_not_json)
        except (ValueError, RecursionError) as e:  # JSONDecodeError, UnicodeDecodeError too
            raise HTTPException(400, {"message": f"<result>: not a result JSON: {e}"}) from None
        if not isinstance(result, dict) or "scenario_definition" not in result:
            raise HTTPException(
                400, {"message": "<result>: not a result of `antroute plan` or `antroute fly`"}
            )
        name = str(result.get("scenario", "route"))
        suffix, media = EXPORT_FILES[format]
        try:
            # every format, the result JSON too, is checked as `antroute export` checks it
            mission = export.prepare(
                result,
                source="<result>",
                path=path,
                every_point=every_point,
                max_deviation_m=(
                    export.DEFAULT_MAX_DEVIATION_M if max_deviation_m is None else max_deviation_m
                ),
                allow_infeasible=allow_infeasible,
            )
            if format == "json":
                text = json.dumps(result, indent=2, allow_nan=False) + "\n"
            else:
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
    return Guard(app, allowed, config.max_body_bytes, config.request_timeout_s)


def from_environment() -> Guard:
    """The application of ``antroute serve``'s worker process, made with the settings its
    parent put in :data:`CONFIG_VARIABLE` (a JSON object of :class:`ServeConfig`)."""
    app = create_app(ServeConfig(**json.loads(os.environ[CONFIG_VARIABLE])))
    _exit_with(os.getppid())
    return app


def _exit_with(parent: int) -> None:
    """End this worker process when its parent (the server) is gone, even killed: nothing else
    would stop its runs or close its sockets."""
    import threading

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, name="antroute-parent-watch", daemon=True).start()


def _not_json(constant: str) -> None:
    raise ValueError(f"{constant} is not a JSON number (JSON has no NaN or Infinity)")


def _abandon(runs: Runs, run: Run) -> None:
    """Stop a run in the engine (nothing when it has ended) and forget it once it has."""
    if not run.done.done():
        run.stop.set()
    run.done.add_done_callback(lambda _: runs.forget(run))


def _version() -> str:
    from antroute.version import __version__

    return __version__
