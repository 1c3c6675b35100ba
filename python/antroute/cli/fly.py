"""``antroute fly``: fly a scenario's route in simulation, take in its events (``[[event]]`` and
``--pop-up``) and replan in flight; print a summary, with optional JSON and animation."""

from __future__ import annotations

import argparse
import json
import sys

from antroute.cli.common import (
    EXIT_FEASIBLE,
    EXIT_NO_ROUTE,
    OutputError,
    add_debug_option,
    add_export_option,
    export_route,
    export_targets,
    write,
)

NAME = "fly"


def add_parser(subparsers) -> argparse.ArgumentParser:
    from antroute.flight import PHEROMONE_STRATEGIES
    from antroute.flight.fleet import FLEET_FLIGHT_PLANNERS

    p = subparsers.add_parser(NAME, help="fly a route and replan when threats pop up")
    p.add_argument("scenario", help="a scenario TOML file or a preset name")
    p.add_argument(
        "--pop-up",
        action="append",
        default=[],
        metavar="at_km=KM|at_s=S,center=X,Y,radius=R[,height_m=H]",
        help="a radar that appears once KM are flown, or S seconds from the start (a fleet's: "
        "at_s only) (cells; over terrain its antenna H m above the ground, default 10); "
        "repeatable",
    )
    p.add_argument(
        "--planner",
        choices=["aco", "optimal", *FLEET_FLIGHT_PLANNERS],
        help="replanner: the warm-started colony or the exact optimum (default aco); a fleet "
        "flies with a fleet planner (default prioritised), replanning each member a pop-up "
        "touches clear of the others",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--sensor-range-km",
        type=float,
        help="a pop-up is known once the UAV is within this range of it (default: at once)",
    )
    p.add_argument(
        "--reaction-s",
        type=float,
        default=0.1,
        help="time a replan may take, s: one autopilot cycle (default 0.1)",
    )
    p.add_argument(
        "--time-limit",
        dest="flight_time_limit_s",
        metavar="TIME_LIMIT",
        type=float,
        default=600.0,
        help="the most engine time the whole flight may take, s: its work is estimated before "
        "take-off and refused when it would take longer; once it passes, the UAV flies on "
        "without replanning (default 600)",
    )
    p.add_argument(
        "--replan-iterations",
        type=int,
        help="the colony's iterations per replan (default 40)",
    )
    p.add_argument(
        "--pheromone-strategy",
        choices=PHEROMONE_STRATEGIES,
        help="what the colony does with its pheromone where the world changed (default keep)",
    )
    p.add_argument("--ants", type=int, help="the colony's ants (default 50)")
    p.add_argument(
        "--iterations", type=int, help="the colony's iterations before take-off (default 200)"
    )
    p.add_argument(
        "--certify",
        action="store_true",
        help="also find the optimum from each commit state and the gap to it",
    )
    p.add_argument(
        "--dynamics",
        metavar="jsbsim:AIRCRAFT",
        help="also fly the flown route's trajectory on JSBSim's AIRCRAFT (e.g. jsbsim:c172x; "
        "pip install 'antroute[flight]') and report its cross-track error and clearance",
    )
    p.add_argument(
        "--look-ahead-m",
        type=float,
        default=250.0,
        help="the pure-pursuit look-ahead of --dynamics, m (default 250)",
    )
    p.add_argument("--json", metavar="PATH", help="write the result as JSON ('-' for stdout)")
    p.add_argument("--animate", metavar="FILE.gif|FILE.mp4", help="draw the flight")
    p.add_argument(
        "--plot",
        metavar="FILE.png",
        help="draw the planned and flown routes (and the --dynamics track) as an image",
    )
    add_export_option(p, "the flown mission, re-checked against the world at the end")
    p.add_argument("--quiet", action="store_true", help="print nothing but errors")
    add_debug_option(p)
    return p


def run(args: argparse.Namespace) -> int:
    from antroute.api import load_scenario
    from antroute.cli.plan import turn_radii
    from antroute.flight import fly, parse_pop_up
    from antroute.flight.fleet import check_planner
    from antroute.viz.flight import animate, plot_flight

    exports = export_targets(args.export)
    if args.animate and not args.animate.lower().endswith((".gif", ".mp4")):
        raise OutputError(f"--animate: {args.animate}: must be a .gif or an .mp4 file")
    pop_ups = [parse_pop_up(text) for text in args.pop_up]
    aircraft = None
    if args.dynamics is not None:
        from antroute.flight.dynamics import check_look_ahead, parse_dynamics

        aircraft = parse_dynamics(args.dynamics)
        check_look_ahead(args.look_ahead_m)
    elif args.look_ahead_m != 250.0:
        raise OutputError("--look-ahead-m: steers --dynamics; give --dynamics jsbsim:AIRCRAFT")
    scenario = load_scenario(args.scenario)
    planner = check_planner(args.planner, bool(scenario.member_names))
    if scenario.member_names:
        return run_fleet(args, scenario, planner, pop_ups)
    params = {k: v for k, v in (("ants", args.ants), ("iterations", args.iterations)) if v}
    out = fly(
        scenario,
        pop_ups,
        names=[f"parameter `pop_up` {text!r}" for text in args.pop_up],  # in_flags: --pop-up
        planner=planner,
        seed=args.seed,
        replan_iterations=40 if args.replan_iterations is None else args.replan_iterations,
        pheromone_strategy=args.pheromone_strategy or "keep",
        sensor_range_km=args.sensor_range_km,
        reaction_s=args.reaction_s,
        certify=args.certify,
        flight_time_limit_s=args.flight_time_limit_s,
        **params,
    )
    report = out["flight"]
    if aircraft is not None:
        from antroute.flight.dynamics import fly_flight

        report["dynamics"] = fly_flight(
            scenario, report, aircraft, look_ahead_m=args.look_ahead_m, source=args.scenario
        )
    if args.json:
        text = json.dumps(out, indent=2)
        if args.json == "-":
            sys.stdout.write(text + "\n")
        else:
            write(args.json, text + "\n")
    for fmt, path in exports:
        export_route(out, fmt, path, args)
    if args.animate:
        animate(report, scenario, args.animate, planned=out["planned_waypoints"])
    if args.plot:
        try:
            plot_flight(report, scenario, args.plot, planned=out["planned_waypoints"])
        except (OSError, ValueError) as e:
            raise OutputError(f"--plot: {args.plot}: cannot write the figure: {e}") from e
    dynamics = report.get("dynamics")
    # the track flown on JSBSim is what the aircraft did: one that entered a threat is not
    # feasible, however clear the route it followed
    feasible = report["feasible"] and (dynamics is None or dynamics["feasible"])
    if not args.quiet:
        stream = sys.stderr if args.json == "-" else sys.stdout
        print(
            f"{report['scenario']}: flew {report['flown_length_km']:.2f} km "
            f"(planned {report['planned_length_km']:.2f} km), {report['status']}, "
            f"{verdict(report)}",
            file=stream,
        )
        print(f"  {turn_radii(scenario)}", file=stream)
        if report.get("min_agl_m") is not None:
            z = report["flown_altitudes_m"]
            print(
                f"  over terrain: flown at {min(z):.0f} to {max(z):.0f} m above sea level, at "
                f"least {report['min_agl_m']:.1f} m above the ground",
                file=stream,
            )
        for w in out["warnings"]:
            print(f"  warning: {w}", file=stream)
        for e in report["events"]:
            known = e["known_at_km"]
            line = f"  event {e['index']} ({e['kind']}, at {e['at_km']:g} km): {e['status']}"
            if known is not None and e["replan_ms"] is not None:
                line += (
                    f", known at {known:.2f} km, committed at {e['commit_at_km']:.2f} km, "
                    f"replanned in {e['replan_ms']:.3f} ms{' (late)' if e['late'] else ''}"
                )
                if e.get("gap_to_optimal") is not None:
                    line += f", gap to optimal {100 * e['gap_to_optimal']:.2f} %"
            print(line, file=stream)
        for v in report["violations"]:
            print(f"  violation: {v}", file=stream)
        if dynamics is not None:
            print(dynamics_line(dynamics), file=stream)
            for e in dynamics["entries"]:
                print(f"  {entry_line(dynamics['aircraft'], e)}", file=stream)
    return EXIT_FEASIBLE if feasible else EXIT_NO_ROUTE


#: The options of one UAV's flight that a fleet's does not take.
_ONE_UAV_ONLY = (
    ("dynamics", "--dynamics"),
    ("animate", "--animate"),
    ("plot", "--plot"),
    ("export", "--export"),
    ("ants", "--ants"),
    ("iterations", "--iterations"),
    ("replan_iterations", "--replan-iterations"),
    ("pheromone_strategy", "--pheromone-strategy"),
)


def run_fleet(args: argparse.Namespace, scenario, planner: str, pop_ups: list[dict]) -> int:
    """``antroute fly`` of a fleet: a line per member and the fleet's line; ``--json`` writes
    ``{fleet, members}`` (see :func:`antroute.flight.fleet.fly_fleet`)."""
    from antroute.flight.fleet import fly_fleet

    for key, flag in _ONE_UAV_ONLY:
        if getattr(args, key, None):
            raise OutputError(
                f"{flag}: not built for a fleet's flight (it flies one UAV); fly one member's "
                "scenario alone for it"
            )
    out = fly_fleet(
        scenario,
        pop_ups,
        names=[f"parameter `pop_up` {text!r}" for text in args.pop_up],  # in_flags: --pop-up
        planner=planner,
        seed=args.seed,
        sensor_range_km=args.sensor_range_km,
        reaction_s=args.reaction_s,
        certify=args.certify,
        flight_time_limit_s=args.flight_time_limit_s,
    )
    if args.json:
        text = json.dumps(out, indent=2)
        if args.json == "-":
            sys.stdout.write(text + "\n")
        else:
            write(args.json, text + "\n")
    fleet = out["fleet"]
    if not args.quiet:
        stream = sys.stderr if args.json == "-" else sys.stdout
        for m in out["members"]:
            replans = m["replans_ms"]
            times = f" in {max(replans):.1f} ms at most" if replans else ""
            print(
                f"{m['name']}: flew {m['flown_length_km']:.2f} km (planned "
                f"{m['planned_length_km']:.2f} km), {m['status']}, {verdict(m)}, "
                f"{len(replans)} replan(s){times}, arrived at {m['time_s'][-1]:.1f} s",
                file=stream,
            )
        print(fleet_line(fleet), file=stream)
        for w in fleet["warnings"]:
            print(f"  warning: {w}", file=stream)
        for e in fleet["events"]:
            if e["known_at_s"] is None:
                print(f"  event {e['index']}: never known", file=stream)
                continue
            kept = ", ".join(e["kept"]) or "none"
            line = (
                f"  event {e['index']} (at {e['event']['at_s']:g} s): known at "
                f"{e['known_at_s']:.2f} s, replanned {', '.join(e['replanned']) or 'none'}, "
                f"kept {kept}"
            )
            if e["unseparated"]:
                line += f", NOT separated: {', '.join(e['unseparated'])}"
            print(line, file=stream)
        for m in out["members"]:
            for v in m["violations"]:
                print(f"  violation ({m['name']}): {v}", file=stream)
    return EXIT_FEASIBLE if fleet["feasible"] else EXIT_NO_ROUTE


def fleet_line(fleet: dict) -> str:
    """The fleet's summary line: status, the least separation flown and where, the arrival
    spread, the replans."""
    line = f"fleet {fleet['scenario']} ({fleet['planner']}): {fleet['status']}, "
    line += "feasible" if fleet["feasible"] else "NOT feasible"
    least, closest = fleet["min_separation_km"], fleet["closest"]
    if least is not None and closest is not None:
        a, b = closest["members"]
        line += (
            f"; least separation {least:.3f} km ({a} and {b} at {closest['time_s']:.1f} s; "
            f"asked {fleet['separation_km']:g} km, {fleet['separation_violations']} pair(s) "
            "closer)"
        )
    if fleet["arrival_spread_s"] is not None:
        line += f"; arrivals within {fleet['arrival_spread_s']:.1f} s"
    if fleet["replans"]:
        line += (
            f"; {fleet['replans']} replan(s), median {fleet['replan_median_ms']:.1f} ms, "
            f"longest {fleet['replan_max_ms']:.1f} ms"
        )
    return line


def verdict(report: dict) -> str:
    """The status line's verdict: the flown route's, then the JSBSim track's."""
    if not report["feasible"]:
        return "NOT feasible"
    d = report.get("dynamics")
    if d is None or d["feasible"]:
        return "feasible"
    deepest = max(d["entries"], key=lambda e: e["depth_m"])
    more = len(d["entries"]) - 1
    return (
        f"NOT feasible as flown: the JSBSim {d['aircraft']} track entered {deepest['threat']} "
        f"by {deepest['depth_m']:.3f} m" + (f" (and {more} more)" if more else "")
    )


def entry_line(aircraft: str, e: dict) -> str:
    """One entry of `flight.dynamics.entries`, said in words."""
    x, y = e["at"]
    return (
        f"entered {e['threat']}: the {aircraft} went {e['depth_m']:.3f} m deep at "
        f"({x:.3f}, {y:.3f}) cells, {e['at_s']:.1f} s into the flight"
    )


def dynamics_line(d: dict) -> str:
    """The summary line of `flight.dynamics`."""
    clearance = d["min_clearance_m"]
    shown = "no threats" if clearance is None else (
        f"clearance {clearance:+.1f} m" + (" (ENTERED a radar area or zone)" if clearance < 0
                                           else ""))  # fmt: skip
    return (
        f"  JSBSim {d['aircraft']} ({d['guidance']}, look-ahead {d['look_ahead_m']:g} m) flew the "
        f"{d['followed']} in {d['flown_s']:.0f} s: cross-track max {d['max_cross_track_m']:.1f} m, "
        f"p95 {d['p95_cross_track_m']:.1f} m; {shown}; bank up to {d['max_bank_deg']:.1f} deg; "
        + ("reached the target" if d["reached_target"] else "did NOT reach the target")
    )
