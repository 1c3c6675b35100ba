"""``antroute reproduce``: rerun the paper's experiments into a report folder.
A thin layer over `antroute.experiments.reproduce.reproduce`."""

from __future__ import annotations

import argparse

from antroute.cli.common import EXIT_FEASIBLE, OutputError, add_debug_option

NAME = "reproduce"

#: Most seeds `antroute reproduce` runs per experiment (about 30 runs per seed in all).
MAX_REPRODUCE_SEEDS = 10_000


def add_parser(subparsers) -> argparse.ArgumentParser:
    rp = subparsers.add_parser(NAME, help="rerun the paper's experiments into a report")
    rp.add_argument("--out", default="reproduction", help="output folder (default reproduction)")
    rp.add_argument("--seeds", type=int, help="seeds per experiment (default 20, --quick 3)")
    rp.add_argument("--quick", action="store_true", help="few seeds and small budgets, for CI")
    rp.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a Dask distributed scheduler")
    rp.add_argument("--workers", type=int, help="local processes (default: every core)")
    add_debug_option(rp)
    return rp


def run(args: argparse.Namespace) -> int:
    from antroute.experiments import reproduce

    if args.seeds is not None and not 1 <= args.seeds <= MAX_REPRODUCE_SEEDS:
        raise OutputError(
            f"--seeds: must be a whole number from 1 to {MAX_REPRODUCE_SEEDS:,}, got {args.seeds}"
        )
    path = reproduce.reproduce(
        args.out,
        seeds=args.seeds,
        quick=args.quick,
        scheduler=args.scheduler,
        workers=args.workers,
    )
    print(f"report written to {path}")
    return EXIT_FEASIBLE
