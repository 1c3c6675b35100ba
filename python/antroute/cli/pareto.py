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
    p.add_argument("--planner", choices=("optimal", "aco"), default="optimal",
                   help="optimal: the exact front (default); aco: the colonies' front, with "
                        "its hypervolume against the exact front's")  # fmt: skip
    p.add_argument("--seed", type=int, default=0,
                   help="the colonies' seed (--planner aco; default 0)")  # fmt: skip
    p.add_argument("--json", metavar="PATH", help="write the front as JSON here")
    p.add_argument("--plot", metavar="PATH", help="write the figure (front and map) here")
    p.add_argument("--routes", type=int, default=5,
                   help="routes of the front drawn on the map (default 5)")  # fmt: skip
    add_debug_option(p)
    return p


def _row(i: int, p: dict, knee: int | None) -> str:
    mark = "  <- knee" if i == knee else ""
    # + 0.0: a detection of -0.0 (no radar) prints as 0
    return (f"  {i:>5}  {p['length_km']:10.3f}  {p['detection'] + 0.0:10.6f}  "
            f"{p['exposure'] + 0.0:9.4f}{mark}")  # fmt: skip


def _headline(report: dict) -> str:
    """The first line: which front, its size and what it took (for a colony's, its
    hypervolume against the exact front's, before and after the local improvement)."""
    n, ms = len(report["front"]), report["elapsed_ms"]
    if report["planner"] == "optimal":
        return (f"{report['scenario']}: {n} routes on the exact front "
                f"({report['labels']} labels, {ms:.0f} ms)")  # fmt: skip
    line = (f"{report['scenario']}: {n} routes on the colonies' front ({report['colonies']} "
            f"colonies, seed {report['seed']}, {ms:.0f} ms with the exact front)")  # fmt: skip
    exact, raw = report["exact_hypervolume"], report["unrefined_hypervolume"]
    if exact:
        line += f"; hypervolume {100 * report['hypervolume_ratio']:.2f} % of the exact front's"
        if raw is not None:
            line += f" ({100 * raw / exact:.2f} % before the local improvement)"
    return line


def run(args: argparse.Namespace) -> int:
    from antroute.api.front import pareto

    if args.routes < 0:
        raise OutputError(f"--routes: must be 0 or more, got {args.routes}")
    if args.seed < 0:
        raise OutputError(f"--seed: must be 0 or more, got {args.seed}")
    report = pareto(args.scenario, max_length_km=args.max_length_km, planner=args.planner,
                    seed=args.seed)  # fmt: skip
    front, knee = report["front"], report["knee"]
    print(_headline(report))
    if front:
        print("  index   length_km   detection   exposure")
        shown = sorted({0, len(front) - 1, *([knee] if knee is not None else [])})
        for i in shown:
            print(_row(i, front[i], knee))
    forbid = report["forbid_route"]
    if forbid is not None:
        print(f"  forbid mode (no radar area entered): {forbid['length_km']:.3f} km, "
              f"detection {forbid['detection'] + 0.0:.6f}")  # fmt: skip
    if args.json:
        write(args.json, json.dumps(report, indent=1) + "\n")
    if args.plot:
        from antroute.viz.front import plot_front

        plot_front(report, args.plot, routes=args.routes)
    return EXIT_FEASIBLE if front else EXIT_NO_ROUTE
