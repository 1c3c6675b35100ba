"""``antroute plan``: plan one route and print its summary, with optional JSON, plot and exports.
Options map onto `antroute.api.plan`'s parameters; the summary only reads the result."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from antroute.cli.common import (
    EXIT_FEASIBLE,
    EXIT_NO_ROUTE,
    OutputError,
    add_debug_option,
    add_export_option,
    export_route,
    export_targets,
    progress_bar,
    write,
)

NAME = "plan"

# CLI option -> planner parameter; options left out take the core's defaults, which the help shows.
PARAMETER_OPTIONS: list[tuple[str, str, type, str]] = [
    ("--ants", "ants", int, "ants per iteration"),
    ("--iterations", "iterations", int, "iterations"),
    ("--alpha", "alpha", float, "pheromone sensitivity factor"),
    ("--beta", "beta", float, "visibility sensitivity factor"),
    ("--gamma", "gamma", float, "threat factor"),
    ("--rho", "rho", float, "pheromone volatilisation coefficient in (0, 1]"),
    ("--q", "q", float, "pheromone per unit of route length, eq. 7"),
    (
        "--max-steps",
        "max_steps",
        int,
        "moves an ant may make (default 4 x (columns + rows), or twice the shortest route where "
        "that is longer; with --walk wander 16 x that)",
    ),
    (
        "--time-limit",
        "time_limit_s",
        float,
        "stop after this many seconds, set-up included (every planner: a search cut off finds "
        "no route, rrt-star returns its best so far; default none, OMPL's 1)",
    ),
    ("--threads", "threads", int, "threads the ants walk on; 0 lets the engine decide"),
]


def add_parser(subparsers) -> argparse.ArgumentParser:
    pl = subparsers.add_parser(NAME, help="plan a route")
    pl.add_argument("scenario", help="a scenario TOML file or a preset name")
    from antroute.api import PLANNER_INFO, engine, resolve_parameters

    planners = "; ".join(f"{name}: {summary}" for name, summary, _, _ in PLANNER_INFO)
    fleet = "; ".join(f"{name}: {summary}" for name, summary in engine.FLEET_PLANNER_INFO)
    pl.add_argument(
        "--planner",
        default="aco",
        help=f"planner (default aco). {planners}. A fleet's planners: {fleet}",
    )
    pl.add_argument("--seed", type=int, default=0, help="random seed (default 0)")

    defaults = resolve_parameters("aco")
    paper = resolve_parameters("aco", variant="paper")

    def shown(name: str) -> str:
        if defaults[name] == paper[name]:
            return f"default {defaults[name]}"
        return f"default {defaults[name]}, with --variant paper {paper[name]}"

    # each option's dest is its parameter's name, so that an error about the parameter names
    # the option (`common.in_flags`)
    for flag, name, kind, text in PARAMETER_OPTIONS:
        suffix = "" if defaults[name] is None else f" ({shown(name)})"
        metavar = flag[2:].replace("-", "_").upper()
        pl.add_argument(flag, dest=name, metavar=metavar, type=kind, help=text + suffix)
    # the fleet planners' own parameters (each dest the parameter's name, as above)
    pl.add_argument("--max-nodes", dest="max_nodes", metavar="MAX_NODES", type=int,
                    help="cbs: the most high-level nodes (default 2000)")  # fmt: skip
    pl.add_argument("--orders", dest="orders", metavar="ORDERS", type=int,
                    help="prioritised: how many member orders to try, keeping the cheapest "
                    "(default 1: the members as listed)")  # fmt: skip
    pl.add_argument(
        "--variant",
        choices=engine.VARIANTS,
        help="the paper's algorithm as published, or MAX-MIN with local improvement "
        f"(default {defaults['variant']})",
    )
    pl.add_argument(
        "--pheromone",
        choices=engine.PHEROMONES,
        help=f"pheromone on cells (the paper) or on moves ({shown('pheromone')})",
    )
    pl.add_argument(
        "--refine",
        action=argparse.BooleanOptionalAction,
        help=f"improve the colony's route by an exact search around it ({shown('refine')})",
    )
    pl.add_argument(
        "--heuristic",
        choices=engine.HEURISTICS,
        help=f"visibility heuristic (default {defaults['heuristic']})",
    )
    pl.add_argument(
        "--radar",
        choices=engine.RADAR_MODES,
        help="forbid moves into radar areas, or only weigh them by the threat factor "
        f"(default {defaults['radar']})",
    )
    pl.add_argument(
        "--walk",
        choices=engine.WALKS,
        help="tabu: ants never revisit a cell and stop in dead ends; wander: the paper's NetLogo "
        "turtles, which may revisit cells and walk until the target or the step limit "
        f"(default {defaults['walk']})",
    )
    pl.add_argument(
        "--altitude-m",
        type=float,
        help="over terrain: the altitude, m above sea level, at which a 2D planner (astar, "
        "theta-star, hybrid-astar, rrt, rrt-star) flies level, keeping min_clearance_m above the "
        "ground and out of each radar's area at that altitude where the radar sees it "
        "(default the lowest altitude clear of all terrain)",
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
        "--plot3d", metavar="PATH", help="draw a 3D view of a terrain route to a PNG file"
    )
    pl.add_argument(
        "--animate",
        metavar="PATH",
        help="a fleet: draw its members flying their routes in time (.gif, or .mp4 with "
        "imageio-ffmpeg); one UAV's flight is animated by antroute fly --animate",
    )
    add_export_option(pl, "the route")
    pl.add_argument("--quiet", action="store_true", help="print nothing but errors")
    add_debug_option(pl)
    return pl


def _parameters(args: argparse.Namespace) -> dict[str, Any]:
    params = {
        name: getattr(args, name)
        for _, name, _, _ in PARAMETER_OPTIONS
        if getattr(args, name) is not None
    }
    if args.altitude_m is not None:
        params["altitude_m"] = args.altitude_m
    for name in ("max_nodes", "orders"):
        if getattr(args, name) is not None:
            params[name] = getattr(args, name)
    for name in ("variant", "pheromone", "refine", "heuristic", "radar", "walk"):
        if getattr(args, name) is not None:
            params[name] = getattr(args, name)
    return params


def run(args: argparse.Namespace) -> int:
    from antroute import api

    exports = export_targets(args.export)

    scenario = api.load_scenario(args.scenario)
    params = _parameters(args)
    to_stdout = args.json == "-"
    show_bar = not args.quiet and sys.stderr.isatty()
    if show_bar:
        total = api.resolve_parameters(args.planner, **params).get("iterations", 0)
        bar, update = progress_bar(total)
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
    fleet = isinstance(result, api.FleetResult)
    if fleet and args.plot3d:
        raise OutputError(f"{args.plot3d}: --plot3d draws one route; use --plot for a fleet")
    if args.animate and not fleet:
        raise OutputError(
            f"{args.animate}: --animate draws a fleet in time; one UAV's flight is animated by "
            "antroute fly --animate"
        )
    if args.json:
        text = result.to_json()
        if to_stdout:
            sys.stdout.write(text + "\n")
        else:
            write(args.json, text + "\n")
    # a fleet's exports: a file per member in a folder, or one file of every member
    for fmt, path in exports:
        export_route(result, fmt, path, args)
    if args.plot:
        from antroute.viz.map import plot_fleet, plot_result

        try:
            (plot_fleet if fleet else plot_result)(result, args.plot)
        except OSError as e:
            raise OutputError(f"{args.plot}: cannot write the plot: {e.strerror or e}") from e
    if args.animate:
        from antroute.viz.flight import animate_fleet

        try:
            animate_fleet(result, args.animate)
        except OSError as e:
            why = e.strerror or e
            raise OutputError(f"{args.animate}: cannot write the animation: {why}") from e
    if args.plot3d:
        from antroute.viz.terrain import plot_3d

        source = result.source_scenario
        if source.to_dict().get("terrain") is None:
            raise OutputError(
                f"{args.plot3d}: --plot3d draws routes over terrain; the scenario has no "
                "[terrain] (use --plot)"
            )
        try:
            plot_3d(result, args.plot3d, source.ground_heights())
        except OSError as e:
            raise OutputError(f"{args.plot3d}: cannot write the plot: {e.strerror or e}") from e
    if not args.quiet:
        # with the JSON on stdout, the summary goes to stderr
        summary = fleet_summary(result) if fleet else _summary(result)
        print(summary, file=sys.stderr if to_stdout else sys.stdout)
    return EXIT_FEASIBLE if result.feasible else EXIT_NO_ROUTE


def _loiter(member: Any) -> str:
    """A member's loiter turns for its summary line ("" without any)."""
    turns = getattr(member, "loiter_turns", 0)
    if not turns:
        return ""
    x, y = member.loiter_at
    return f", after {turns} loiter turn{'s' if turns > 1 else ''} at ({x:g}, {y:g})"


def fleet_summary(result: Any) -> str:
    """A fleet's summary: a line a member (its route, departure and arrival) and the fleet's
    (its cost, least separation and where, arrival spread)."""
    lines = [
        f"{result.scenario}: a fleet of {len(result.members)}, planner {result.planner}, "
        f"seed {result.seed}"
    ]
    for m in result.members:
        if m.status == "found":
            verdict = "feasible" if m.feasible else "NOT feasible"
            lines.append(
                f"  {m.name}: route {verdict}: {_num(m.length_km, '.2f')} km, "
                f"{len(m.waypoints) - 1} moves; leaves at {m.departure_s:g} s, arrives at "
                f"{m.time_s[-1]:.1f} s at {m.speed_kmh:g} km/h{_loiter(m)}; violations: "
                f"{m.threat_violations} radar, {m.turn_violations} turn, {m.no_fly_violations} "
                "no-fly"
            )
        else:
            lines.append(f"  {m.name}: no route")
    cost = _num(result.cost_km, ".2f", " km")
    line = f"  fleet: cost {cost} ({result.objective} of the lengths)"
    closest = result.closest
    if closest is not None:
        a, b = closest["members"]
        line += (
            f"; least separation {closest['distance_km']:.2f} km ({a} and {b} at "
            f"{closest['time_s']:.1f} s)"
        )
    if result.separation_km > 0:
        line += f", asked {result.separation_km:g} km"
    if result.arrival_spread_s is not None:
        line += f"; arrivals within {result.arrival_spread_s:.1f} s"
        if result.arrival_window_s is not None:
            line += f" (window {result.arrival_window_s:g} s)"
    lines.append(line)
    verdict = "feasible" if result.feasible else "NOT feasible"
    lines.append(
        f"  fleet {verdict}: {result.separation_violations} separation, "
        f"{result.arrival_violations} arrival violations"
    )
    if result.optimal_cost_km is not None:
        gap = result.optimality_gap
        lines.append(
            f"  fleet optimum (cbs) {result.optimal_cost_km:.2f} km"
            + ("" if gap is None else f"; gap {100 * gap:+.2f} %")
        )
    elif result.optimal_status is not None:
        bound = result.optimal_lower_bound_km
        lines.append(
            f"  fleet optimum (cbs): {result.optimal_status}"
            + ("" if bound is None else f"; the fleet's cost is at least {bound:.2f} km")
        )
    if result.termination is not None:
        bound = result.lower_bound_km
        lines.append(
            f"  stopped: {result.termination}"
            + ("" if bound is None else f"; the fleet's cost is at least {bound:.2f} km")
        )
    lines.append(f"  engine time {result.elapsed_ms:.2f} ms")
    lines.extend(f"  warning: {w}" for w in result.warnings)
    for m in result.members:
        lines.extend(f"  warning ({m.name}): {w}" for w in m.warnings)
    return "\n".join(lines)


def _no_route_line(result: Any) -> str:
    if result.unreachable:
        return "  no route: the target cannot be reached (proven on the lattice)"
    if result.termination == "time_limit" and result.iterations is None:
        # a search or a sampler (not iterative): cut off before it reached the target
        return "  no route found within the time limit (--time-limit): the search was cut off"
    if result.termination == "time_limit" and not result.iterations:
        return "  no route: the time limit ran out before the first iteration"
    if result.status == "found":
        return "  no feasible route: the route found breaks a constraint (see violations)"
    steps = (result.parameters or {}).get("max_steps")
    rows = result.per_iteration or []
    if steps is not None and rows and not any(row.get("arrived") for row in rows):
        return (
            f"  no route found within the planner's limits: no ant reached the target in "
            f"{result.iterations} iterations; a walk ends at a dead end or after max_steps = "
            f"{steps} moves (--max-steps; the map may need longer walks)"
        )
    return "  no route found within the planner's limits"


def _num(value: float | None, fmt: str, unit: str = "") -> str:
    """A number of the summary, or n/a where the result has none; a value that rounds to zero is
    written without a sign (never ``-0.000``)."""
    if value is None:
        return "n/a"
    text = format(value, fmt)
    if text.startswith("-") and not any(c in "123456789" for c in text):
        text = text[1:]
    return f"{text}{unit}"


def _inside_circle_why(result: Any) -> str:
    """Why a feasible 3D route may pass inside a radar's 2D circle."""
    if result.min_clearance_km is None or result.min_clearance_km >= 0:
        return ""
    if result.threat_violations:
        return ""
    if result.masked_crossings:
        return " (inside a circle where the terrain hides the route from the radar)"
    return " (inside a circle above the radar's area: a sphere, smaller at the route's altitude)"


def turn_radii(result: Any) -> str:
    """The radius the plan used and both models' radii (a result from before the turn models
    carries only R_min, eq. 3)."""
    model = getattr(result, "turn_model", None)
    if model is None:
        return f"R_min = {_num(result.r_min_km, '.2f')} km (eq. 3)"
    paper, level = _num(result.r_min_paper_km, ".2f"), _num(result.r_min_level_km, ".2f")
    if model == "paper":
        return f"R_min = {paper} km (eq. 3, turn_model = paper; a level turn: {level} km)"
    return f"R_min = {level} km (level turn, turn_model = level; eq. 3: {paper} km)"


def _detection_line(result: Any) -> str:
    """The route's detection probability, and in risk mode its budget and whether it keeps it."""
    from antroute.io.export import is_risk_mode, risk_budget

    line = f"  detection probability {result.detection + 0.0:.6f}"
    source = getattr(result, "source_scenario", None)
    definition = source.to_dict() if source is not None else {}
    if is_risk_mode(definition):
        budget = ", ".join(f"{k} = {v:g}" for k, v in risk_budget(definition).items())
        line += (
            f"; risk mode, budget {budget or 'none (the least risk)'}: "
            f"{result.budget_violations} budget violations"
        )
    return line


def _summary(result: Any) -> str:
    lines = [f"{result.scenario}: planner {result.planner}, seed {result.seed}"]
    lines.append(f"  {turn_radii(result)}, turn limit {_num(result.turn_limit_deg, 'g')} deg")
    if result.status == "found":
        verdict = "feasible" if result.feasible else "NOT feasible"
        lines.append(
            f"  route {verdict}: {_num(result.length_km, '.2f')} km "
            f"({_num(result.length_cells, '.3f')} cells), "
            f"{len(result.waypoints) - 1} moves, max turn {_num(result.max_turn_deg, '.1f')} deg"
        )
        in_3d = result.altitudes_m is not None
        # in 3D the radar areas are the masked ones: a route may pass inside a radar's 2D
        # circle (a negative clearance) where terrain or the slant distance hides it
        clearance = "min clearance of the 2D circles" if in_3d else "min clearance"
        lines.append(
            f"  violations: {result.threat_violations} radar, {result.turn_violations} turn, "
            f"{result.no_fly_violations} no-fly; {clearance} "
            f"{_num(result.min_clearance_km, '.2f', ' km')}"
            + (_inside_circle_why(result) if in_3d else "")
            + ("" if in_3d else f"; exposure {_num(result.exposure, '.3f', ' threat-km')}")
        )
        if result.detection is not None:
            lines.append(_detection_line(result))
        if in_3d:
            level = result.parameters.get("altitude_m")
            if level is not None:
                lines.append(f"  flown level at {level:.0f} m above sea level (altitude_m)")
            lines.append(
                f"  in 3D: min AGL {_num(result.min_agl_m, '.0f', ' m')}, mean AGL "
                f"{_num(result.mean_agl_m, '.0f', ' m')}; exposure "
                f"{_num(result.exposure, '.3f', ' threat-km')} (terrain-masked); "
                f"{result.masked_crossings} masked crossings; violations: "
                f"{result.clearance_violations} clearance, {result.climb_violations} climb, "
                f"{result.ceiling_violations} ceiling"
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
    # a planner that is not iterative (a search, a sampler) has no iterations to count
    after = "" if result.iterations is None else f" after {result.iterations} iterations"
    if result.termination == "time_limit":
        lines.append(f"  stopped at the time limit{after}")
    elif result.termination == "interrupted":
        lines.append(f"  interrupted{after}")
    optimum = result.optimal_length_km
    if optimum is not None:
        gap = result.optimality_gap
        lines.append(
            f"  lattice optimum {optimum:.2f} km"
            + ("" if gap is None else f"; gap {100 * gap:+.2f} %")
            + (
                ""
                if result.detection_gap is None
                else f"; its detection {result.optimal_detection:.6f}, risk gap "
                f"{result.detection_gap:+.6f}"
            )
        )
    elif result.optimal_status == "no_path" and result.termination != "unreachable":
        lines.append("  lattice optimum: none (proven: no lattice route exists)")
    t = result.trajectory
    if t is not None:
        bound = result.bound_length_km
        lines.append(
            f"  flyable trajectory ({t['source']}): {t['length_km']:.2f} km"
            + ("" if bound is None else f"; continuous bound {bound:.2f} km")
            + ("" if t["clear"] else "; NOT clear (see its warning)")
        )
    threads = getattr(result, "threads", None)
    lines.append(
        f"  engine time {result.elapsed_ms:.2f} ms"
        + ("" if threads is None else f" on {threads} thread{'s' if threads != 1 else ''}")
    )
    lines.extend(f"  warning: {w}" for w in result.warnings)
    return "\n".join(lines)
