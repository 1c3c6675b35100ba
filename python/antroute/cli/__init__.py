"""The ``antroute`` command: a thin layer over the Python API, one module per command.

Exit codes: 0 a feasible route was found; 1 the planner ran but found no feasible route; 2 bad
input (scenario, parameters or output path); 3 an internal error of the engine.
"""

from __future__ import annotations

import argparse
import sys

from antroute.cli import (
    bench,
    compare,
    export,
    fly,
    generate,
    movingai,
    plan,
    reproduce,
    scenarios,
    serve,
    sweep,
)
from antroute.cli.common import (
    EXIT_BAD_INPUT,
    EXIT_FEASIBLE,
    EXIT_INTERNAL,
    EXIT_NO_ROUTE,
    OutputError,
    in_flags,
)

__all__ = ["EXIT_BAD_INPUT", "EXIT_FEASIBLE", "EXIT_INTERNAL", "EXIT_NO_ROUTE", "main"]

#: The commands, in the order `antroute --help` lists them; each has NAME, add_parser and run.
COMMANDS = [
    scenarios,
    plan,
    fly,
    compare,
    sweep,
    reproduce,
    export,
    bench,
    generate,
    movingai,
    serve,
]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="antroute",
        description="Threat-avoiding UAV route planning on a turn-limited lattice.",
    )
    from antroute import __version__

    p.add_argument("--version", action="version", version=f"antroute {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        own = command.add_parser(sub)
        # the command's own parser, whose options name the parameters in its errors (`in_flags`)
        own.set_defaults(command_parser=own)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code."""
    args = _parser().parse_args(argv)
    from antroute._core import InternalError

    try:
        run = {command.NAME: command.run for command in COMMANDS}[args.command]
        return run(args)
    except (ValueError, OutputError) as e:
        if getattr(args, "debug", False):
            raise
        # an error about a parameter names the option that sets it
        print(f"antroute: error: {in_flags(e, args.command_parser)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except InternalError as e:
        if getattr(args, "debug", False):
            raise
        print(f"antroute: {e}", file=sys.stderr)
        return EXIT_INTERNAL
    except BrokenPipeError:  # the reader of stdout went away (`antroute plan ... | head`)
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # as a shell reports a command ended by SIGPIPE
    except OSError as e:  # an output folder or file that cannot be made or written
        if getattr(args, "debug", False):
            raise
        where = f"{e.filename}: " if e.filename else ""
        print(f"antroute: error: {where}{e.strerror or e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("antroute: interrupted", file=sys.stderr)
        return 130
