"""``antroute bench``: measure planners, map sizes and the growth of the colony's cost.
A thin layer over `antroute.experiments.bench`; --out also writes the tables as Markdown with
a header."""

from __future__ import annotations

import argparse

from antroute.cli.common import EXIT_FEASIBLE, add_debug_option, write

NAME = "bench"


def add_parser(subparsers) -> argparse.ArgumentParser:
    bp = subparsers.add_parser(NAME, help="measure planners, map sizes and growth of cost")
    bp.add_argument("--quick", action="store_true", help="small maps and few repeats")
    bp.add_argument("--out", metavar="PATH", help="also write the tables as Markdown here")
    add_debug_option(bp)
    return bp


def run(args: argparse.Namespace) -> int:
    from antroute.experiments import bench

    result = bench.run(quick=args.quick)
    text = bench.format_markdown(result)
    print(text)
    if args.out:
        header = (
            "# Benchmarks\n\nMeasured with `antroute bench"
            + (" --quick" if args.quick else "")
            + f"` on: {bench.machine()}. Rerun with `antroute bench --out docs/benchmarks.md`; "
            "the criterion benchmarks (`make bench`) time the engine's hot paths and check their "
            "answers. Each row runs in a fresh process (peak RSS includes Python and numpy, about "
            "32 MiB); times are the engine's own (`elapsed_ms`), the fastest of the repeats, "
            "which plan one scenario object, so that all but the first reuse the set-up its world "
            "keeps (the 1024 x 1024 rows run once, cold). "
            "The colony's hot loop and thread scaling are analysed in "
            "[performance.md](performance.md).\n\n"
        )
        write(args.out, header + text)
    return EXIT_FEASIBLE
