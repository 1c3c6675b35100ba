"""``antroute serve``: the live planning page and its JSON API on uvicorn (the ``serve`` extra).
Options map onto `antroute.serve.ServeConfig`; the server itself lives in `antroute.serve`."""

from __future__ import annotations

import argparse
import os
import sys

from antroute.cli.common import EXIT_FEASIBLE, OutputError, add_debug_option

NAME = "serve"


def add_parser(subparsers) -> argparse.ArgumentParser:
    from antroute import _core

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
        default=_core.MAX_MAP_CELLS,
        help=f"largest map planned, cells (default the core's {_core.MAX_MAP_CELLS:,})",
    )
    sp.add_argument(
        "--max-walks",
        type=int,
        default=_core.MAX_WALKS,
        help="most ant walks (ants x iterations) of a run "
        f"(default the core's {_core.MAX_WALKS:,})",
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
    add_debug_option(sp)
    return sp


def run(args: argparse.Namespace) -> int:
    try:
        import uvicorn

        from antroute.serve import ServeConfig, create_app
    except ImportError as e:
        raise OutputError(
            f"antroute serve needs FastAPI and uvicorn: pip install 'antroute[serve]' ({e})"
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
    )
    app = create_app(config)
    shown = f"[{args.host}]" if ":" in args.host else args.host
    print(f"antroute serve: http://{shown}:{args.port}/ (Ctrl-C stops)", file=sys.stderr)
    uvicorn.run(app, host=args.host, port=args.port, log_level="warning", lifespan="on")
    return EXIT_FEASIBLE
