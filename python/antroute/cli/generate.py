"""``antroute generate``: write a random scenario that is proven to have a feasible route.
A thin layer over `antroute.api.generate_scenario`."""

from __future__ import annotations

import argparse
import sys

from antroute.cli.common import EXIT_FEASIBLE, OutputError, add_debug_option, write

NAME = "generate"


def add_parser(subparsers) -> argparse.ArgumentParser:
    gp = subparsers.add_parser(NAME, help="write a random scenario with a feasible route")
    gp.add_argument("--size", type=int, default=32, help="cells per side (default 32)")
    gp.add_argument(
        "--threats", default="4..8", help="number of radars, N or MIN..MAX (default 4..8)"
    )
    gp.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    gp.add_argument(
        "--terrain",
        action="store_true",
        help="a terrain scenario: eq. 9 peaks, a low-flying UAV, a feasible 3D route (size <= 256)",
    )
    gp.add_argument("--out", metavar="PATH", help="write the TOML here (default stdout)")
    gp.add_argument("--quiet", action="store_true", help="print nothing but errors")
    add_debug_option(gp)
    return gp


def _parse_threats(text: str) -> tuple[int, int]:
    try:
        lo, _, hi = text.partition("..")
        return (int(lo), int(hi or lo))
    except ValueError:
        raise OutputError(f"--threats: expected N or MIN..MAX, got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    from antroute import api

    threats = _parse_threats(args.threats)
    if args.size >= 512 and not args.quiet and sys.stderr.isatty():
        from rich.console import Console

        with Console(stderr=True).status(
            f"generating a {args.size} x {args.size} scenario and proving that it has a route"
        ):
            scenario = api.generate_scenario(args.size, threats, args.seed, args.terrain)
    else:
        scenario = api.generate_scenario(args.size, threats, args.seed, args.terrain)

    if args.out:
        write(args.out, scenario.to_toml())
    else:
        sys.stdout.write(scenario.to_toml())
    return EXIT_FEASIBLE
