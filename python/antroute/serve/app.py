"""The web application of ``antroute serve``: the page (``antroute/web``) and its JSON API over
the Python API, one router a concern. Every scenario and parameter is checked by the core, whose
message a 400 carries; the server's own limits (cells, walks, runs at once, wall-clock time) only
lower the core's.

The routers: :mod:`~antroute.serve.page` (the page and its static files),
:mod:`~antroute.serve.catalogue` (planners, limits, presets, validation),
:mod:`~antroute.serve.plans` (a plan and its event stream), :mod:`~antroute.serve.comparison`,
:mod:`~antroute.serve.front` (the exact front), :mod:`~antroute.serve.relief` (terrain),
:mod:`~antroute.serve.flying` and :mod:`~antroute.serve.downloads` (exports); what they share
is :mod:`~antroute.serve.server`."""

from __future__ import annotations

import contextlib
import json
import os
import time

from fastapi import FastAPI

from antroute.serve import catalogue, comparison, downloads, flying, front, page, plans, relief
from antroute.serve.config import ServeConfig
from antroute.serve.guard import Guard, host_names
from antroute.serve.runs import Runs
from antroute.serve.server import Server

__all__ = ["CONFIG_VARIABLE", "ServeConfig", "create_app", "from_environment"]

#: The environment variable that hands `antroute serve`'s settings to its worker process.
CONFIG_VARIABLE = "ANTROUTE_SERVE_CONFIG"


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
    app.state.server = Server(config, runs)
    app.include_router(page.router)
    app.mount("/static", page.static_files(), name="static")
    for concern in (catalogue, plans, comparison, front, relief, flying, downloads):
        app.include_router(concern.router)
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


def _version() -> str:
    from antroute.version import __version__

    return __version__
