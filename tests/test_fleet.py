"""A fleet from the Python API and the CLI: a fleet of one is today's plan, members planned
alone keep today's routes, the fleet planners keep the separation the fleet checker measures
(checked again here by dense sampling of the timed routes), cbs is never costlier than
prioritised, and bad fleets are refused with the file, line, member and key."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from cli_run import antroute as run_cli

import antroute
from antroute.api import generate_scenario

TWO = (
    antroute.preset_toml("paper-four-threats")
    + """
[fleet]
separation_km = 3.0

[[member]]
name = "lead"

[[member]]
name = "wing"
start = [-14, -11]
target = [14, 12]
"""
)


def positions(member, t):
    """Where a member is at time ``t`` (km, 3D over terrain), or None when not in the air."""
    times = np.asarray(member.time_s)
    if t < times[0] or t > times[-1]:
        return None
    km = member.cell_km
    xy = np.asarray(member.waypoints) * km
    z = np.asarray(member.altitudes_m) / 1e3 if member.altitudes_m is not None else 0 * xy[:, 0]
    pts = np.column_stack([xy, z])
    k = min(int(np.searchsorted(times, t, side="right")) - 1, len(times) - 2)
    f = 0.0 if times[k + 1] == times[k] else (t - times[k]) / (times[k + 1] - times[k])
    return pts[k] + f * (pts[k + 1] - pts[k])


def sampled_separation(result, step_s=0.05):
    """The least distance between two members in the air together, by sampling every
    ``step_s`` seconds: an upper bound on the exact least distance."""
    members = result.members
    end = max(m.time_s[-1] for m in members)
    least = math.inf
    for t in np.arange(0.0, end + step_s, step_s):
        at = [p for m in members if (p := positions(m, t)) is not None]
        for i in range(len(at)):
            for j in range(i + 1, len(at)):
                least = min(least, float(np.linalg.norm(at[i] - at[j])))
    return least


# the one-UAV planner each fleet planner is for a fleet of one (or members nothing couples)
ALONE = {"prioritised": "optimal", "cbs": "optimal", "colony": "aco"}


def test_a_fleet_of_one_is_todays_plan_for_every_fleet_planner():
    assert set(ALONE) == set(antroute.FLEET_PLANNERS)
    for planner in antroute.FLEET_PLANNERS:
        today = antroute.plan("paper-four-threats", ALONE[planner], seed=0)
        fleet = antroute.plan("paper-four-threats", planner, seed=0)
        assert isinstance(fleet, antroute.FleetResult)
        (one,) = fleet.members
        assert one.waypoints == today.waypoints
        assert one.length_km == today.length_km
        assert fleet.cost_km == today.length_km
        assert (fleet.min_separation_km, fleet.separation_violations) == (None, 0)


@pytest.mark.parametrize("planner", ["aco", "optimal", "astar", "theta-star"])
def test_members_planned_alone_keep_todays_routes(planner):
    fleet = antroute.plan(antroute.Scenario.from_toml(TWO, "two.toml"), planner, seed=3)
    lead = antroute.plan("paper-four-threats", planner, seed=3)
    assert fleet.members[0].waypoints == lead.waypoints
    assert fleet.planner == planner


def test_two_identical_uavs_without_separation_each_get_todays_route():
    text = antroute.preset_toml("paper-four-threats") + (
        '\n[[member]]\nname = "a"\n\n[[member]]\nname = "b"\n'
    )
    for planner in antroute.FLEET_PLANNERS:
        today = antroute.plan("paper-four-threats", ALONE[planner], seed=0)
        fleet = antroute.plan(antroute.Scenario.from_toml(text, "twins.toml"), planner, seed=0)
        assert [m.waypoints for m in fleet.members] == [today.waypoints] * 2
        assert fleet.min_separation_km == 0.0 and fleet.feasible


@pytest.mark.parametrize("planner", ["prioritised", "cbs", "colony"])
def test_the_fleet_planners_keep_the_separation_sampling_confirms(planner):
    fleet = antroute.plan(antroute.Scenario.from_toml(TWO, "two.toml"), planner)
    assert fleet.status == "found" and fleet.feasible
    assert fleet.separation_violations == 0
    assert fleet.min_separation_km >= 3.0 - 1e-9
    # the exact least distance is at most any sampled one, and sampling every 0.05 s (two
    # members at 1 km/s close by at most 0.1 km between samples) comes within 0.1 km of it
    sampled = sampled_separation(fleet)
    assert fleet.min_separation_km <= sampled + 1e-9
    assert sampled - fleet.min_separation_km <= 0.1


def test_members_planned_alone_break_the_separation_and_the_fleet_checker_says_so():
    fleet = antroute.plan(antroute.Scenario.from_toml(TWO, "two.toml"), "optimal")
    assert fleet.separation_violations == 1 and not fleet.feasible
    assert fleet.min_separation_km < 3.0
    assert fleet.min_separation_km <= sampled_separation(fleet) + 1e-9
    assert fleet.closest["members"] == ["lead", "wing"]


@pytest.mark.parametrize("seed", range(6))
def test_cbs_is_never_costlier_than_prioritised_on_generated_fleets(seed):
    scenario = generate_scenario(16, (2, 4), seed, members=3)
    cbs = antroute.plan(scenario, "cbs")
    prioritised = antroute.plan(scenario, "prioritised")
    assert prioritised.separation_violations == 0
    if cbs.termination is not None:
        # stopped at its node limit: the lower bound it proved is still below every fleet
        assert cbs.termination == "max_nodes" and cbs.lower_bound_km is not None
        if prioritised.cost_km is not None:
            assert cbs.lower_bound_km <= prioritised.cost_km + 1e-9
        return
    assert cbs.feasible and cbs.separation_violations == 0
    if prioritised.cost_km is not None:
        assert cbs.cost_km <= prioritised.cost_km + 1e-9


def test_every_member_time_is_its_departure_plus_its_route_over_its_speed():
    fleet = antroute.plan("fleet-four-threats", "prioritised")
    for m in fleet.members:
        assert m.time_s[0] == m.departure_s
        flown = (m.time_s[-1] - m.departure_s) * m.speed_kmh / 3600.0
        assert flown == pytest.approx(m.length_km, rel=1e-12)
        assert m.speed_kmh <= m.scenario_definition["uav"]["speed_kmh"]
    assert fleet.arrival_spread_s <= fleet.arrival_window_s + 1e-6
    assert fleet.arrival_violations == 0


def test_the_same_seed_gives_the_same_fleet():
    a = antroute.plan("fleet-four-threats", "prioritised", seed=5, orders=4)
    b = antroute.plan("fleet-four-threats", "prioritised", seed=5, orders=4)
    assert [m.waypoints for m in a.members] == [m.waypoints for m in b.members]


def test_plan_json_holds_the_fleet_and_its_members(tmp_path):
    out = tmp_path / "fleet.json"
    done = run_cli("plan", "fleet-four-threats", "--planner", "prioritised", "--json", str(out))
    assert done.returncode == 0, done.stderr
    data = json.loads(out.read_text())
    assert set(data) == {"fleet", "members"}
    assert [m["name"] for m in data["members"]] == ["lead", "wing-1", "wing-2", "wing-3"]
    assert data["fleet"]["separation_violations"] == 0
    assert "least separation" in done.stdout and "lead:" in done.stdout


def test_a_bad_member_is_refused_with_file_line_member_and_key(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(TWO.replace("start = [-14, -11]", "start = [-12, -8]"))
    done = run_cli("plan", str(path), "--planner", "prioritised")
    assert done.returncode == 2
    line = done.stderr.strip()
    assert line.startswith(f"antroute: error: {path}:")
    assert "member[1].start: [-12, -8] is inside the radar area of radar[3] (member wing)" in line


def test_an_unknown_fleet_planner_parameter_names_what_it_takes():
    with pytest.raises(antroute.ParameterError, match=r"`ants`.*takes order, orders"):
        antroute.plan("fleet-four-threats", "prioritised", ants=5)


def test_generate_members_writes_a_fleet_each_member_with_a_route(tmp_path):
    out = tmp_path / "g.toml"
    done = run_cli("generate", "--size", "24", "--seed", "2", "--members", "4", "--out", str(out))
    assert done.returncode == 0, done.stderr
    scenario = antroute.load_scenario(str(out))
    assert scenario.member_names == ["uav-1", "uav-2", "uav-3", "uav-4"]
    fleet = antroute.plan(scenario, "optimal")
    assert all(m.status == "found" and m.feasible for m in fleet.members)


@pytest.mark.parametrize(
    ("command", "said"),
    [
        (("fly", "fleet-four-threats", "--planner", "aco"), "`aco` plans one UAV; a fleet flies"),
        (("compare", "fleet-four-threats", "--seeds", "1"), "is a fleet ([[member]]); compare"),
        (("sweep", "fleet-four-threats", "--seeds", "1", "--out", "x.db"), "a sweep plans one UAV"),
    ],
)
def test_commands_of_one_uav_refuse_a_fleet_in_one_line(command, said, tmp_path):
    done = run_cli(*command, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and said in done.stderr


def test_animate_draws_the_fleet_in_time_and_refuses_one_uav(tmp_path):
    from PIL import Image

    out = tmp_path / "fleet.gif"
    done = run_cli("plan", "fleet-four-threats", "--planner", "prioritised", "--quiet",
                   "--animate", out)  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert Image.open(out).n_frames == 60
    one = run_cli("plan", "paper-four-threats", "--animate", tmp_path / "one.gif")
    assert one.returncode == 2
    assert "--animate draws a fleet in time" in one.stderr and not (tmp_path / "one.gif").exists()


def test_a_member_is_where_its_times_put_it_and_nowhere_before_it_leaves():
    from antroute.viz.flight import fleet_position_km

    fleet = antroute.plan("fleet-four-threats", "prioritised")
    wing = fleet.member("wing-2")
    assert fleet_position_km(wing, wing.departure_s - 1.0) is None
    km = wing.cell_km
    for k in (0, len(wing.time_s) // 2, len(wing.time_s) - 1):
        x, y = fleet_position_km(wing, wing.time_s[k])
        assert (x, y) == pytest.approx((wing.waypoints[k][0] * km, wing.waypoints[k][1] * km))
    assert fleet_position_km(wing, wing.time_s[-1] + 1.0) is None


def test_cbs_ends_at_its_time_limit_with_the_lower_bound_it_proved(tmp_path):
    out = tmp_path / "cbs.json"
    done = run_cli("plan", "fleet-four-threats", "--planner", "cbs", "--max-nodes", 1_000_000,
                   "--time-limit", 0.5, "--json", out)  # fmt: skip
    assert done.returncode == 1
    fleet = json.loads(out.read_text())["fleet"]
    assert fleet["termination"] == "time_limit" and fleet["cost_km"] is None
    prioritised = antroute.plan("fleet-four-threats", "prioritised")
    assert 0 < fleet["lower_bound_km"] <= prioritised.cost_km
    assert "stopped: time_limit; the fleet's cost is at least" in done.stdout


def test_export_measures_the_fleet_again_and_refuses_figures_that_were_changed(tmp_path):
    alone = antroute.plan(antroute.Scenario.from_toml(TWO, "two.toml"), "optimal")
    assert alone.separation_violations == 1
    data = alone.to_dict()
    data["fleet"]["separation_violations"] = 0  # a fleet in conflict made to look separated
    changed = tmp_path / "changed.json"
    changed.write_text(json.dumps(data))
    done = run_cli("export", changed, "--format", "kml", "--out", tmp_path / "f.kml",
                   "--geo-origin", "47.0,8.0")  # fmt: skip
    assert done.returncode == 2 and not (tmp_path / "f.kml").exists()
    assert "fleet.separation_violations: the file says 0, the fleet checker finds 1" in done.stderr
    # the file as planned is refused for its conflict, and exported when allowed, marked
    kept = tmp_path / "kept.json"
    kept.write_text(alone.to_json())
    refused = run_cli("export", kept, "--format", "kml", "--out", tmp_path / "k.kml",
                      "--geo-origin", "47.0,8.0")  # fmt: skip
    assert refused.returncode == 2
    assert "1 pairs of members closer than the separation" in refused.stderr
