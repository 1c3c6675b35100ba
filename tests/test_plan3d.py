"""Planning over terrain (issue 16) from Python and the CLI: `optimal` on a terrain preset plans
in 3D, its result carries the 3D fields the checker measured, the 2D planners fly level there, the
binding checker agrees from the JSON definition alone, and the ground and masking surfaces come
out for plots."""

import json
import subprocess
import sys

import numpy as np
import pytest

import antroute
from antroute import _core, load_scenario

THREE_D_FIELDS = (
    "altitudes_m",
    "agl_m",
    "min_agl_m",
    "mean_agl_m",
    "masked_crossings",
    "clearance_violations",
    "climb_violations",
    "ceiling_violations",
)


def cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)], capture_output=True, text=True
    )


@pytest.fixture(scope="module")
def valley():
    return antroute.plan("terrain-valley-radar", planner="optimal")


def test_optimal_over_terrain_is_a_feasible_3d_route_with_every_field(valley):
    r = valley
    assert r.status == "found" and r.feasible
    n = len(r.waypoints)
    assert len(r.altitudes_m) == n and len(r.agl_m) == n
    assert r.clearance_violations == r.climb_violations == r.ceiling_violations == 0
    assert r.threat_violations == r.turn_violations == r.no_fly_violations == 0
    # the valley's radar is passed inside its 2D circle, where the rim hides the route
    assert r.masked_crossings == 1
    assert r.min_agl_m >= 100.0 - 1e-6  # the preset's min_clearance_m
    assert r.min_agl_m <= r.mean_agl_m
    ground = load_scenario("terrain-valley-radar").ground_heights()
    # each waypoint's AGL is its altitude over the ground at its grid point
    for (x, y), z, agl in zip(r.waypoints, r.altitudes_m, r.agl_m, strict=True):
        assert agl == pytest.approx(z - ground[int(y) + 24, int(x) + 24], abs=1e-3)
    assert all(z <= 1800.0 for z in r.altitudes_m)  # the preset's ceiling_m
    for key in THREE_D_FIELDS:
        assert key in r.to_dict()


def test_a_2d_result_has_none_of_the_3d_fields():
    r = antroute.plan("paper-four-threats", planner="optimal")
    for key in THREE_D_FIELDS:
        assert key not in r.to_dict()
        assert getattr(r, key) is None


def test_the_same_seed_gives_the_same_3d_route(valley):
    again = antroute.plan("terrain-valley-radar", planner="optimal", seed=7)
    assert again.waypoints == valley.waypoints
    assert again.altitudes_m == valley.altitudes_m


def test_the_binding_checker_agrees_from_the_json_definition_alone(valley):
    data = json.loads(valley.to_json())
    scenario = _core.Scenario.from_json(json.dumps(data["scenario_definition"]))
    points = [tuple(p) for p in data["waypoints"]]
    checked = _core.check_route(scenario, points, data["altitudes_m"])
    assert checked["feasible"] is True
    assert checked["violations"] == []
    for key in ("masked_crossings", "min_agl_m", "mean_agl_m", "agl_m", "climb_violations"):
        assert checked[key] == pytest.approx(data[key]), key
    assert checked["length_km"] == pytest.approx(data["length_km"])
    for key in ("detection", "detection_by_radar", "detection_scans"):
        assert checked[key] == data[key], key
    # the same track 300 m lower breaks the clearance, and the checker says how often
    low = [z - 300.0 for z in data["altitudes_m"]]
    checked = _core.check_route(scenario, points, low)
    assert checked["feasible"] is False
    assert checked["clearance_violations"] > 0
    assert any(v["constraint"] == "clearance" for v in checked["violations"])
    # a terrain route needs its altitudes; a flat one has none
    with pytest.raises(antroute.ParameterError, match="needs its altitudes_m, one per waypoint"):
        _core.check_route(scenario, points)
    flat = load_scenario("paper-four-threats")
    with pytest.raises(antroute.ParameterError, match="has no \\[terrain\\]"):
        _core.check_route(flat, [(0.0, 0.0)], [100.0])


def test_certify_of_a_3d_run_is_the_3d_optimum(valley):
    r = antroute.plan("terrain-valley-radar", planner="optimal", certify=True)
    assert r.optimal_status == "found"
    assert r.optimal_length_km == pytest.approx(valley.length_km)
    assert r.optimality_gap == pytest.approx(0.0, abs=1e-12)


LEVEL_PLANNERS = ("astar", "theta-star", "hybrid-astar", "rrt", "rrt-star")
# what a heading-free planner does not promise
HEADING_FREE = ("turn", "start_heading")


def assert_level(r, altitude):
    """A level route the 3D checker accepts: every 3D constraint kept (the turn limit aside for
    the heading-free planners), every waypoint at `altitude`."""
    assert r.status == "found", r.planner
    assert r.altitudes_m == [altitude] * len(r.waypoints), r.planner
    assert r.clearance_violations == r.climb_violations == r.ceiling_violations == 0, r.planner
    assert r.threat_violations == r.no_fly_violations == r.bounds_violations == 0, r.planner
    assert r.min_agl_m >= 100.0 - 1e-6, r.planner
    assert r.parameters["altitude_m"] == altitude
    if r.planner == "hybrid-astar":
        assert r.feasible


@pytest.mark.parametrize("preset", ["terrain-valley-radar", "terrain-ridge", "terrain-jacksboro"])
def test_the_2d_planners_fly_level_over_every_terrain_preset_and_the_checker_agrees(preset):
    s = load_scenario(preset)
    ground = s.ground_heights()
    default = None
    for name in LEVEL_PLANNERS:
        r = antroute.plan(s, planner=name)
        default = r.altitudes_m[0] if default is None else default
        assert_level(r, default)
        # the binding checker, from the JSON definition alone, agrees
        data = json.loads(r.to_json())
        scenario = _core.Scenario.from_json(json.dumps(data["scenario_definition"]))
        points = [tuple(p) for p in data["waypoints"]]
        checked = _core.check_route(scenario, points, data["altitudes_m"])
        assert checked["clearance_violations"] == checked["ceiling_violations"] == 0
        assert not [v for v in checked["violations"] if v["constraint"] not in HEADING_FREE], name
    # the default: the lowest 50/100 m layer clear of all terrain plus the clearance
    step = {"terrain-ridge": 100.0}.get(preset, 50.0)
    assert ground.max() + 100.0 <= default + 1e-3 < ground.max() + 100.0 + step


def test_below_the_default_altitude_the_level_route_detours_or_there_is_none():
    high = antroute.plan("terrain-ridge", planner="theta-star")
    low = antroute.plan("terrain-ridge", planner="theta-star", altitude_m=300.0)
    assert_level(low, 300.0)
    # the ridge is an obstacle at 300 m: the route goes round its end, near the map's edge
    assert max(abs(y) for _, y in low.waypoints) > 18.0
    assert low.length_km > high.length_km
    # 120 m is below the ground (50 m) plus the clearance everywhere: no route, not an error
    for name in LEVEL_PLANNERS:
        r = antroute.plan("terrain-ridge", planner=name, altitude_m=120.0)
        assert r.status == "no_path" and r.waypoints == [], name
    with pytest.raises(antroute.ParameterError) as info:
        antroute.plan("terrain-ridge", planner="astar", altitude_m=2500.0)
    assert str(info.value) == (
        "parameter `altitude_m`: 2500 m is above the ceiling of scenario `terrain-ridge`, 2000 m "
        "(uav.ceiling_m): use an altitude at most the ceiling"
    )


def test_ground_heights_and_masking_altitudes_for_plots():
    s = load_scenario("terrain-valley-radar")
    ground = s.ground_heights()
    assert ground.dtype == np.float64 and ground.shape == (48, 48)
    # base_m 100 at the corners, the rim's eq. 9 peaks (800 m) near [5, 0]: row 24, column 29
    assert ground[0, 0] == pytest.approx(100.0, abs=1e-3)
    assert ground[24, 29] > 800.0
    masks = s.masking_altitudes()
    assert masks.dtype == np.float64 and masks.shape == (1, 48, 48)
    # the radar sees its own valley floor, not the ground behind the rim, nothing beyond reach
    assert masks[0, 24, 24] == pytest.approx(ground[24, 24], abs=1e-3)
    assert masks[0, 24, 32] > ground[24, 32] + 50.0
    assert np.isinf(masks[0, 0, 0])
    assert load_scenario("paper-four-threats").ground_heights() is None
    assert load_scenario("paper-four-threats").masking_altitudes() is None


def test_cli_plans_in_3d_writes_the_json_and_prints_the_3d_summary(tmp_path):
    out = tmp_path / "r.json"
    done = cli("plan", "terrain-valley-radar", "--planner", "optimal", "--json", out)
    assert done.returncode == 0, done.stderr
    data = json.loads(out.read_text())
    assert data["feasible"] is True
    assert len(data["altitudes_m"]) == len(data["waypoints"])
    assert data["masked_crossings"] == 1
    line = next(x for x in done.stdout.splitlines() if x.strip().startswith("in 3D:"))
    assert f"min AGL {data['min_agl_m']:.0f} m" in line
    assert "1 masked crossings" in line
    assert "0 clearance, 0 climb, 0 ceiling" in line
    # the route passes inside the radar's 2D circle, hidden: the summary says whose clearance
    first = next(x for x in done.stdout.splitlines() if x.strip().startswith("violations:"))
    assert f"min clearance of the 2D circles {data['min_clearance_km']:.2f} km" in first
    assert data["min_clearance_km"] < 0
    # a 2D planner over terrain flies level: --altitude-m sets it, and too low is no route
    done = cli(
        "plan", "terrain-ridge", "--planner", "hybrid-astar", "--altitude-m", 300, "--json", out
    )
    assert done.returncode == 0, done.stderr
    data = json.loads(out.read_text())
    assert set(data["altitudes_m"]) == {300.0}
    assert "  flown level at 300 m above sea level (altitude_m)" in done.stdout
    assert "0 clearance, 0 climb, 0 ceiling" in done.stdout
    done = cli("plan", "terrain-ridge", "--planner", "astar", "--altitude-m", 120)
    assert done.returncode == 1, done.stderr
    done = cli("plan", "terrain-ridge", "--planner", "astar", "--altitude-m", 2500)
    assert done.returncode == 2
    assert "--altitude-m: 2500 m is above the ceiling" in done.stderr


def test_the_colony_plans_in_3d_same_seed_same_route_and_the_checker_agrees():
    kwargs = {"planner": "aco", "seed": 3, "ants": 20, "iterations": 40}
    r = antroute.plan("terrain-valley-radar", **kwargs)
    assert r.feasible and r.parameters["delta"] == 1.0
    assert len(r.altitudes_m) == len(r.waypoints)
    again = antroute.plan("terrain-valley-radar", **kwargs)
    assert (again.waypoints, again.altitudes_m) == (r.waypoints, r.altitudes_m)
    data = json.loads(r.to_json())
    scenario = _core.Scenario.from_json(json.dumps(data["scenario_definition"]))
    points = [tuple(p) for p in data["waypoints"]]
    checked = _core.check_route(scenario, points, data["altitudes_m"])
    assert checked["feasible"] is True
    assert checked["length_km"] == pytest.approx(r.length_km)
    with pytest.raises(antroute.ParameterError, match='use radar = "forbid"'):
        antroute.plan("terrain-valley-radar", planner="aco", radar="weigh", iterations=1)


def test_the_colony_reaches_the_target_over_real_terrain_along_the_3d_distance_field():
    # with the straight 3D distance as eta no ant reached the target on seed 0: low layers over
    # the Jacksboro DEM lead nowhere; the 3D distance field gives them no visibility
    best = antroute.plan("terrain-jacksboro", planner="optimal").length_km
    r = antroute.plan("terrain-jacksboro", planner="aco", seed=0)
    assert r.status == "found" and r.feasible
    assert r.length_km <= best * 1.03
    # and the colony's own route (before the local improvement) arrived too
    assert r.colony_length_cells is not None


def test_over_terrain_the_detection_is_masked_the_valley_route_is_not_detected():
    """The valley route is hidden from its radar by the valley's rim: the 3D checker's
    detection is 0, where the same route over the same ground without the rim is detected."""
    r = antroute.plan("terrain-valley-radar", planner="optimal")
    assert r.detection == 0.0 and r.detection_by_radar == [0.0] and r.detection_scans == 0.0
    no_rim = antroute.preset_toml("terrain-valley-radar").split("[[terrain.peak]]")[0]
    scenario = _core.Scenario.from_toml(no_rim, "no-rim.toml")
    checked = _core.check_route(scenario, [tuple(w) for w in r.waypoints], r.altitudes_m)
    assert checked["detection"] > 0.01
