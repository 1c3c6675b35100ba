"""Flying a fleet: ``antroute fly`` of a fleet (a line per member and the fleet's, ``--json``'s
``{fleet, members}``), the refusal of a one-UAV planner's name, the time limit and a stop as a
single flight has them, and ``at_s`` pop-ups."""

import json
import subprocess
import sys

import pytest

import antroute
from antroute.flight import fly, parse_pop_up
from antroute.flight.fleet import FleetFlight, fly_fleet


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def lead_pop_up() -> str:
    """A pop-up on the lead's planned route of fleet-four-threats, two thirds along it, known a
    third along."""
    plan = antroute.plan("fleet-four-threats", "prioritised")
    lead = plan.members[0]
    n = len(lead.waypoints)
    x, y = lead.waypoints[2 * n // 3]
    return f"at_s={lead.time_s[n // 3]:.3f},center={x},{y},radius=1"


def test_fly_a_fleet_with_a_pop_up_exits_0_and_prints_a_line_per_member_and_the_fleets(tmp_path):
    out = tmp_path / "f.json"
    done = run("fly", "fleet-four-threats", "--pop-up", lead_pop_up(), "--json", out)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    for name, line in zip(["lead", "wing-1", "wing-2", "wing-3"], lines, strict=False):
        assert line.startswith(f"{name}: flew "), line
        assert "arrived, feasible" in line
    assert lines[4].startswith("fleet fleet-four-threats (prioritised): arrived, feasible")
    data = json.loads(out.read_text())
    replanned = data["fleet"]["events"][0]["replanned"]
    assert replanned[0] == "lead"
    assert "least separation" in lines[4] and f"{len(replanned)} replan(s)" in lines[4]
    assert lines[5].startswith("  event 0 (at ") and "replanned lead" in lines[5]
    assert set(data) == {"fleet", "members"}
    fleet = data["fleet"]
    assert fleet["status"] == "arrived" and fleet["feasible"]
    assert fleet["separation_violations"] == 0
    assert fleet["min_separation_km"] >= fleet["separation_km"]
    assert fleet["replans"] == len(replanned) and fleet["replan_max_ms"] > 0
    for m in data["members"]:
        # today's flight record, with the member's name and clock
        assert {"name", "time_s", "departure_s", "speed_kmh", "replans_ms"} <= set(m)
        assert {"flown_waypoints", "status", "feasible", "events", "route"} <= set(m)
        assert len(m["time_s"]) == len(m["flown_waypoints"])
        assert m["time_s"][0] == m["departure_s"]
    for m in data["members"]:
        assert m["events"][0]["status"] == ("replanned" if m["name"] in replanned else "kept")


@pytest.mark.parametrize("planner", ["aco", "optimal"])
def test_a_one_uav_planner_is_refused_for_a_fleet_in_one_line(planner):
    done = run("fly", "fleet-four-threats", "--planner", planner)
    assert done.returncode == 2
    assert done.stderr == (
        f"antroute: error: --planner: `{planner}` plans one UAV; a fleet flies with a fleet "
        "planner: prioritised, cbs, colony\n"
    )
    with pytest.raises(antroute.ParameterError, match=f"`{planner}` plans one UAV"):
        FleetFlight("fleet-four-threats", planner=planner)


def test_a_fleet_planner_is_refused_for_one_uav():
    done = run("fly", "paper-four-threats", "--planner", "prioritised")
    assert done.returncode == 2
    assert "`prioritised` plans a fleet; a flight of one UAV replans with aco or optimal" in (
        done.stderr
    )


def test_an_option_of_one_uavs_flight_is_refused_for_a_fleet(tmp_path):
    done = run("fly", "fleet-four-threats", "--animate", tmp_path / "f.gif")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert "--animate: not built for a fleet's flight" in done.stderr


def test_an_at_km_pop_up_is_refused_for_a_fleet_naming_the_pop_up():
    done = run("fly", "fleet-four-threats", "--pop-up", "at_km=10,center=0,1,radius=1")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert (
        "at_km: in a fleet an event happens at a time: give at_s (seconds from the fleet's start)"
    ) in done.stderr


def test_a_fleet_whose_work_exceeds_the_time_limit_is_refused_before_take_off():
    done = run(
        "fly", "fleet-four-threats", "--pop-up", "at_s=10,center=0,1,radius=1", "--time-limit",
        "0.01",
    )  # fmt: skip
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1
    assert "fleet-four-threats: event: the fleet's plan before take-off and up to " in done.stderr
    assert "replans of each of its 4 members" in done.stderr
    assert "over the flight's time limit of 0.01 s" in done.stderr


def test_a_stop_ends_the_fleets_flight_where_it_is():
    steps = []
    out = fly_fleet("fleet-four-threats", [], stop=lambda: steps.append(1) or len(steps) > 3)
    assert out["fleet"]["status"] == "in_flight"
    assert not out["fleet"]["feasible"]
    assert all(m["status"] == "in_flight" for m in out["members"])


def test_fly_of_a_fleet_is_the_fleets_flight_and_at_s_works_for_one_uav():
    out = fly("fleet-four-threats", [parse_pop_up(lead_pop_up())])
    assert out["fleet"]["planner"] == "prioritised"
    assert [m["name"] for m in out["members"]] == ["lead", "wing-1", "wing-2", "wing-3"]
    # one UAV: at_s is the distance at_s * speed_kmh / 3600 (10 km at 3600 km/h)
    by_km = fly("paper-four-threats", [parse_pop_up("at_km=10,center=2,3,radius=3")],
                planner="optimal")  # fmt: skip
    by_s = fly("paper-four-threats", [parse_pop_up("at_s=10,center=2,3,radius=3")],
               planner="optimal")  # fmt: skip
    assert by_s["flight"]["flown_waypoints"] == by_km["flight"]["flown_waypoints"]
    assert by_s["flight"]["events"][0]["at_km"] == pytest.approx(10.0)


def test_a_pop_up_takes_exactly_one_of_at_km_and_at_s():
    with pytest.raises(antroute.ParameterError, match="give exactly one of at_km"):
        parse_pop_up("at_km=1,at_s=1,center=2,3,radius=3")
    with pytest.raises(antroute.ParameterError, match="give exactly one of at_km"):
        parse_pop_up("center=2,3,radius=3")
