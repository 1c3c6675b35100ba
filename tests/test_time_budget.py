"""One time budget for every planner (issue 30): every planner takes ``time_limit_s`` in the API
and ``--time-limit`` in the CLI; a search cut off by it says ``time_limit`` and is not
``unreachable``; an error about a parameter names the option the user typed."""

import json

import pytest
from cli_run import antroute

from antroute import _core, api

PRESET = "paper-four-threats"
#: The planners that keep the turn limit, or whose route happens to keep it on the preset: their
#: route there is feasible (astar and rrt break the turn limit there, with or without a limit).
FEASIBLE_THERE = ["aco", "optimal", "theta-star", "hybrid-astar", "rrt-star"]


@pytest.mark.parametrize("planner", list(_core.PLANNERS))
def test_every_planner_takes_time_limit_s_and_a_generous_one_changes_no_route(planner):
    free = api.plan(PRESET, planner, seed=1)
    timed = api.plan(PRESET, planner, seed=1, time_limit_s=3600)
    assert timed.status == "found"
    assert timed.waypoints == free.waypoints
    assert timed.termination == free.termination != "time_limit"
    assert timed.parameters["time_limit_s"] == 3600
    assert free.parameters["time_limit_s"] is None
    assert api.resolve_parameters(planner)["time_limit_s"] is None


@pytest.mark.parametrize("planner", list(_core.PLANNERS))
def test_every_planner_takes_the_time_limit_option_with_the_route_it_finds_without(planner):
    free = antroute("plan", PRESET, "--planner", planner, "--seed", 1, "--json", "-", "--quiet")
    timed = antroute(
        "plan", PRESET, "--planner", planner, "--seed", 1, "--time-limit", 60, "--json", "-"
    )
    assert timed.returncode == free.returncode, timed.stderr
    result, before = json.loads(timed.stdout), json.loads(free.stdout)
    assert result["status"] == "found"
    assert result["waypoints"] == before["waypoints"]
    assert result["parameters"]["time_limit_s"] == 60
    if planner in FEASIBLE_THERE:
        assert timed.returncode == 0 and result["feasible"], timed.stderr


def test_rrt_star_with_half_a_second_plans_as_the_issue_asked():
    done = antroute("plan", PRESET, "--planner", "rrt-star", "--time-limit", 0.5)
    assert done.returncode == 0, done.stderr
    assert "route feasible" in done.stdout


@pytest.mark.parametrize("planner", list(_core.PLANNERS))
def test_a_planner_cut_off_by_its_time_limit_says_time_limit_and_not_unreachable(planner):
    # far more work than a millisecond on any machine; only what holds however fast it ran is
    # asserted: finished, a route that keeps the planner's promise; else cut off, time_limit
    scenario = api.generate_scenario(512, (60, 60), seed=3)
    extra = {"iterations": 1_000_000} if planner in ("rrt", "rrt-star") else {}
    r = api.plan(scenario, planner, seed=1, time_limit_s=1e-3, **extra)
    assert not r.unreachable
    if r.termination == "time_limit":
        if planner not in ("aco", "rrt-star"):
            # a search's partial route is no route
            assert r.status == "no_path" and r.waypoints == []
        if r.status == "found":
            assert r.threat_violations == 0 and r.no_fly_violations == 0
    else:
        assert r.termination in (None, "max_iterations")
        assert r.status == "found" and r.threat_violations == 0 and r.no_fly_violations == 0
        guarantee = dict((name, g) for name, _, _, g in api.PLANNER_INFO)[planner]
        assert r.feasible or guarantee != "feasible"


def test_a_search_cut_off_says_so_in_the_summary_not_that_the_target_cannot_be_reached():
    # a time limit that passed before the search began (1e-9 s): cut off whatever the machine
    scenario = api.generate_scenario(256, (30, 30), seed=2)
    r = api.plan(scenario, "optimal", time_limit_s=1e-9)
    assert (r.status, r.termination, r.unreachable) == ("no_path", "time_limit", False)
    from antroute.cli.plan import _summary

    text = _summary(r)
    assert "cannot be reached" not in text
    assert "no route found within the time limit (--time-limit): the search was cut off" in text
    assert "  stopped at the time limit\n" in text


@pytest.mark.parametrize("planner", ["rrt-star", "astar", "optimal", "aco"])
def test_an_out_of_range_time_limit_is_refused_naming_the_option_in_the_cli(planner):
    done = antroute("plan", PRESET, "--planner", planner, "--time-limit", 0)
    assert done.returncode == 2
    assert done.stderr == (
        "antroute: error: --time-limit: must be a positive number of seconds up to 1e6, got 0\n"
    )


@pytest.mark.parametrize("planner", ["rrt-star", "astar", "optimal", "aco"])
def test_an_out_of_range_time_limit_is_refused_naming_time_limit_s_in_the_api(planner):
    with pytest.raises(_core.ParameterError) as e:
        api.plan(PRESET, planner, time_limit_s=2e6)
    assert str(e.value) == (
        "parameter `time_limit_s`: must be a positive number of seconds up to 1e6, got 2000000"
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--ants", 0], "--ants: must be a whole number from 1 to 100000, got 0"),
        # a LimitError on a parameter names the option too
        (["--ants", 1_000_000], "--ants: must be a whole number from 1 to 100000, got 1000000"),
        (
            ["--planner", "astar", "--ants", 3],
            "--ants: unknown key `ants` (allowed: time_limit_s)",
        ),
        (
            ["--planner", "rrt", "--max-steps", 3],
            "--max-steps: unknown key `max_steps` (allowed: iterations, step_cells, goal_bias, "
            "rewire_radius_cells, time_limit_s)",
        ),
        (
            ["--altitude-m", 300],
            "--altitude-m: planner `aco` chooses its altitudes over the 3D lattice",
        ),
    ],
)
def test_every_parameter_error_names_the_option_the_user_typed(args, message):
    done = antroute("plan", PRESET, *args)
    assert done.returncode == 2
    assert done.stderr.startswith(f"antroute: error: {message}"), done.stderr
    assert "parameter `" not in done.stderr and done.stderr.count("\n") == 1


def test_the_flight_time_limit_is_refused_naming_the_option():
    done = antroute("fly", PRESET, "--time-limit", -1)
    assert done.returncode == 2
    assert done.stderr.startswith("antroute: error: --time-limit: must be a positive number"), (
        done.stderr
    )


def test_compare_gives_every_planner_the_same_time_limit_and_names_the_option_when_refused():
    done = antroute(
        "compare", PRESET, "--planners", "optimal,astar,rrt-star", "--seeds", 1,
        "--time-limit", 60, "--json", "-",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    rows = {s["planner"]: s for s in json.loads(done.stdout)["planners"]}
    assert set(rows) == {"optimal", "astar", "rrt-star"}
    assert all(row["found"] == row["runs"] == 1 for row in rows.values())
    bad = antroute("compare", PRESET, "--planners", "optimal,astar", "--time-limit", -1)
    assert bad.returncode == 2
    assert bad.stderr == (
        "antroute: error: --time-limit: must be a positive number of seconds up to 1e6, got -1\n"
    )
