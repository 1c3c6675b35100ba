"""Every result gives the time at each waypoint (``time_s``): the distance flown so far over the
UAV's speed, in 3D over terrain, so that a fleet can be timed and a mission read in seconds."""

import math

import pytest

import antroute


@pytest.mark.parametrize(
    ("preset", "planner"),
    [
        ("paper-four-threats", "optimal"),
        ("paper-four-threats", "theta-star"),
        ("terrain-ridge", "optimal"),
        ("terrain-ridge", "astar"),
    ],
)
def test_time_at_the_target_is_the_checked_length_over_the_speed(preset, planner):
    r = antroute.plan(preset, planner, seed=1)
    assert r.status == "found"
    speed = r.scenario_definition["uav"]["speed_kmh"]
    assert len(r.time_s) == len(r.waypoints)
    assert r.time_s[0] == 0.0
    assert all(b > a for a, b in zip(r.time_s, r.time_s[1:], strict=False))
    assert math.isclose(r.time_s[-1], r.length_km / speed * 3600.0, rel_tol=1e-12)


def test_a_result_without_a_route_has_no_times():
    r = antroute.plan("paper-four-threats", "optimal", time_limit_s=1e-9)
    assert (r.status, r.time_s) == ("no_path", [])
