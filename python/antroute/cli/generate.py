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
        "--threats", default=None, help="number of radars, N or MIN..MAX (default 4..8)"
    )
    gp.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    gp.add_argument(
        "--terrain",
        action="store_true",
        help="a terrain scenario: eq. 9 peaks, a low-flying UAV, a feasible 3D route (size <= 256)",
    )
    gp.add_argument(
        "--raster",
        metavar="KIND",
        help="a random obstacle map instead of radars: rooms, maze or blocks; its MovingAI .map "
        "and .map.scen (benchmark problems) are written beside --out (needed), the start and "
        "target connected",
    )
    gp.add_argument(
        "--members",
        type=int,
        default=0,
        metavar="N",
        help="a fleet of N UAVs (1 to 64): starts near the start, targets near the target, "
        "each with a route of its own, one cell apart in flight",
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

    if args.raster is not None:
        return _run_raster(args)
    threats = _parse_threats(args.threats or "4..8")
    if args.size >= 512 and not args.quiet and sys.stderr.isatty():
        from rich.console import Console

        with Console(stderr=True).status(
            f"generating a {args.size} x {args.size} scenario and proving that it has a route"
        ):
            scenario = api.generate_scenario(
                args.size, threats, args.seed, args.terrain, members=args.members
            )
    else:
        scenario = api.generate_scenario(
            args.size, threats, args.seed, args.terrain, members=args.members
        )

    if args.out:
        write(args.out, scenario.to_toml())
    else:
        sys.stdout.write(scenario.to_toml())
    if not args.quiet:
        print(_said(args.out or "<stdout>", scenario), file=sys.stderr)
    return EXIT_FEASIBLE


def _said(where: str, scenario) -> str:
    """The one line `generate` prints about what it wrote (to stderr, beside the TOML)."""

    d = scenario.to_dict()
    return f"{where}: {d['description']}, start {d['start']}, target {d['target']}"


def _run_raster(args: argparse.Namespace) -> int:
    """`--raster KIND`: the scenario at --out, its raster as a MovingAI .map of the same stem."""
    import os

    from antroute import api
    from antroute.api import obstacles
    from antroute.io import movingai

    if args.terrain:
        raise OutputError("--raster: a raster map has no terrain; drop --terrain")
    if args.members:
        raise OutputError("--raster: a raster map plans one UAV; drop --members")
    if args.threats is not None:
        raise OutputError("--raster: a raster map has no radars; drop --threats")
    if not args.out:
        raise OutputError("--raster: needs --out PATH (the raster is written beside it)")
    stem = os.path.splitext(os.path.basename(args.out))[0]
    raster = f"{stem}.map"
    scenario = api.generate_scenario(
        args.size, seed=args.seed, raster=args.raster, raster_file=raster
    )
    definition = scenario.to_dict()
    folder = os.path.dirname(os.path.abspath(args.out))
    cells = obstacles.cells_of(definition)
    write(os.path.join(folder, raster), obstacles.movingai_text(cells))
    # the benchmark's problems beside the map, in MovingAI's format (y downward: the file's rows)
    scen = os.path.join(folder, f"{raster}.scen")
    write(scen, movingai.scen_text(raster, cells[::-1], seed=args.seed))
    write(args.out, scenario.to_toml())
    if not args.quiet:
        print(
            f"{args.out}: {definition['description']}, start {definition['start']}, target "
            f"{definition['target']}; raster {os.path.join(folder, raster)}, its benchmark "
            f"problems {scen}",
            file=sys.stderr,
        )
    return EXIT_FEASIBLE
