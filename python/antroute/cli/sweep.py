"""``antroute sweep``: run a parameter grid x seeds on scenarios into a SQLite database.
A thin layer over `antroute.experiments.sweep`; every combination is validated before any run
starts."""

from __future__ import annotations

import argparse

from antroute.cli.common import EXIT_FEASIBLE, OutputError, add_debug_option

NAME = "sweep"


def add_parser(subparsers) -> argparse.ArgumentParser:
    sw = subparsers.add_parser(NAME, help="run a parameter grid x seeds into a SQLite database")
    sw.add_argument("scenarios", nargs="+", help="scenario TOML files or preset names")
    sw.add_argument(
        "--grid",
        nargs="+",
        default=[],
        metavar="NAME=V1,V2",
        help="parameter values to combine, e.g. alpha=1,2,4 beta=0.25,0.5,1",
    )
    sw.add_argument("--set", nargs="+", default=[], metavar="NAME=V", help="fixed parameters")
    sw.add_argument("--planner", default="aco", help="planner (default aco)")
    sw.add_argument("--seeds", type=int, default=20, help="seeds per combination (default 20)")
    sw.add_argument(
        "--out",
        dest="db_path",
        metavar="OUT",
        default="sweep.sqlite",
        help="SQLite database (default sweep.sqlite)",
    )
    sw.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a Dask distributed scheduler")
    sw.add_argument("--workers", type=int, help="local processes (default: every core)")
    add_debug_option(sw)
    return sw


def run(args: argparse.Namespace) -> int:
    from antroute import api
    from antroute.experiments import sweep, sweep_summary
    from antroute.experiments.tables import console

    if args.seeds < 1:
        raise OutputError(f"--seeds: must be at least 1, got {args.seeds}")
    grid = sweep.parse_grid(args.grid)
    fixed = {k: v[0] for k, v in sweep.parse_grid(args.set, "set").items()}
    scenarios = [api.load_scenario(s) for s in args.scenarios]
    specs = sweep.grid_specs(scenarios, grid, args.seeds, args.planner, fixed)
    # validate every combination before any run starts
    for planner, params in specs.combinations():
        api.resolve_parameters(planner, **params)
    counts = sweep.run_all(specs, args.db_path, scheduler=args.scheduler, workers=args.workers)
    lines = sweep_summary.summary_of(args.db_path, specs)
    print(f"{args.db_path}: {counts['ran']} runs done, {counts['skipped']} already there")
    out = console()
    out.print(
        sweep_summary.summary_table(lines, scenarios, grid, fixed, args.planner, width=out.width)
    )
    return EXIT_FEASIBLE
