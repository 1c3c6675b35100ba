"""``antroute export``: export a result file of `antroute plan --json` (the route, or a fleet's
routes) or of `antroute fly --json` (the flown mission) for ground-control software.
Reads the file defensively (size, encoding, shape); `antroute.io.export` re-checks the route."""

from __future__ import annotations

import argparse
import json

from antroute.cli.common import (
    EXIT_FEASIBLE,
    OutputError,
    add_debug_option,
    add_export_options,
    export_route,
)

NAME = "export"

#: Largest result file `export` reads.
MAX_RESULT_BYTES = 64 * 2**20


def add_parser(subparsers) -> argparse.ArgumentParser:
    ep = subparsers.add_parser(NAME, help="export a planned route for ground-control software")
    ep.add_argument(
        "result", help="a result file written by `antroute plan --json` or `antroute fly --json`"
    )
    ep.add_argument("--format", required=True, choices=["qgc-plan", "wpl", "kml", "geojson", "csv"])
    ep.add_argument(
        "--out",
        required=True,
        metavar="PATH",
        help="the file to write (a fleet's qgc-plan and wpl: the folder of a file per member)",
    )
    ep.add_argument(
        "--geo-origin",
        metavar="LAT,LON",
        type=geo_origin,
        help="place a scenario without map.geo_origin on the earth for this export: the WGS-84 "
        "latitude and longitude of cell (0, 0), e.g. 47.0,8.0",
    )
    add_export_options(ep)
    add_debug_option(ep)
    return ep


def geo_origin(text: str) -> tuple[float, float]:
    """``--geo-origin LAT,LON`` as two numbers (their ranges are the scenario key's)."""
    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        lat, lon = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected LAT,LON in degrees, e.g. 47.0,8.0, got {text!r}"
        ) from None
    return lat, lon


def run(args: argparse.Namespace) -> int:
    from antroute.api import inputs

    name = args.result
    try:
        result = json.loads(inputs.read_text(name, "a result file", MAX_RESULT_BYTES))
    except inputs.FileRefused as e:
        raise OutputError(str(e)) from None
    except OSError as e:
        raise OutputError(f"{name}: cannot read the result: {e.strerror or e}") from e
    except json.JSONDecodeError as e:
        raise OutputError(f"{name}:{e.lineno}: not a result JSON file: {e.msg}") from e
    except UnicodeDecodeError as e:
        raise OutputError(f"{name}: not a result JSON file: not UTF-8 text ({e.reason})") from e
    except RecursionError:
        raise OutputError(f"{name}: not a result JSON file: nested too deeply") from None
    from antroute.io.fleet_export import is_fleet

    if not isinstance(result, dict) or not (is_fleet(result) or "scenario_definition" in result):
        raise OutputError(
            f"{name}: not a result of `antroute plan --json` or `antroute fly --json`"
        )
    export_route(result, args.format, args.out, args, source=name, geo_origin=args.geo_origin)
    return EXIT_FEASIBLE
