"""OMPL's planners as baselines: over a Dubins space of R_min, measured by antroute's own
independent checker, never shorter than the continuous lower bound, refused by name where they
do not apply, and absent with one line saying why where OMPL's wheel is missing."""

from __future__ import annotations

import builtins
import json

import pytest

import antroute
from antroute import _core, ompl_planners
from antroute.compare import compare

pytest.importorskip("ompl")


@pytest.mark.parametrize("planner", ompl_planners.PLANNERS)
def test_ompl_planner_route_is_feasible_and_no_shorter_than_the_continuous_bound(planner):
    r = antroute.plan("paper-four-threats", planner, seed=1, time_limit_s=0.5)
    assert r.status == "found" and r.feasible
    # the route is what the independent checker measured
    again = json.loads(_core.check_route(r.source_scenario, [tuple(w) for w in r.waypoints]))
    assert again["feasible"] and again["length_km"] == pytest.approx(r.length_km)
    bound = antroute.plan("paper-four-threats", "optimal", trajectory=True).bound_length_km
    assert r.length_km >= bound * (1 - 1e-9)
    assert r.waypoints[0] == [-11, -14] and r.waypoints[-1] == [11, 15]


def test_ompl_respects_the_start_heading_range_of_the_scenario():
    r = antroute.plan("paper-four-threats", "ompl:bitstar", seed=2, time_limit_s=0.3)
    first = r.headings_deg[0] % 360
    assert 0 - 1e-6 <= first <= 90 + 1e-6  # the presets' range: 0 to 90 deg


def test_ompl_parameter_that_does_not_apply_is_refused_by_name():
    with pytest.raises(antroute.ParameterError) as e:
        antroute.plan("paper-four-threats", "ompl:rrtstar", iterations=5)
    assert str(e.value) == (
        "parameter `iterations`: unknown key `iterations` for ompl:rrtstar (allowed: "
        "time_limit_s, resolution_km, headings)"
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
    r = antroute.plan(antroute.Scenario.from_toml(toml), "ompl:bitstar", seed=1, time_limit_s=0.3)
    assert r.status == "found" and r.feasible and r.no_fly_violations == 0
