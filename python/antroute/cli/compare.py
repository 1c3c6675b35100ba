"""``antroute compare``: run several planners on one scenario and print one table of them.
A thin layer over `antroute.experiments.compare`."""

from __future__ import annotations

import argparse
import sys

from antroute.cli.common import EXIT_FEASIBLE, EXIT_NO_ROUTE, OutputError, add_debug_option, write

NAME = "compare"


def add_parser(subparsers) -> argparse.ArgumentParser:
    from antroute.api import PLANNERS

    cp = subparsers.add_parser(NAME, help="run several planners on one scenario")
    cp.add_argument("scenario", help="a scenario TOML file or a preset name")
    cp.add_argument(
        "--planners",
        default=None,
        help=f"comma-separated planners (default all: {','.join(PLANNERS)}; in risk mode "
        "those that plan it: aco,optimal)",
    )
    cp.add_argument(
        "--seeds",
        type=int,
        default=10,
        help=f"seeds per stochastic planner (default 10, at most {1_000_000:,} runs in all)",
    )
    cp.add_argument(
        "--time-limit",
        dest="time_limit_s",
        type=float,
        metavar="S",
        help="the same wall-clock budget for every planner's run, s, as OMPL's benchmarks give "
        "(default: each planner's own, none but OMPL's 1 s)",
    )
    cp.add_argument("--json", metavar="PATH", help="write the comparison as JSON ('-' for stdout)")
    cp.add_argument("--plot", metavar="PATH", help="draw every planner's route to a PNG file")
    add_debug_option(cp)
    return cp


def run(args: argparse.Namespace) -> int:
    from antroute.experiments import compare as cmp
    from antroute.experiments.tables import console
    from antroute.viz.compare import plot_comparison

    if args.planners is None:
        from antroute.api import PLANNERS, load_scenario

        risk = load_scenario(args.scenario).to_dict().get("threat", {}).get("mode") == "risk"
        args.planners = "aco,optimal" if risk else ",".join(PLANNERS)
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    budget = {} if args.time_limit_s is None else {"time_limit_s": args.time_limit_s}
    parameters = {name: budget for name in planners}
    result = cmp.compare(args.scenario, planners, seeds=args.seeds, parameters=parameters)
    if args.json == "-":
        sys.stdout.writelines(result.json_chunks())
    elif args.json:
        write(args.json, "".join(result.json_chunks()))
    if args.plot:
        try:
            plot_comparison(result, args.plot)
        except OSError as e:
            raise OutputError(f"{args.plot}: cannot write the plot: {e.strerror or e}") from e
    out = console(file=sys.stderr if args.json == "-" else sys.stdout)
    print(result.heading(), file=out.file)
    out.print(cmp.format_table(result, width=out.width))
    return EXIT_FEASIBLE if result.any_feasible() else EXIT_NO_ROUTE
