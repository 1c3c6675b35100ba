"""``antroute serve``: the live planning page and its JSON API on granian (the ``serve`` extra),
an HTTP server that bounds slow clients: a deadline for a request's head (which also closes an
idle keep-alive connection) and a limit of connections held at once; the body's deadline is the
application's (`antroute.serve.guard`). Options map onto `antroute.serve.ServeConfig`, which the
server's worker process reads back from the environment; the server itself lives in
`antroute.serve`."""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import socket
import sys

from antroute.cli.common import EXIT_FEASIBLE, OutputError, add_debug_option

NAME = "serve"


def add_parser(subparsers) -> argparse.ArgumentParser:
    from antroute.api import engine

    sp = subparsers.add_parser(NAME, help="serve the live planning page on this machine")
    sp.add_argument("--host", default="127.0.0.1", help="address to bind (default 127.0.0.1)")
    sp.add_argument("--port", type=int, default=8765, help="port (default 8765)")
    sp.add_argument(
        "--allow-host",
        action="append",
        default=[],
        metavar="NAME",
        help="also answer requests whose Host header names NAME (repeatable); the bound address "
        "and, on loopback, localhost are always allowed",
    )
    sp.add_argument(
        "--max-cells",
        type=int,
        default=engine.MAX_MAP_CELLS,
        help=f"largest map planned, cells (default the core's {engine.MAX_MAP_CELLS:,})",
    )
    sp.add_argument(
        "--max-walks",
        type=int,
        default=engine.MAX_WALKS,
        help="most ant walks (ants x iterations) of a run "
        f"(default the core's {engine.MAX_WALKS:,})",
    )
    sp.add_argument(
        "--max-runs",
        type=int,
        default=os.cpu_count() or 1,
        help="plans run at once (default the number of cores)",
    )
    sp.add_argument(
        "--max-queued",
        type=int,
        default=32,
        help="plans waiting for a free run; more are refused with 429 (default 32)",
    )
    sp.add_argument(
        "--time-limit",
        type=float,
        default=60.0,
        metavar="S",
        help="wall-clock limit of every run, seconds (default 60)",
    )
    sp.add_argument(
        "--request-timeout",
        type=float,
        default=30.0,
        metavar="S",
        help="a request's head and its body must each arrive within S seconds, and a keep-alive "
        "connection idle for S seconds is closed (default 30)",
    )
    sp.add_argument(
        "--max-connections",
        type=int,
        default=1024,
        metavar="N",
        help="most connections held at once; more wait to be accepted (default 1024)",
    )
    sp.add_argument(
        "--stall-timeout",
        type=float,
        default=30.0,
        metavar="S",
        help="an event stream whose reader takes nothing for S seconds is dropped and its run "
        "stopped (default 30)",
    )
    add_debug_option(sp)
    return sp


def run(args: argparse.Namespace) -> int:
    try:
        from granian import Granian
        from granian.constants import HTTPModes, Interfaces
        from granian.http import HTTP1Settings
        from granian.log import LogLevels

        from antroute.serve import ServeConfig
        from antroute.serve.app import CONFIG_VARIABLE
    except ImportError as e:
        raise OutputError(
            f"antroute serve needs FastAPI and granian: pip install 'antroute[serve]' ({e})"
        ) from None
    config = ServeConfig(
        host=args.host,
        port=args.port,
        max_cells=args.max_cells,
        max_walks=args.max_walks,
        max_runs=args.max_runs,
        max_queued=args.max_queued,
        time_limit_s=args.time_limit,
        allow_hosts=args.allow_host,
        request_timeout_s=args.request_timeout,
        stall_timeout_s=args.stall_timeout,
        max_connections=args.max_connections,
    )
    config.check()  # before the server starts: a bad option is one line, exit 2
    _check_free(args.host, args.port)
    # the worker process makes the application from these settings (`app.from_environment`)
    os.environ[CONFIG_VARIABLE] = json.dumps(dataclasses.asdict(config))
    server = Granian(
        "antroute.serve.app:from_environment",
        factory=True,
        address=args.host,
        port=args.port,
        interface=Interfaces.ASGI,
        workers=1,
        # HTTP/1.1 only: hyper's head deadline then holds from the connection's first byte
        http=HTTPModes.http1,
        http1_settings=HTTP1Settings(header_read_timeout=round(config.request_timeout_s * 1000)),
        backpressure=config.max_connections,
        websockets=False,
        log_level=LogLevels.warning,
        workers_kill_timeout=5,  # a stream still open at Ctrl-C does not hold the exit longer
    )
    shown = f"[{args.host}]" if ":" in args.host else args.host
    print(f"antroute serve: http://{shown}:{args.port}/ (Ctrl-C stops)", file=sys.stderr)
    server.serve()
    return EXIT_FEASIBLE


def _check_free(host: str, port: int) -> None:
    """Refuse a port another server listens on (OutputError). The server's own sockets share
    their port between its workers (SO_REUSEPORT), so that a second server would otherwise
    start beside the first and take half of its connections; a plain bind finds it taken."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except OSError as e:
        raise OutputError(f"--host: {host!r}: not an address of this machine ({e})") from None
    family, kind, proto, _, address = infos[0]
    with socket.socket(family, kind, proto) as probe:
        try:
            probe.bind(address)
        except OSError as e:
            raise OutputError(f"--port: {port} on {host}: {e.strerror or e}") from None
