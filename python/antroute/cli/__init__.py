"""The ``antroute`` command: a thin layer over the Python API, one module per command.

Exit codes: 0 a feasible route was found; 1 the planner ran but found no feasible route; 2 bad
input (scenario, parameters or output path: an error of :mod:`antroute.errors` other than
``InternalError``, or a file that cannot be written); 3 an internal error, of the engine or a bug
of the package (one line asking to report it; ``--debug`` prints the traceback).

The library's messages name parameters (``parameter `geo_origin`: ...``); the CLI names the option
that sets each one instead, as the user typed it (``--geo-origin: ...``), for every command
(:func:`antroute.cli.common.in_flags`, the option's ``dest`` being the parameter's name).
"""

from __future__ import annotations

import argparse
import sys
import traceback

from antroute.cli import (
    bench,
    compare,
    export,
    fly,
    generate,
    movingai,
    pareto,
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
    in_flags,
)
from antroute.errors import USER_ERRORS, InternalError

__all__ = ["EXIT_BAD_INPUT", "EXIT_FEASIBLE", "EXIT_INTERNAL", "EXIT_NO_ROUTE", "main"]

#: The commands, in the order `antroute --help` lists them; each has NAME, add_parser and run.
COMMANDS = [
    scenarios,
    plan,
    pareto,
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
    from antroute.version import __version__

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
    debug = getattr(args, "debug", False)
    try:
        run = {command.NAME: command.run for command in COMMANDS}[args.command]
        return run(args)
    except USER_ERRORS as e:
        if debug:
            raise
        # an error about a parameter names the option that sets it
        print(f"antroute: error: {in_flags(e, args.command_parser)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except InternalError as e:
        if debug:
            raise
        print(f"antroute: {e}", file=sys.stderr)
        return EXIT_INTERNAL
    except BrokenPipeError:  # the reader of stdout went away (`antroute plan ... | head`)
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141  # as a shell reports a command ended by SIGPIPE
    except OSError as e:  # an output folder or file that cannot be made or written
        if debug:
            raise
        where = f"{e.filename}: " if e.filename else ""
        print(f"antroute: error: {where}{e.strerror or e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("antroute: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # a bug: no error of antroute.errors says what the user should change
        if debug:
            traceback.print_exc()
        else:
            print(
                f"antroute: internal error: {type(e).__name__}: {e}; please report it "
                f"(`antroute {args.command} ... --debug` shows where)",
                file=sys.stderr,
            )
        return EXIT_INTERNAL
