"""``antroute movingai``: run every problem of a MovingAI `.scen` file on its `.map` and compare
our lengths with the file's optimal ones. A thin layer over `antroute.io.movingai.run`.

Exit code 0 when every problem's length matches its optimal one (to 1e-4), 1 when some do not
(or have no route), 2 for a bad file."""

from __future__ import annotations

import argparse
import json

from antroute.cli.common import EXIT_FEASIBLE, EXIT_NO_ROUTE, add_debug_option, write

NAME = "movingai"


def add_parser(subparsers) -> argparse.ArgumentParser:
    from antroute.io.movingai import PLANNERS

    p = subparsers.add_parser(
        NAME, help="run a MovingAI benchmark (.map and .scen) against its optimal lengths"
    )
    p.add_argument("map", metavar="MAP.map", help="the MovingAI map")
    p.add_argument("scen", metavar="SCEN.scen", help="its scenario file of problems")
    p.add_argument("--planner", choices=PLANNERS, default="astar", help="default astar")
    p.add_argument("--seed", type=int, default=0, help="seed of the colony (default 0)")
    p.add_argument("--json", metavar="FILE", help="write every problem's figures here")
    add_debug_option(p)
    return p


def run(args: argparse.Namespace) -> int:
    from antroute.io.movingai import TOLERANCE, run

    report = run(args.map, args.scen, args.planner, seed=args.seed)
    problems = report["problems"]
    print(f"{'#':>5} {'start':>12} {'goal':>12} {'optimal':>12} {'length':>12} {'ms':>9}")
    for n, p in enumerate(problems, start=1):
        length = p["length"]
        shown = "no route" if length is None else f"{length:.4f}"
        bad = length is None or abs(length - p["optimal"]) > TOLERANCE
        print(
            f"{n:>5} {tuple(p['start'])!s:>12} {tuple(p['goal'])!s:>12} "
            f"{p['optimal']:>12.4f} {shown:>12} {p['time_ms']:>9.1f}"
            + ("  MISMATCH" if bad else "")
        )
    found = [p for p in problems if p["length"] is not None]
    total_ms = sum(p["time_ms"] for p in problems)
    print(
        f"{len(problems)} problems, {report['mismatches']} mismatches ({args.planner}); "
        f"length {sum(p['length'] for p in found):.4f} against optimal "
        f"{sum(p['optimal'] for p in found):.4f} over the {len(found)} with a route; "
        f"{total_ms:.0f} ms in all, {total_ms / len(problems):.1f} ms per problem"
    )
    if args.json:
        write(args.json, json.dumps(report, indent=1) + "\n")
    return EXIT_FEASIBLE if report["mismatches"] == 0 else EXIT_NO_ROUTE
