"""What the commands of the ``antroute`` CLI share: the exit codes, the error for bad output
paths and options, writing a file, the progress bar and the route export options."""

from __future__ import annotations

import argparse
import re
import sys
from typing import Any

from antroute.errors import LimitError, ParameterError, ScenarioError

EXIT_FEASIBLE, EXIT_NO_ROUTE, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3


class OutputError(ParameterError):
    """An output path or an option the CLI itself refuses; reported as bad input (exit code 2)."""


#: How a message about a parameter names it: ``parameter `NAME``` (anywhere in it, as in
#: ``result.json: parameter `path` 'trajectory': ...``), or a LimitError on a parameter, which
#: has no file, that begins ``NAME: ``.
_QUOTED = re.compile(r"\bparameter `(?P<name>[A-Za-z0-9_.]+)`")
_BARE = re.compile(r"^(?P<name>[A-Za-z0-9_.]+): ")


def in_flags(error: Exception, parser: argparse.ArgumentParser) -> str:
    """The message of `error` in the CLI's terms: each ``parameter `NAME``` that one of
    `parser`'s options sets (the option's ``dest`` is the parameter's name) becomes that option,
    as the user typed it (``--time-limit: must be ...`` for ``parameter `time_limit_s`: must
    be ...``); a LimitError without a file that begins ``NAME: `` names the option too; any other
    message is as it is. The one place the CLI turns parameter names into flags, for every
    command and parameter: the library's messages name parameters, never options."""
    text = str(error)
    if not isinstance(error, ParameterError | LimitError | ScenarioError):
        return text
    # the long form of each option (`--refine`, not `--no-refine`; `--help`, not `-h`)
    flags = {
        action.dest: min(action.option_strings, key=lambda o: (not o.startswith("--"), len(o)))
        for action in parser._actions
        if action.option_strings
    }
    text = _QUOTED.sub(lambda m: flags.get(m["name"], m[0]), text)
    if isinstance(error, LimitError) and not getattr(error, "path", None):
        bare = _BARE.match(text)
        if bare is not None and bare["name"] in flags:
            text = f"{flags[bare['name']]}: {text[bare.end() :]}"
    return text


def write(path: str, text: str) -> None:
    """`text` as the whole of the file `path`, or the old file left as it was (atomic)."""
    from antroute.io import atomic

    try:
        atomic.write_text(path, text)
    except OSError as e:
        raise OutputError(f"{path}: cannot write the result: {e.strerror or e}") from e


def add_debug_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--debug", action="store_true", help="show the full error chain")


def progress_bar(total_hint: int):
    from antroute.experiments.progress import progress_bar

    progress, task = progress_bar("planning", total_hint, "iterations", "best -")

    def update(iteration: int, total: int, best: float | None) -> None:
        shown = "best -" if best is None else f"best {best:.2f} cells"
        progress.update(task, completed=iteration, total=total, extra=shown)

    return progress, update


def add_export_options(p: argparse.ArgumentParser) -> None:
    from antroute.io.export import DEFAULT_MAX_DEVIATION_M

    p.add_argument(
        "--path",
        choices=["lattice", "trajectory"],
        help="export the lattice route or the flyable trajectory (default: the trajectory when "
        "the result has one that is clear, on a 2D route; else the lattice route)",
    )
    p.add_argument(
        "--max-deviation-m",
        type=float,
        default=DEFAULT_MAX_DEVIATION_M,
        metavar="M",
        help="trajectory waypoints lie at most this far outside its arcs, so legs flown straight "
        f"between them stay within it (default {DEFAULT_MAX_DEVIATION_M:g} m)",
    )
    p.add_argument(
        "--every-point",
        action="store_true",
        help="export every lattice point (or every sampled trajectory point), not only turns",
    )
    p.add_argument(
        "--allow-infeasible",
        action="store_true",
        help="export a route the checker refuses, marked as infeasible in the mission",
    )
    p.add_argument(
        "--no-takeoff",
        dest="takeoff",
        action="store_false",
        help="qgc-plan and wpl: no take-off item before the first waypoint",
    )
    p.add_argument(
        "--mission-end",
        choices=["land", "rtl", "loiter", "none"],
        default="land",
        help="qgc-plan and wpl: after the target, land there (default), return to launch, loiter "
        "over it on the tightest circle, or nothing",
    )


def export_route(
    result: Any, fmt: str, path: str, args: argparse.Namespace, source=None, geo_origin=None
) -> None:
    """Export a result (or a result file's dict) as the options of `add_export_options` say;
    ``geo_origin`` places a scenario without ``map.geo_origin`` (``export --geo-origin``). A
    fleet's result is exported by `antroute.io.fleet_export` (a file per member in the folder
    ``path`` for the mission formats)."""
    from antroute.io import export, fleet_export

    fleet = fleet_export.is_fleet(result)
    write = fleet_export.export_fleet if fleet else export.export
    try:
        written = write(
            result,
            fmt,
            path,
            args.every_point,
            path=args.path,
            max_deviation_m=args.max_deviation_m,
            allow_infeasible=args.allow_infeasible,
            source=source,
            geo_origin=geo_origin,
            takeoff=args.takeoff,
            mission_end=args.mission_end,
        )
    except OSError as e:
        raise OutputError(f"{path}: cannot write the export: {e.strerror or e}") from e
    missions = written.items() if fleet else [(None, written)]
    for name, mission in missions:
        if not mission.feasible:
            whose = f"{path}: {name}" if name else path
            print(f"antroute: warning: {whose}: {mission.note}", file=sys.stderr)


def export_targets(items: list[str]) -> list[tuple[str, str]]:
    """The (format, path) of every --export, checked before anything is planned."""
    from antroute.io.export import FORMATS

    out = []
    for item in items:
        fmt, sep, path = item.partition(":")
        if not sep or not path:
            raise OutputError(f"--export: expected FORMAT:PATH, got {item!r}")
        if fmt not in FORMATS:
            raise OutputError(
                f"--export: unknown format `{fmt}` in {item!r}; choose one of {', '.join(FORMATS)}"
            )
        out.append((fmt, path))
    return out


def add_export_option(p: argparse.ArgumentParser, what: str) -> None:
    """`--export FORMAT:PATH` (repeatable) and the export options, as `plan` and `fly` take them."""
    p.add_argument(
        "--export",
        action="append",
        default=[],
        metavar="FORMAT:PATH",
        help=f"also export {what} (qgc-plan, wpl, kml, geojson, csv); repeatable",
    )
    add_export_options(p)
