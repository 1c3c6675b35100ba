"""``antroute scenarios``: list the built-in scenarios, or print one preset's TOML.
A thin layer over `antroute.api.list_presets` and `antroute.api.preset_toml`."""

from __future__ import annotations

import argparse
import sys

from antroute.cli.common import EXIT_FEASIBLE

NAME = "scenarios"


def add_parser(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(NAME, help="list the built-in scenarios")
    p.add_argument("--show", metavar="NAME", help="print a preset's TOML")
    return p


def run(args: argparse.Namespace) -> int:
    from antroute import api

    if args.show:
        sys.stdout.write(api.preset_toml(args.show))
        return EXIT_FEASIBLE
    presets = api.list_presets()
    width = max(len(name) for name, _ in presets)
    for name, description in presets:
        print(f"{name:<{width}}  {description}")
    return EXIT_FEASIBLE
