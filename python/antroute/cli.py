"""The ``antroute`` command: a thin layer over the Python API.

Exit codes: 0 a feasible route was found; 1 the planner ran but found no feasible route; 2 bad
input (scenario, parameters or output path); 3 an internal error of the engine.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

EXIT_FEASIBLE, EXIT_NO_ROUTE, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3

#: Most seeds `antroute reproduce` runs per experiment (about 30 runs per seed in all).
MAX_REPRODUCE_SEEDS = 10_000

# CLI option -> planner parameter; options left out take the core's defaults, which the help shows.
PARAMETER_OPTIONS: list[tuple[str, str, type, str]] = [
    ("--ants", "ants", int, "ants per iteration"),
    ("--iterations", "iterations", int, "iterations"),
    ("--alpha", "alpha", float, "pheromone sensitivity factor"),
    ("--beta", "beta", float, "visibility sensitivity factor"),
    ("--gamma", "gamma", float, "threat factor"),
    ("--rho", "rho", float, "pheromone volatilisation coefficient in (0, 1]"),
    ("--q", "q", float, "pheromone per unit of route length, eq. 7"),
    ("--max-steps", "max_steps", int, "moves an ant may make (default 4 x (columns + rows))"),
    ("--time-limit", "time_limit_s", float, "stop after this many seconds, set-up included"),
    ("--threads", "threads", int, "threads the ants walk on; 0 lets the engine decide"),
]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="antroute",
        description="Threat-avoiding UAV route planning on a turn-limited lattice.",
    )
    from antroute import __version__

    p.add_argument("--version", action="version", version=f"antroute {__version__}")
    sub = p.add_subparsers(dest="command", required=True)

    sc = sub.add_parser("scenarios", help="list the built-in scenarios")
    sc.add_argument("--show", metavar="NAME", help="print a preset's TOML")

    pl = sub.add_parser("plan", help="plan a route")
    pl.add_argument("scenario", help="a scenario TOML file or a preset name")
    pl.add_argument("--planner", default="aco", help="planner (default aco)")
    pl.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    from antroute import _core
    from antroute.api import resolve_parameters

    defaults = resolve_parameters("aco")
    paper = resolve_parameters("aco", variant="paper")

    def shown(name: str) -> str:
        if defaults[name] == paper[name]:
            return f"default {defaults[name]}"
        return f"default {defaults[name]}, with --variant paper {paper[name]}"

    for flag, name, kind, text in PARAMETER_OPTIONS:
        suffix = "" if defaults[name] is None else f" ({shown(name)})"
        pl.add_argument(flag, type=kind, help=text + suffix)
    pl.add_argument(
        "--variant",
        choices=_core.VARIANTS,
        help="the paper's algorithm as published, or MAX-MIN with local improvement "
        f"(default {defaults['variant']})",
    )
    pl.add_argument(
        "--pheromone",
        choices=_core.PHEROMONES,
        help=f"pheromone on cells (the paper) or on moves ({shown('pheromone')})",
    )
    pl.add_argument(
        "--refine",
        action=argparse.BooleanOptionalAction,
        help=f"improve the colony's route by an exact search around it ({shown('refine')})",
    )
    pl.add_argument(
        "--heuristic",
        choices=_core.HEURISTICS,
        help=f"visibility heuristic (default {defaults['heuristic']})",
    )
    pl.add_argument(
        "--radar",
        choices=_core.RADAR_MODES,
        help="forbid moves into radar areas, or only weigh them by the threat factor "
        f"(default {defaults['radar']})",
    )
    pl.add_argument(
        "--certify",
        action="store_true",
        help="also solve the exact lattice optimum and report the gap to it",
    )
    pl.add_argument(
        "--trajectory",
        action="store_true",
        help="add the flyable trajectory (arcs of at least R_min) and the continuous bound",
    )
    pl.add_argument("--json", metavar="PATH", help="write the result as JSON ('-' for stdout)")
    pl.add_argument("--plot", metavar="PATH", help="draw the route to a PNG file")
    pl.add_argument(
        "--export",
        action="append",
        default=[],
        metavar="FORMAT:PATH",
        help="also export the route (qgc-plan, wpl, kml, geojson, csv); repeatable",
    )
    _add_export_options(pl)
    pl.add_argument("--quiet", action="store_true", help="print nothing but errors")
    pl.add_argument("--debug", action="store_true", help="show the full error chain")

    from antroute.api import PLANNERS

    cp = sub.add_parser("compare", help="run several planners on one scenario")
    cp.add_argument("scenario", help="a scenario TOML file or a preset name")
    cp.add_argument(
        "--planners",
        default=",".join(PLANNERS),
        help=f"comma-separated planners (default all: {','.join(PLANNERS)})",
    )
    cp.add_argument(
        "--seeds",
        type=int,
        default=10,
        help=f"seeds per stochastic planner (default 10, at most {1_000_000:,} runs in all)",
    )
    cp.add_argument("--json", metavar="PATH", help="write the comparison as JSON ('-' for stdout)")
    cp.add_argument("--plot", metavar="PATH", help="draw every planner's route to a PNG file")
    cp.add_argument("--debug", action="store_true", help="show the full error chain")

    sw = sub.add_parser("sweep", help="run a parameter grid x seeds into a SQLite database")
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
    sw.add_argument("--out", default="sweep.sqlite", help="SQLite database (default sweep.sqlite)")
    sw.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a Dask distributed scheduler")
    sw.add_argument("--workers", type=int, help="local processes (default: every core)")
    sw.add_argument("--debug", action="store_true", help="show the full error chain")

    rp = sub.add_parser("reproduce", help="rerun the paper's experiments into a report")
    rp.add_argument("--out", default="reproduction", help="output folder (default reproduction)")
    rp.add_argument("--seeds", type=int, help="seeds per experiment (default 20, --quick 3)")
    rp.add_argument("--quick", action="store_true", help="few seeds and small budgets, for CI")
    rp.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="a Dask distributed scheduler")
    rp.add_argument("--workers", type=int, help="local processes (default: every core)")
    rp.add_argument("--debug", action="store_true", help="show the full error chain")

    ep = sub.add_parser("export", help="export a planned route for ground-control software")
    ep.add_argument("result", help="a result file written by `antroute plan --json`")
    ep.add_argument("--format", required=True, choices=["qgc-plan", "wpl", "kml", "geojson", "csv"])
    ep.add_argument("--out", required=True, metavar="PATH", help="the file to write")
    _add_export_options(ep)
    ep.add_argument("--debug", action="store_true", help="show the full error chain")

    bp = sub.add_parser("bench", help="measure planners, map sizes and growth of cost")
    bp.add_argument("--quick", action="store_true", help="small maps and few repeats")
    bp.add_argument("--out", metavar="PATH", help="also write the tables as Markdown here")
    bp.add_argument("--debug", action="store_true", help="show the full error chain")

    gp = sub.add_parser("generate", help="write a random scenario with a feasible route")
    gp.add_argument("--size", type=int, default=32, help="cells per side (default 32)")
    gp.add_argument(
        "--threats", default="4..8", help="number of radars, N or MIN..MAX (default 4..8)"
    )
    gp.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    gp.add_argument("--out", metavar="PATH", help="write the TOML here (default stdout)")
    gp.add_argument("--quiet", action="store_true", help="print nothing but errors")
    gp.add_argument("--debug", action="store_true", help="show the full error chain")
    return p


def _add_export_options(p: argparse.ArgumentParser) -> None:
    from antroute.export import DEFAULT_MAX_DEVIATION_M

    p.add_argument(
        "--path",
        choices=["lattice", "trajectory"],
        help="export the lattice route or the flyable trajectory (default: the trajectory when "
        "the result has one)",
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


def _parameters(args: argparse.Namespace) -> dict[str, Any]:
    params = {
        name: getattr(args, flag[2:].replace("-", "_"))
        for flag, name, _, _ in PARAMETER_OPTIONS
        if getattr(args, flag[2:].replace("-", "_")) is not None
    }
    for name in ("variant", "pheromone", "refine", "heuristic", "radar"):
        if getattr(args, name) is not None:
            params[name] = getattr(args, name)
    return params


def _progress_bar(total_hint: int):
    from antroute.progress import progress_bar

    progress, task = progress_bar("planning", total_hint, "iterations", "best -")

    def update(iteration: int, total: int, best: float | None) -> None:
        shown = "best -" if best is None else f"best {best:.2f} cells"
        progress.update(task, completed=iteration, total=total, extra=shown)

    return progress, update


def _no_route_line(result: Any) -> str:
    if result.termination == "unreachable" or (
        result.planner == "optimal" and result.status == "no_path"
    ):
        return "  no route: the target cannot be reached (proven on the lattice)"
    if result.termination == "time_limit" and not result.iterations:
        return "  no route: the time limit ran out before the first iteration"
    if result.optimal_status == "no_path":
        return "  no route: the target cannot be reached (proven on the lattice)"
    if result.status == "found":
        return "  no feasible route: the route found breaks a constraint (see violations)"
    return "  no route found within the planner's limits"


def _num(value: float | None, fmt: str, unit: str = "") -> str:
    """A number of the summary, or n/a where the result has none."""
    return "n/a" if value is None else f"{format(value, fmt)}{unit}"


def _summary(result: Any) -> str:
    lines = [f"{result.scenario}: planner {result.planner}, seed {result.seed}"]
    lines.append(
        f"  R_min = {_num(result.r_min_km, '.2f')} km (eq. 3), "
        f"turn limit {_num(result.turn_limit_deg, 'g')} deg"
    )
    if result.status == "found":
        verdict = "feasible" if result.feasible else "NOT feasible"
        lines.append(
            f"  route {verdict}: {_num(result.length_km, '.2f')} km "
            f"({_num(result.length_cells, '.3f')} cells), "
            f"{len(result.waypoints) - 1} moves, max turn {_num(result.max_turn_deg, '.1f')} deg"
        )
        lines.append(
            f"  violations: {result.threat_violations} radar, {result.turn_violations} turn, "
            f"{result.no_fly_violations} no-fly; min clearance "
            f"{_num(result.min_clearance_km, '.2f', ' km')}; "
            f"exposure {_num(result.exposure, '.3f', ' threat-km')}"
        )
    if not result.feasible:
        lines.append(_no_route_line(result))
    if result.steps_total is not None and result.termination != "unreachable":
        source = result.path_source
        lines.append(
            f"  {result.ants} ants x {result.iterations} iterations: {result.steps_total:,} steps "
            f"(first iteration {result.steps_first_iteration:,})"
            + ("" if source is None else f", route from {source}")
        )
    if result.termination == "time_limit":
        lines.append(f"  stopped at the time limit after {result.iterations} iterations")
    elif result.termination == "interrupted":
        lines.append(f"  interrupted after {result.iterations} iterations")
    optimum = result.optimal_length_km
    if optimum is not None:
        gap = result.optimality_gap
        lines.append(
            f"  lattice optimum {optimum:.2f} km"
            + ("" if gap is None else f"; gap {100 * gap:+.2f} %")
        )
    elif result.optimal_status == "no_path" and result.termination != "unreachable":
        lines.append("  lattice optimum: none (proven: no lattice route exists)")
    t = result.trajectory
    if t is not None:
        bound = result.bound_length_km
        lines.append(
            f"  flyable trajectory ({t['source']}): {t['length_km']:.2f} km"
            + ("" if bound is None else f"; continuous bound {bound:.2f} km")
            + ("" if t["clear"] else "; WARNING: it enters a radar area or zone")
        )
    threads = getattr(result, "threads", None)
    lines.append(
        f"  engine time {result.elapsed_ms:.2f} ms"
        + ("" if threads is None else f" on {threads} thread{'s' if threads != 1 else ''}")
    )
    lines.extend(f"  warning: {w}" for w in result.warnings)
    return "\n".join(lines)


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from antroute import api

    if args.show:
        sys.stdout.write(api.preset_toml(args.show))
        return EXIT_FEASIBLE
    presets = api.list_presets()
    width = max(len(name) for name, _ in presets)
    for name, description in presets:
        print(f"{name:<{width}}  {description}")
    return EXIT_FEASIBLE


def _export_targets(items: list[str]) -> list[tuple[str, str]]:
    """The (format, path) of every --export, checked before anything is planned."""
    from antroute.export import FORMATS

    out = []
    for item in items:
        fmt, sep, path = item.partition(":")
        if not sep or not path:
            raise _OutputError(f"--export: expected FORMAT:PATH, got {item!r}")
        if fmt not in FORMATS:
            raise _OutputError(
                f"--export: unknown format `{fmt}` in {item!r}; choose one of {', '.join(FORMATS)}"
            )
        out.append((fmt, path))
    return out


def _cmd_plan(args: argparse.Namespace) -> int:
    from antroute import api

    exports = _export_targets(args.export)

    scenario = api.load_scenario(args.scenario)
    params = _parameters(args)
    to_stdout = args.json == "-"
    show_bar = not args.quiet and sys.stderr.isatty()
    if show_bar:
        total = api.resolve_parameters(args.planner, **params).get("iterations", 0)
        bar, update = _progress_bar(total)
        with bar:
            result = api.plan(
                scenario,
                args.planner,
                seed=args.seed,
                progress=update,
                certify=args.certify,
                trajectory=args.trajectory,
                **params,
            )
    else:
        result = api.plan(
            scenario,
            args.planner,
            seed=args.seed,
            certify=args.certify,
            trajectory=args.trajectory,
            **params,
        )
    if args.json:
        text = result.to_json()
        if to_stdout:
            sys.stdout.write(text + "\n")
        else:
            _write(args.json, text + "\n")
    for fmt, path in exports:
        _export(result, fmt, path, args)
    if args.plot:
        from antroute.plot import plot_result

        try:
            plot_result(result, args.plot)
        except OSError as e:
            raise _OutputError(f"{args.plot}: cannot write the plot: {e.strerror or e}") from e
    if not args.quiet:
        # with the JSON on stdout, the summary goes to stderr
        print(_summary(result), file=sys.stderr if to_stdout else sys.stdout)
    return EXIT_FEASIBLE if result.feasible else EXIT_NO_ROUTE


def _cmd_compare(args: argparse.Namespace) -> int:
    from antroute import compare as cmp
    from antroute.tables import console

    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    result = cmp.compare(args.scenario, planners, seeds=args.seeds)
    if args.json:
        text = json.dumps(result.to_dict(), indent=2) + "\n"
        if args.json == "-":
            sys.stdout.write(text)
        else:
            _write(args.json, text)
    if args.plot:
        try:
            cmp.plot_comparison(result, args.plot)
        except OSError as e:
            raise _OutputError(f"{args.plot}: cannot write the plot: {e.strerror or e}") from e
    out = console(file=sys.stderr if args.json == "-" else sys.stdout)
    out.print(cmp.format_table(result, width=out.width))
    return EXIT_FEASIBLE if result.any_feasible() else EXIT_NO_ROUTE


def _cmd_sweep(args: argparse.Namespace) -> int:
    from antroute import api, sweep
    from antroute.tables import console

    if args.seeds < 1:
        raise _OutputError(f"--seeds: must be at least 1, got {args.seeds}")
    grid = sweep.parse_grid(args.grid)
    fixed = {k: v[0] for k, v in sweep.parse_grid(args.set).items()}
    scenarios = [api.load_scenario(s) for s in args.scenarios]
    specs = sweep.grid_specs(scenarios, grid, args.seeds, args.planner, fixed)
    # validate every combination before any run starts
    for planner, params in {(s.planner, json.dumps(s.parameters, sort_keys=True)) for s in specs}:
        api.resolve_parameters(planner, **json.loads(params))
    counts = sweep.run_all(specs, args.out, scheduler=args.scheduler, workers=args.workers)
    keys = {s.key for s in specs}
    rows = [r for r in sweep.load_rows(args.out) if r["key"] in keys]
    print(f"{args.out}: {counts['ran']} runs done, {counts['skipped']} already there")
    out = console()
    out.print(sweep.summary_table(rows, scenarios, grid, fixed, args.planner, width=out.width))
    return EXIT_FEASIBLE


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from antroute import reproduce

    if args.seeds is not None and not 1 <= args.seeds <= MAX_REPRODUCE_SEEDS:
        raise _OutputError(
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


def _export(result: Any, fmt: str, path: str, args: argparse.Namespace, source=None) -> None:
    from antroute import export

    try:
        mission = export.export(
            result,
            fmt,
            path,
            args.every_point,
            path=args.path,
            max_deviation_m=args.max_deviation_m,
            allow_infeasible=args.allow_infeasible,
            source=source,
        )
    except OSError as e:
        raise _OutputError(f"{path}: cannot write the export: {e.strerror or e}") from e
    if not mission.feasible:
        print(f"antroute: warning: {path}: {mission.note}", file=sys.stderr)


#: Largest result file `export` reads.
MAX_RESULT_BYTES = 64 * 2**20


def _cmd_export(args: argparse.Namespace) -> int:
    import os
    import stat

    name = args.result
    try:
        info = os.stat(name)
        if not stat.S_ISREG(info.st_mode):
            raise _OutputError(f"{name}: not a regular file")
        if info.st_size > MAX_RESULT_BYTES:
            raise _OutputError(
                f"{name}: {info.st_size} bytes; a result file is at most {MAX_RESULT_BYTES} bytes"
            )
        with open(name, encoding="utf-8") as f:
            result = json.load(f)
    except OSError as e:
        raise _OutputError(f"{name}: cannot read the result: {e.strerror or e}") from e
    except json.JSONDecodeError as e:
        raise _OutputError(f"{name}:{e.lineno}: not a result JSON file: {e.msg}") from e
    except UnicodeDecodeError as e:
        raise _OutputError(f"{name}: not a result JSON file: not UTF-8 text ({e.reason})") from e
    except RecursionError:
        raise _OutputError(f"{name}: not a result JSON file: nested too deeply") from None
    if not isinstance(result, dict) or "scenario_definition" not in result:
        raise _OutputError(f"{name}: not a result of `antroute plan --json`")
    _export(result, args.format, args.out, args, source=name)
    return EXIT_FEASIBLE


def _cmd_bench(args: argparse.Namespace) -> int:
    from antroute import bench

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
        _write(args.out, header + text)
    return EXIT_FEASIBLE


def _parse_threats(text: str) -> tuple[int, int]:
    try:
        lo, _, hi = text.partition("..")
        return (int(lo), int(hi or lo))
    except ValueError:
        raise _OutputError(f"--threats: expected N or MIN..MAX, got {text!r}") from None


def _cmd_generate(args: argparse.Namespace) -> int:
    from antroute import api

    threats = _parse_threats(args.threats)
    if args.size >= 512 and not args.quiet and sys.stderr.isatty():
        from rich.console import Console

        with Console(stderr=True).status(
            f"generating a {args.size} x {args.size} scenario and proving that it has a route"
        ):
            scenario = api.generate_scenario(args.size, threats, args.seed)
    else:
        scenario = api.generate_scenario(args.size, threats, args.seed)

    if args.out:
        _write(args.out, scenario.to_toml())
    else:
        sys.stdout.write(scenario.to_toml())
    return EXIT_FEASIBLE


class _OutputError(Exception):
    pass


def _write(path: str, text: str) -> None:
    try:
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)
    except OSError as e:
        raise _OutputError(f"{path}: cannot write the result: {e.strerror or e}") from e


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; returns the exit code."""
    args = _parser().parse_args(argv)
    from antroute._core import InternalError

    try:
        commands = {
            "scenarios": _cmd_scenarios,
            "plan": _cmd_plan,
            "compare": _cmd_compare,
            "sweep": _cmd_sweep,
            "reproduce": _cmd_reproduce,
            "bench": _cmd_bench,
            "export": _cmd_export,
            "generate": _cmd_generate,
        }
        return commands[args.command](args)
    except (ValueError, _OutputError) as e:
        if getattr(args, "debug", False):
            raise
        print(f"antroute: error: {e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except InternalError as e:
        if getattr(args, "debug", False):
            raise
        print(f"antroute: {e}", file=sys.stderr)
        return EXIT_INTERNAL
    except OSError as e:  # an output folder or file that cannot be made or written
        if getattr(args, "debug", False):
            raise
        where = f"{e.filename}: " if e.filename else ""
        print(f"antroute: error: {where}{e.strerror or e}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("antroute: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
