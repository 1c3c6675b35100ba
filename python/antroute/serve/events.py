"""The event stream of a run (``GET /api/runs/{id}/events``) as Server-Sent Events: the run's
:class:`~antroute.serve.runs.Mailbox` sent one event at a time. A reader that takes no more
within the stall limit (its connection's buffers full) is dropped and its run stopped, so a
client that never reads holds no more than a few events and the socket's buffers."""

from __future__ import annotations

import asyncio
import json
import logging
from collections.abc import Callable
from typing import Any

from starlette.responses import Response

from antroute.serve.runs import FINAL_EVENTS, Run

log = logging.getLogger("antroute.serve")

#: The response head of an event stream.
HEADERS = [
    (b"content-type", b"text/event-stream; charset=utf-8"),
    (b"cache-control", b"no-store"),
    (b"x-accel-buffering", b"no"),  # a reverse proxy passes each event on at once
]


def sse(event: str, data: Any) -> bytes:
    """One Server-Sent Event."""
    return f"event: {event}\ndata: {json.dumps(data, allow_nan=False)}\n\n".encode()


class EventStream(Response):
    """An ASGI response streaming a run's events until its final one. ``first`` is sent before
    the mailbox's; ``ended`` is called once the stream ends, however it ends (the run is then
    stopped unless it has ended)."""

    media_type = "text/event-stream"

    def __init__(self, run: Run, first: tuple[str, Any], stall_s: float, ended: Callable[[], None]):
        self.background = None
        self.run = run
        self.first = first
        self.stall_s = stall_s
        self.ended = ended

    async def __call__(self, scope, receive, send) -> None:
        mailbox = self.run.mailbox
        assert mailbox is not None, "only a streamed run has events"

        async def watch() -> None:  # the client going away ends the stream at once
            while (await receive())["type"] != "http.disconnect":
                pass
            mailbox.close()

        watcher = asyncio.create_task(watch())
        try:
            start = {"type": "http.response.start", "status": 200, "headers": HEADERS}
            await self._send(send, start)
            event: tuple[str, Any] | None = self.first
            while event is not None:
                body = {"type": "http.response.body", "body": sse(*event), "more_body": True}
                await self._send(send, body)
                if event[0] in FINAL_EVENTS:
                    await self._send(send, {"type": "http.response.body", "body": b""})
                    return
                event = await mailbox.get()
        except TimeoutError:
            # the reader stopped reading: drop it (the server closes the unfinished response)
            log.warning(
                "run %s: its event reader read nothing for %.0f s: dropped, the run stopped",
                self.run.id,
                self.stall_s,
            )
        finally:
            watcher.cancel()
            mailbox.close()
            self.ended()

    async def _send(self, send, message: dict[str, Any]) -> None:
        async with asyncio.timeout(self.stall_s):
            await send(message)
