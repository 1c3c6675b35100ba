"""The fleet's colony (`colony`: one ant colony per member, coupled by a reservation mask) from
the CLI and the Python API: it keeps the separation (checked again here by dense sampling),
cbs is never costlier, a fleet of one is today's aco, the same seed gives the same fleet, and
its parameters are aco's plus the fleet's, refused by name."""

from __future__ import annotations

import json

import pytest
from cli_run import antroute as run_cli
from test_fleet import sampled_separation

import antroute
from antroute.api import generate_scenario


def test_plan_colony_of_the_fleet_preset_exits_0_feasible_with_its_json(tmp_path):
    out = tmp_path / "fleet.json"
    done = run_cli("plan", "fleet-four-threats", "--planner", "colony", "--ants", "20",
                   "--iterations", "40", "--json", out)  # fmt: skip
    assert done.returncode == 0, done.stderr
    data = json.loads(out.read_text())
    assert set(data) == {"fleet", "members"}
    fleet = data["fleet"]
    assert fleet["planner"] == "colony" and fleet["feasible"]
    assert fleet["separation_violations"] == 0 and fleet["min_separation_km"] >= 3.0
    assert fleet["parameters"]["ants"] == 20 and fleet["parameters"]["improve"] is True
    assert [m["name"] for m in data["members"]] == ["lead", "wing-1", "wing-2", "wing-3"]
    assert "fleet feasible" in done.stdout


@pytest.mark.parametrize("seed", range(4))
def test_cbs_is_never_costlier_than_the_colony_and_sampling_confirms_its_separation(seed):
    scenario = generate_scenario(16, (2, 4), seed, members=3)
    colony = antroute.plan(scenario, "colony", seed=seed, ants=10, iterations=20)
    assert colony.feasible and colony.separation_violations == 0
    separation = scenario.to_dict()["fleet"]["separation_km"]
    assert sampled_separation(colony) >= separation - 1e-9
    cbs = antroute.plan(scenario, "cbs")
    bound = cbs.cost_km if cbs.termination is None else cbs.lower_bound_km
    assert bound <= colony.cost_km + 1e-9


def test_a_fleet_of_one_is_todays_aco_route_for_the_same_seed():
    for seed in (0, 9):
        today = antroute.plan("paper-four-threats", "aco", seed=seed, ants=10, iterations=20)
        fleet = antroute.plan("paper-four-threats", "colony", seed=seed, ants=10, iterations=20)
        assert fleet.members[0].waypoints == today.waypoints


def test_the_same_seed_gives_the_same_fleet_on_one_and_two_threads():
    plans = [
        antroute.plan("fleet-four-threats", "colony", seed=4, ants=10, iterations=20, threads=t)
        for t in (1, 2)
    ]
    assert [m.waypoints for m in plans[0].members] == [m.waypoints for m in plans[1].members]


@pytest.mark.parametrize("seed", [0, 1])
def test_without_improvement_the_colonies_and_their_repair_still_keep_the_separation(seed):
    fleet = antroute.plan(
        "fleet-four-threats", "colony", seed=seed, ants=10, iterations=20, improve=False
    )
    assert fleet.separation_violations == 0 and fleet.min_separation_km >= 3.0
    assert fleet.parameters["improve"] is False
    # a small colony's routes may change with the retimed speeds each time: a window missed
    # so is said, never silent
    if fleet.arrival_violations:
        assert not fleet.feasible
        assert fleet.warnings == [
            f"the arrival window of 10 s is missed by {fleet.arrival_spread_s - 10:.1f} s: "
            "planner `colony`'s routes changed with the speeds in each of 4 rounds of retiming "
            "(plan with more iterations, or with cbs or prioritised, whose routes do not change)"
        ]
    else:
        assert fleet.feasible


def test_a_parameter_the_colony_does_not_take_is_refused_by_name():
    with pytest.raises(antroute.ParameterError, match=r"parameter `orders`: unknown key"):
        antroute.plan("fleet-four-threats", "colony", orders=3)
    with pytest.raises(antroute.ParameterError, match=r"parameter `improve`: must be true or"):
        antroute.plan("fleet-four-threats", "colony", improve=3)
    done = run_cli("plan", "fleet-four-threats", "--planner", "colony", "--walk", "wander")
    assert done.returncode == 2
    assert done.stderr.strip() == (
        "antroute: error: --walk: the fleet's colony walks \"tabu\" (a wander walk's "
        "route is not a timed route until its loops are cut)"
    )
