"""OMPL's planners as baselines: over a Dubins space of R_min, measured by antroute's own
independent checker, never shorter than the continuous lower bound, refused by name where they
do not apply, and absent with one line saying why where OMPL's wheel is missing."""

from __future__ import annotations

import builtins

import pytest

import antroute
from antroute import _core
from antroute.api import ompl_planners
from antroute.experiments.compare import compare

pytest.importorskip("ompl")


# an iteration budget (with a time limit far beyond it) makes a run the same on any machine
BUDGET = {"ompl:rrtstar": 600, "ompl:informed-rrtstar": 600, "ompl:bitstar": 300}


@pytest.mark.parametrize("planner", ompl_planners.PLANNERS)
def test_ompl_planner_route_is_feasible_and_no_shorter_than_the_continuous_bound(planner):
    r = antroute.plan("paper-four-threats", planner, seed=1, iterations=BUDGET[planner],
                      time_limit_s=600)  # fmt: skip
    assert r.termination == "max_iterations" and r.iterations == BUDGET[planner]
    assert r.status == "found" and r.feasible
    # the route is what the independent checker measured
    again = _core.check_route(r.source_scenario, [tuple(w) for w in r.waypoints])
    assert again["feasible"] and again["length_km"] == pytest.approx(r.length_km)
    bound = antroute.plan("paper-four-threats", "optimal", trajectory=True).bound_length_km
    assert r.length_km >= bound * (1 - 1e-9)
    assert r.waypoints[0] == [-11, -14] and r.waypoints[-1] == [11, 15]


@pytest.mark.parametrize("planner", ompl_planners.PLANNERS)
def test_ompl_with_an_iteration_budget_gives_the_same_route_for_the_same_seed(planner):
    runs = [antroute.plan("paper-two-adjusted", planner, seed=4, iterations=BUDGET[planner],
                          time_limit_s=600).waypoints for _ in range(2)]  # fmt: skip
    assert runs[0] and runs[0] == runs[1]


def test_ompl_routes_never_repeat_a_point_nor_leave_the_start_heading_range():
    # Informed RRT* ended its path with the goal twice (a leg of length 0, which has no heading
    # and read as a turn), and a start state at the range's end gave a first chord just outside
    for seed in range(1, 6):
        r = antroute.plan("paper-four-threats", "ompl:informed-rrtstar", seed=seed,
                          iterations=600, time_limit_s=600)  # fmt: skip
        legs = zip(r.waypoints_km, r.waypoints_km[1:], strict=False)
        assert all(a != b for a, b in legs)
        first = r.headings_deg[0] % 360
        assert 0 <= first <= 90  # the presets' range: 0 to 90 deg
        assert r.feasible


def test_ompl_parameter_that_does_not_apply_is_refused_by_name():
    with pytest.raises(antroute.ParameterError) as e:
        antroute.plan("paper-four-threats", "ompl:rrtstar", ants=5)
    assert str(e.value) == (
        "parameter `ants`: unknown key `ants` for ompl:rrtstar (allowed: "
        "time_limit_s, iterations, resolution_km, headings)"
    )
    with pytest.raises(antroute.ParameterError, match="parameter `time_limit_s`: must be a number"):
        antroute.plan("paper-four-threats", "ompl:rrtstar", time_limit_s=0)
    with pytest.raises(antroute.ParameterError, match="parameter `trajectory`"):
        antroute.plan("paper-four-threats", "ompl:rrtstar", trajectory=True)


def test_ompl_over_terrain_is_refused_naming_the_planners_that_plan_there():
    with pytest.raises(antroute.ParameterError, match=r"ompl:bitstar plans in 2D; the scenario"):
        antroute.plan("terrain-ridge", "ompl:bitstar", time_limit_s=0.1)


def test_compare_puts_ompl_beside_the_colony_and_the_certificate():
    c = compare("paper-two-adjusted", ["optimal", "ompl:bitstar"], seeds=2,
                parameters={"ompl:bitstar": {"time_limit_s": 0.2}})  # fmt: skip
    names = [s.planner for s in c.summaries]
    assert names == ["optimal", "ompl:bitstar"]
    assert c.summaries[1].to_dict()["runs"] == 2


def test_without_the_wheel_the_planners_say_why_in_one_line(monkeypatch):
    real = builtins.__import__

    def no_ompl(name, *args, **kwargs):
        if name.startswith("ompl"):
            raise ImportError("No module named 'ompl'")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ompl)
    with pytest.raises(antroute.ParameterError) as e:
        antroute.plan("paper-four-threats", "ompl:bitstar")
    assert str(e.value) == (
        "parameter `planner`: ompl:bitstar: OMPL's Python wheel is not installed (No module "
        "named 'ompl'); pip install 'antroute[ompl]' adds ompl:rrtstar, ompl:informed-rrtstar "
        "and ompl:bitstar"
    )


def test_ompl_goes_round_a_no_fly_zone_and_the_checker_agrees():
    toml = antroute.preset_toml("paper-threat-free") + (
        "\n[[no_fly]]\npolygon = [[-2, -4], [4, -4], [4, 3], [-2, 3]]\n"
    )
    r = antroute.plan(antroute.Scenario.from_toml(toml), "ompl:bitstar", seed=1, iterations=300,
                      time_limit_s=600)  # fmt: skip
    assert r.status == "found" and r.feasible and r.no_fly_violations == 0


@pytest.mark.parametrize("status", ["found", "no_path"])
def test_an_ompl_result_has_exactly_the_fields_of_the_cores_results(status):
    # the same keys as a core planner's result: every always-present field, no key of its own
    names = {name for name, _ in _core.RESULT_FIELDS}
    always = {name for name, optional in _core.RESULT_FIELDS if not optional}
    scenario = "paper-four-threats"
    if status == "no_path":  # a wall across the whole map between the start and the target
        toml = antroute.preset_toml("paper-threat-free") + (
            "\n[[no_fly]]\npolygon = [[-20, 0], [20, 0], [20, 2], [-20, 2]]\n"
        )
        scenario = antroute.Scenario.from_toml(toml)
    r = antroute.plan(scenario, "ompl:bitstar", seed=1, iterations=300, time_limit_s=600)
    keys = set(r.to_dict())
    assert r.status == status
    assert always <= keys and keys <= names
