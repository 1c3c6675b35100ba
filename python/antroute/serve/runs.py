"""The runs of ``antroute serve``: each plan runs on a thread of its own (the engine releases the
GIL), at most ``max_runs`` at once, the rest queued; its live updates become events that one
reader streams through a :class:`Mailbox` of a few events (newer iterations replace older ones).
A run stops in the engine when it is cancelled, when its reader goes away or stalls and at the
server's wall-clock limit."""

from __future__ import annotations

import asyncio
import math
import secrets
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from antroute import api
from antroute.api import Scenario

#: The least time between two `iteration` events of a run, seconds (at most 30 a second).
EVENT_EVERY_S = 1 / 30
#: The pheromone sent is at most this many cells a side (larger maps are max-pooled).
PHEROMONE_SIDE = 128
#: The pheromone is sent as levels 0..255 of its range, and again only when some cell moved by
#: at least this many levels: a smaller change does not show on the heat map.
PHEROMONE_REDRAW_LEVELS = 8


class Cancelled(Exception):
    """Raised by a fleet's progress callback to stop its plan in the engine."""


@dataclass
class Request:
    """A checked plan request: the scenario, the planner, the seed and its parameters."""

    scenario: Scenario
    planner: str
    seed: int
    parameters: dict[str, Any]
    certify: bool = False
    trajectory: bool = False
    #: the iterations the planner will run, when it has them (the colony, RRT)
    iterations: int | None = None
    #: what the run does instead of a plan (a flight): given the run and the wall-clock limit's
    #: deadline (time.monotonic), gives ("result", data) or ("error", {"message": ...})
    job: Any = None
    #: whether its events are streamed (POST /api/runs); a run answered whole (POST /api/plan,
    #: /api/compare, /api/fly) makes none
    streamed: bool = False


#: how much longer than the server's limit a run may last before the observer stops it
BACKSTOP_GRACE_S = 2.0


def pheromone_levels(tau: np.ndarray) -> np.ndarray:
    """The pheromone map as uint8 levels from its least (0) to its most (255), max-pooled to at most
    :data:`PHEROMONE_SIDE` cells a side (row 0 at the bottom, as the map's)."""
    rows, cols = tau.shape
    k = max(1, math.ceil(max(rows, cols) / PHEROMONE_SIDE))
    if k > 1:
        padded = np.zeros((math.ceil(rows / k) * k, math.ceil(cols / k) * k))
        padded[:rows, :cols] = tau
        tau = padded.reshape(padded.shape[0] // k, k, padded.shape[1] // k, k).max(axis=(1, 3))
    if not tau.size:
        return np.zeros(tau.shape, dtype=np.uint8)
    # levels between the least and the most (the colony keeps a floor under every trail)
    low, top = float(tau.min()), float(tau.max())
    if not (math.isfinite(low) and math.isfinite(top)) or top <= low:
        return np.zeros(tau.shape, dtype=np.uint8)
    return np.clip(np.rint((tau - low) / (top - low) * 255), 0, 255).astype(np.uint8)


#: The kinds of event that end a run's stream.
FINAL_EVENTS = ("result", "error")


class Mailbox:
    """The events of a run not yet sent to its reader: at most one of each kind, so at most
    three (``status``, ``iteration``, then the final ``result`` or ``error``), however long the
    reader takes. A newer ``status`` replaces an older one; a newer ``iteration`` replaces the
    older's route and pheromone (the older pheromone is kept when the newer has none, as the
    page keeps it) and the ``history`` rows of both accumulate, compactly as tuples, so that no
    iteration is missed. Used from the event loop's thread only."""

    ORDER = ("status", "iteration", *FINAL_EVENTS)

    def __init__(self) -> None:
        self.pending: dict[str, Any] = {}
        self.closed = False
        self._ready = asyncio.Event()

    def put(self, kind: str, data: Any) -> None:
        """Keep an event for the reader, coalesced with one of its kind not yet sent."""
        if self.closed or any(k in self.pending for k in FINAL_EVENTS):
            return  # nothing follows the final event, nor reaches a reader gone
        if kind == "iteration":
            fields = api.ITERATION_FIELDS
            rows = [tuple(row[f] for f in fields) for row in data.get("history", ())]
            older = self.pending.get("iteration")
            data = dict(data)
            if older is not None:
                older["history"].extend(rows)  # in place: a long stall costs no copies
                rows = older["history"]
                if "pheromone" not in data and "pheromone" in older:
                    data["pheromone"] = older["pheromone"]
            data["history"] = rows
        self.pending[kind] = data
        self._ready.set()

    async def get(self) -> tuple[str, Any] | None:
        """The oldest kind of event kept (waiting for one), or None once closed."""
        while not self.pending and not self.closed:
            self._ready.clear()
            await self._ready.wait()
        if self.closed:
            return None
        kind = next(k for k in self.ORDER if k in self.pending)
        data = self.pending.pop(kind)
        if kind == "iteration":
            fields = api.ITERATION_FIELDS
            data["history"] = [dict(zip(fields, row, strict=True)) for row in data["history"]]
        return kind, data

    def close(self) -> None:
        """Drop what is kept and wake the reader (gone, stalled or done)."""
        self.closed = True
        self.pending.clear()
        self._ready.set()


@dataclass
class Run:
    """One plan of the server and the events of it not yet read."""

    id: str
    request: Request
    loop: asyncio.AbstractEventLoop
    #: the events for the reader of a streamed run (None for a run answered whole)
    mailbox: Mailbox | None = None
    stop: threading.Event = field(default_factory=threading.Event)
    status: str = "queued"
    #: set to the result dict (or the error message) once the run has ended
    done: asyncio.Future | None = None
    reader: bool = False
    made: float = field(default_factory=time.monotonic)
    _sent_levels: np.ndarray | None = None

    def push(self, event: str, data: Any) -> None:
        """Keep an event for the reader (from any thread); nothing for a run answered whole."""
        if self.mailbox is not None:
            self.loop.call_soon_threadsafe(self.mailbox.put, event, data)

    def finish(self, outcome: tuple[str, Any]) -> None:
        def settle() -> None:
            if self.done is not None and not self.done.done():
                self.done.set_result(outcome)

        self.loop.call_soon_threadsafe(settle)

    def iteration_event(self, update: api.LiveUpdate, total: int | None) -> dict[str, Any] | None:
        """The `iteration` event of a live update (None while the world is set up), the
        pheromone included only when it changed enough to redraw."""
        if not update.iterations:
            return None
        last = update.iterations[-1]
        event: dict[str, Any] = {
            "iteration": last["iteration"],
            "total": total,
            "best_length_cells": last["best_length_cells"],
            "best_so_far_cells": last["best_so_far_cells"],
            "route": update.route,
            "best_route": update.best_route,
            "history": update.iterations,
        }
        if update.pheromone is not None:
            levels = pheromone_levels(update.pheromone)
            old = self._sent_levels
            if (
                old is None
                or old.shape != levels.shape
                or (np.abs(levels.astype(np.int16) - old).max() >= PHEROMONE_REDRAW_LEVELS)
            ):
                self._sent_levels = levels
                event["pheromone"] = {
                    "rows": int(levels.shape[0]),
                    "columns": int(levels.shape[1]),
                    "levels": levels.ravel().tolist(),
                }
        return event


class Runs:
    """The server's runs: admission (at most ``max_runs`` running and ``max_queued`` waiting),
    the worker threads and the wall-clock limit."""

    def __init__(self, max_runs: int, max_queued: int, time_limit_s: float):
        self.max_runs = max_runs
        self.max_queued = max_queued
        self.time_limit_s = time_limit_s
        self.pool = ThreadPoolExecutor(max_workers=max_runs, thread_name_prefix="antroute-run")
        self.runs: dict[str, Run] = {}
        self.lock = threading.Lock()
        self.running = 0

    def active(self) -> int:
        """Runs queued or running."""
        return sum(r.status in ("queued", "running") for r in self.runs.values())

    def start(self, request: Request) -> Run | None:
        """Queue a run, or None when the server has as many as it takes (429)."""
        loop = asyncio.get_running_loop()
        with self.lock:
            if self.active() >= self.max_runs + self.max_queued:
                return None
            run = Run(secrets.token_hex(8), request, loop, Mailbox() if request.streamed else None)
            run.done = loop.create_future()
            self.runs[run.id] = run
        self.pool.submit(self._work, run)
        return run

    def ahead(self, run: Run) -> int:
        """Runs queued before this one."""
        return sum(r.status == "queued" and r.made < run.made for r in self.runs.values())

    def forget(self, run: Run) -> None:
        """Drop a run and whatever of it is kept for its reader (from the event loop)."""
        with self.lock:
            self.runs.pop(run.id, None)
        if run.mailbox is not None:
            run.mailbox.close()

    def _work(self, run: Run) -> None:
        if run.stop.is_set():  # cancelled while it waited
            outcome = ("error", {"message": "the run was cancelled before it started"})
            with self.lock:
                run.status = "error"
            run.push(*outcome)
            run.finish(outcome)
            return
        with self.lock:
            run.status = "running"
            self.running += 1
        try:
            run.push("status", {"status": "running"})
            if run.request.job is None:
                outcome = self._plan(run)
            else:
                outcome = run.request.job(run, time.monotonic() + self.time_limit_s)
        except BaseException as e:  # never lose a run: its reader is told
            outcome = ("error", {"message": f"internal error: {type(e).__name__}: {e}"})
        finally:
            with self.lock:
                self.running -= 1
        with self.lock:
            run.status = "done" if outcome[0] == "result" else "error"
        run.push(*outcome)
        run.finish(outcome)

    def limited(self, planner: str, parameters: dict[str, Any]) -> dict[str, Any]:
        """The parameters of a run, its time limit the server's (`time_limit_s`; a shorter one
        of its own, given or OMPL's default, stands): every planner then ends at the server's
        limit as at its own, termination `time_limit`."""
        params = dict(parameters)
        resolved = api.resolve_parameters(planner, **params)
        if "time_limit_s" in resolved:
            own, limit = resolved["time_limit_s"], self.time_limit_s
            params["time_limit_s"] = limit if own is None else min(own, limit)
        return params

    def _plan(self, run: Run) -> tuple[str, Any]:
        q = run.request
        if api.plans_fleet(q.scenario, q.planner):
            return self._plan_fleet(run)
        started = time.monotonic()
        total = q.iterations
        # Every planner stops itself at the server's limit (termination `time_limit`, below);
        # its clock starts later than this one, so the observer's backstop waits a grace period
        # longer rather than racing it and ending the run as `interrupted`.
        backstop_s = self.time_limit_s + BACKSTOP_GRACE_S

        def live(update: api.LiveUpdate) -> bool:
            if run.stop.is_set() or time.monotonic() - started > backstop_s:
                return False
            if run.mailbox is None:
                return True  # nobody streams this run: no event is made
            event = run.iteration_event(update, total)
            if event is not None:
                run.push("iteration", event)
            return True

        try:
            result = api.plan(
                q.scenario,
                q.planner,
                seed=q.seed,
                certify=q.certify,
                trajectory=q.trajectory,
                live=live,
                live_every_s=EVENT_EVERY_S,
                live_pheromone=q.planner == "aco" and q.streamed,
                **self.limited(q.planner, q.parameters),
            )
        except ValueError as e:  # the core's ScenarioError, ParameterError, LimitError
            return "error", {"message": str(e), "field": getattr(e, "field", None)}
        return "result", result.to_dict()

    def _plan_fleet(self, run: Run) -> tuple[str, Any]:
        """A fleet's plan (a scenario with ``[[member]]``, or a fleet planner): the fleet's
        result JSON (``{"fleet", "members"}``, :meth:`antroute.api.FleetResult.to_dict`). A
        fleet streams no iterations (its planners have none to show; one ``result`` event ends
        its stream); it is stopped in the engine through the progress callback, which the core
        calls a few times a second, and then ends with an error, not a partial fleet."""
        q = run.request
        started = time.monotonic()
        backstop_s = self.time_limit_s + BACKSTOP_GRACE_S

        def progress(_iteration: int, _total: int, _best: float | None) -> None:
            if run.stop.is_set():
                raise Cancelled("the fleet's plan was cancelled (stopped in the engine)")
            if time.monotonic() - started > backstop_s:
                raise Cancelled(
                    "the fleet's plan was stopped at the server's limit of "
                    f"{self.time_limit_s:g} s (--time-limit)"
                )

        try:
            result = api.plan(
                q.scenario,
                q.planner,
                seed=q.seed,
                certify=q.certify,
                trajectory=q.trajectory,
                progress=progress,
                **self.limited(q.planner, q.parameters),
            )
        except Cancelled as e:
            return "error", {"message": str(e), "field": None}
        except ValueError as e:  # the core's ScenarioError, ParameterError, LimitError
            return "error", {"message": str(e), "field": getattr(e, "field", None)}
        return "result", result.to_dict()
