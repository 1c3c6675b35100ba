"""``antroute pareto``: the exact front of (length, detection) routes of a scenario, its knee,
and where the paper's forbid-mode route lies beside it. A thin layer over
:func:`antroute.pareto`; ``--json`` writes the report, ``--plot`` its figure."""

from __future__ import annotations

import argparse
import json

from antroute.cli.common import (
    EXIT_FEASIBLE,
    EXIT_NO_ROUTE,
    OutputError,
    add_debug_option,
    write,
)

NAME = "pareto"


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        NAME, help="the exact front of route length against detection probability"
    )
    p.add_argument("scenario", help="scenario file or preset name")
    p.add_argument("--max-length-km", dest="max_length_km", type=float, default=None,
                   help="seek routes at most this long (default: any length)")  # fmt: skip
    p.add_argument("--json", metavar="PATH", help="write the front as JSON here")
    p.add_argument("--plot", metavar="PATH", help="write the figure (front and map) here")
    p.add_argument("--routes", type=int, default=5,
                   help="routes of the front drawn on the map (default 5)")  # fmt: skip
    add_debug_option(p)
    return p


def _row(i: int, p: dict, knee: int | None) -> str:
    mark = "  <- knee" if i == knee else ""
    return f"  {i:>5}  {p['length_km']:10.3f}  {p['detection']:10.6f}  {p['exposure']:9.4f}{mark}"


def run(args: argparse.Namespace) -> int:
    from antroute.api.front import pareto

    if args.routes < 0:
        raise OutputError(f"--routes: must be 0 or more, got {args.routes}")
    report = pareto(args.scenario, max_length_km=args.max_length_km)
    front, knee = report["front"], report["knee"]
    print(f"{report['scenario']}: {len(front)} routes on the exact front "
          f"({report['labels']} labels, {report['elapsed_ms']:.0f} ms)")  # fmt: skip
    if front:
        print("  index   length_km   detection   exposure")
        shown = sorted({0, len(front) - 1, *([knee] if knee is not None else [])})
        for i in shown:
            print(_row(i, front[i], knee))
    forbid = report["forbid_route"]
    if forbid is not None:
        print(f"  forbid mode (no radar area entered): {forbid['length_km']:.3f} km, "
              f"detection {forbid['detection']:.6f}")  # fmt: skip
    if args.json:
        write(args.json, json.dumps(report, indent=1) + "\n")
    if args.plot:
        from antroute.viz.front import plot_front

        plot_front(report, args.plot, routes=args.routes)
    return EXIT_FEASIBLE if front else EXIT_NO_ROUTE
