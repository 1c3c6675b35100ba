"""What ``antroute serve`` refuses before any route sees a request: a ``Host`` it is not bound
to (DNS rebinding: 400), a cross-site ``Origin`` (403), a body over the size limit (413) and a
POST that is not JSON (415: a browser sends JSON across sites only after a CORS preflight, which
this server never answers)."""

from __future__ import annotations

import json
import socket
from collections.abc import Iterable

#: Largest request body, bytes.
MAX_BODY_BYTES = 1 << 20

LOOPBACK_NAMES = ("127.0.0.1", "localhost", "::1")


def host_names(bound: str, extra: Iterable[str] = ()) -> set[str]:
    """The names a ``Host`` header may carry for a server bound to ``bound``: that address, the
    loopback names when it is loopback, and the machine's names and addresses when it is every
    interface (``0.0.0.0`` or ``::``); plus ``extra`` (``--allow-host``)."""
    names = {bound.lower().strip("[]"), *(n.lower() for n in extra)}
    if bound in ("0.0.0.0", "::", ""):
        names.update(LOOPBACK_NAMES)
        try:
            hostname = socket.gethostname()
            names.update({hostname.lower(), socket.getfqdn().lower()})
            names.update(a[4][0] for a in socket.getaddrinfo(hostname, None))
        except OSError:
            pass
    elif bound in LOOPBACK_NAMES or bound.startswith("127."):
        names.update(LOOPBACK_NAMES)
    return names


def _host_of(value: str) -> str:
    """The name of a Host header or an Origin, without port and brackets."""
    value = value.strip().lower()
    if "://" in value:
        value = value.split("://", 1)[1]
    value = value.split("/", 1)[0]
    if value.startswith("["):
        return value[1:].split("]", 1)[0]
    return value.rsplit(":", 1)[0] if value.count(":") == 1 else value


class Guard:
    """ASGI middleware: the Host, Origin, size and content-type rules above."""

    def __init__(self, app, allowed_hosts: set[str], max_body_bytes: int = MAX_BODY_BYTES):
        self.app = app
        self.allowed = allowed_hosts
        self.max_body = max_body_bytes

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        host = _host_of(headers.get("host", ""))
        if host not in self.allowed:
            shown = headers.get("host", "(none)")
            return await _refuse(
                send,
                400,
                f"Host header {shown!r}: this server answers only to "
                f"{', '.join(sorted(self.allowed))} (--allow-host adds names)",
            )
        origin = headers.get("origin")
        if origin is not None and origin != "null" and _host_of(origin) not in self.allowed:
            return await _refuse(send, 403, f"Origin {origin!r}: cross-site requests are refused")
        if scope["method"] in ("POST", "PUT", "PATCH"):
            kind = headers.get("content-type", "").split(";")[0].strip().lower()
            if kind != "application/json":
                return await _refuse(
                    send, 415, f"Content-Type {kind or '(none)'!r}: send application/json"
                )
        declared = headers.get("content-length")
        if declared is not None and declared.isdigit() and int(declared) > self.max_body:
            return await _refuse(send, 413, self._too_large(int(declared)))
        if scope["method"] not in ("POST", "PUT", "PATCH"):
            return await self.app(scope, receive, send)
        # a body without a length (chunked) is read up to the limit, then handed on
        body = bytearray()
        while True:
            message = await receive()
            if message["type"] == "http.disconnect":
                return
            body += message.get("body", b"")
            if len(body) > self.max_body:
                return await _refuse(send, 413, self._too_large(None))
            if not message.get("more_body", False):
                break
        sent = False

        async def replay():
            nonlocal sent
            if not sent:
                sent = True
                return {"type": "http.request", "body": bytes(body), "more_body": False}
            return await receive()

        return await self.app(scope, replay, send)

    def _too_large(self, size: int | None) -> str:
        shown = f"of {size:,} bytes" if size is not None else f"over {self.max_body:,} bytes"
        return f"request body {shown}: at most {self.max_body:,} bytes are accepted"


async def _refuse(send, status: int, message: str) -> None:
    body = json.dumps({"detail": {"message": message}}).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})
