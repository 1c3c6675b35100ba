"""What ``antroute serve`` refuses before any route sees a request: a ``Host`` it is not bound
to (DNS rebinding: 400), an ``Origin`` other than the page's own (403), a body over the size
limit (413) or slower than the request deadline (408) and a POST that is not JSON (415: a
browser sends JSON across sites only after a CORS preflight, which this server never
answers)."""

from __future__ import annotations

import asyncio
import ipaddress
import json
import socket
from collections.abc import Iterable
from urllib.parse import urlsplit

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


#: The port of each scheme when a URL names none.
DEFAULT_PORTS = {"http": 80, "https": 443}


def authority(value: str, scheme: str) -> tuple[str, int] | None:
    """The host name (lower case, IPv6 without brackets) and port of a URL authority, as a Host
    header carries it (RFC 9110 7.2: ``host[:port]``, no user information); the scheme's
    default port when it names none; None when it is not one."""
    if any(c in value for c in "@/?#\\ \t") or not value:
        return None
    try:
        parts = urlsplit(f"//{value}")
        port = parts.port
    except ValueError:  # a port that is not a number from 0 to 65535, an unclosed bracket
        return None
    host = parts.hostname
    if not host or (value.startswith("[") and not _ipv6(host)):
        return None
    return host, port if port is not None else DEFAULT_PORTS.get(scheme, 80)


def origin_of(value: str) -> tuple[str, str, int] | None:
    """The scheme, host and port of an ``Origin`` header (``scheme://host[:port]``)."""
    scheme, sep, rest = value.partition("://")
    scheme = scheme.lower()
    if not sep or scheme not in DEFAULT_PORTS:
        return None
    where = authority(rest, scheme)
    return None if where is None else (scheme, *where)


def _ipv6(host: str) -> bool:
    try:
        return ipaddress.ip_address(host).version == 6
    except ValueError:
        return False


class Guard:
    """ASGI middleware: the Host, Origin, size, content-type and body deadline rules above."""

    def __init__(
        self,
        app,
        allowed_hosts: set[str],
        max_body_bytes: int = MAX_BODY_BYTES,
        body_timeout_s: float = 30.0,
    ):
        self.app = app
        self.allowed = allowed_hosts
        self.max_body = max_body_bytes
        self.body_timeout_s = body_timeout_s

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        headers = {k.decode("latin-1").lower(): v.decode("latin-1") for k, v in scope["headers"]}
        scheme = _scheme(scope, headers)
        host = authority(headers.get("host", "").strip(), scheme)
        if host is None or host[0] not in self.allowed:
            shown = headers.get("host", "(none)")
            return await _refuse(
                send,
                400,
                f"Host header {shown!r}: this server answers only to "
                f"{', '.join(sorted(self.allowed))} (--allow-host adds names)",
            )
        origin = headers.get("origin")
        if origin is not None and origin != "null" and origin_of(origin.strip()) != (scheme, *host):
            # same origin only: the page's own scheme, host and port (RFC 6454)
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
        # the body is read up to the limit and within the deadline, then handed on
        body = bytearray()
        try:
            async with asyncio.timeout(self.body_timeout_s):
                while True:
                    message = await receive()
                    if message["type"] == "http.disconnect":
                        return
                    body += message.get("body", b"")
                    if len(body) > self.max_body:
                        return await _refuse(send, 413, self._too_large(None))
                    if not message.get("more_body", False):
                        break
        except TimeoutError:
            return await _refuse(
                send,
                408,
                f"request body: not received within {self.body_timeout_s:g} s (--request-timeout)",
                close=True,
            )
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


def _scheme(scope, headers: dict[str, str]) -> str:
    """The scheme the client used: the connection's, or a reverse proxy's on this machine
    (``X-Forwarded-Proto`` from a loopback peer, as uvicorn trusts by default)."""
    forwarded = headers.get("x-forwarded-proto", "").split(",")[0].strip().lower()
    client = (scope.get("client") or ("",))[0]
    try:
        local = ipaddress.ip_address(client).is_loopback
    except ValueError:
        local = False
    if forwarded in DEFAULT_PORTS and local:
        return forwarded
    return scope.get("scheme", "http")


async def _refuse(send, status: int, message: str, close: bool = False) -> None:
    body = json.dumps({"detail": {"message": message}}).encode()
    headers = [
        (b"content-type", b"application/json"),
        (b"content-length", str(len(body)).encode()),
    ]
    if close:  # what is left of the request is not read: the connection cannot be reused
        headers.append((b"connection", b"close"))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})
