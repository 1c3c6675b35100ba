"""Figures of routes over terrain: the map with the radar areas at an altitude, the vertical
profile, the 3D view, and the CLI's --plot / --plot3d."""

import json
import subprocess
import sys

import numpy as np
import pytest

import antroute
from antroute.api.dem import bilinear
from antroute.viz.terrain import plot_3d, plot_terrain_result, radar_area_at, track


def test_bilinear_matches_the_grid_and_interpolates_between_points():
    grid = np.array([[0.0, 10.0], [100.0, 110.0]])  # row 0 south
    assert bilinear(grid, np.array([0.0, 1.0, 0.5]), np.array([0.0, 1.0, 0.5])).tolist() == [
        0.0,
        110.0,
        55.0,
    ]
    # beyond the grid the edge values continue, as the core's terrain does
    assert bilinear(grid, np.array([5.0]), np.array([-3.0])).tolist() == [10.0]
    with_inf = np.array([[0.0, np.inf], [0.0, 0.0]])
    assert bilinear(with_inf, np.array([0.5]), np.array([0.5]))[0] == np.inf


def test_track_samples_every_leg_and_measures_the_distance_flown():
    t = track([[0, 0], [3, 4], [3, 5]], per_cell=2)
    assert t[0].tolist() == [0, 0, 0]
    assert t[-1].tolist() == [3, 5, 6]
    assert np.all(np.diff(t[:, 2]) <= 0.5 + 1e-12)


def test_the_radar_area_at_an_altitude_is_the_slant_range_above_the_masking_altitude():
    # flat ground at 0 m, one radar at the map's centre, nothing masks it: the area at 0 m is the
    # disc of its radius less the antenna's height; at an altitude above the radius, nothing
    scenario = {
        "map": {"cells": [21, 21], "cell_km": 1.0, "origin": [-10, -10]},
        "radar": [{"center": [0, 0], "radius": 5, "height_m": 0}],
    }
    ground = np.zeros((21, 21))
    masks = np.zeros((1, 21, 21))
    area = radar_area_at(scenario, ground, masks, 0, 0.0)
    jj, ii = np.mgrid[0:21, 0:21]
    assert np.array_equal(area, np.hypot(ii - 10, jj - 10) <= 5)
    assert not radar_area_at(scenario, ground, masks, 0, 6000.0).any()
    # a masking altitude of 500 m everywhere hides the UAV at 400 m, not at 600 m
    masks[:] = 500.0
    assert not radar_area_at(scenario, ground, masks, 0, 400.0).any()
    assert radar_area_at(scenario, ground, masks, 0, 600.0).sum() > 50


@pytest.fixture(scope="module")
def valley():
    return antroute.plan("terrain-valley-radar", planner="optimal")


def test_a_terrain_route_is_drawn_over_its_terrain_with_its_profile(valley, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    s = valley.source_scenario
    ground, masks = s.ground_heights(), s.masking_altitudes()
    assert ground.shape == (48, 48) and masks.shape == (1, 48, 48)
    fig = plot_terrain_result(valley, None, ground, masks)
    axes = [a for a in fig.axes if a.get_label() != "<colorbar>"]
    map_ax, profile = axes[0], axes[1]
    assert "feasible" in map_ax.get_title()
    route = next(line for line in profile.get_lines() if line.get_label() == "route")
    # the profile flies the result's own altitudes
    assert list(route.get_ydata()) == pytest.approx(valley.altitudes_m)
    # against the distance flown over the ground (length_km is the 3D length)
    pts = np.asarray(valley.waypoints_km)
    horizontal = float(np.sum(np.hypot(*np.diff(pts, axis=0).T)))
    assert route.get_xdata()[-1] == pytest.approx(horizontal, rel=1e-9)
    assert horizontal < valley.length_km
    radar = [line for line in profile.get_lines() if line.get_label().startswith("radar 0")]
    assert radar, "the radar's masking altitude is drawn where it reaches the track"
    out = tmp_path / "valley.png"
    plot_3d(valley, out, ground)
    assert out.stat().st_size > 10_000


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *args], capture_output=True, text=True
    )


def test_the_cli_draws_terrain_plots_and_refuses_plot3d_without_terrain(tmp_path):
    flat, deep = tmp_path / "flat.png", tmp_path / "deep.png"
    out = run("plan", "terrain-valley-radar", "--planner", "optimal", "--plot", str(flat),
              "--plot3d", str(deep))  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert flat.stat().st_size > 10_000 and deep.stat().st_size > 10_000
    out = run("plan", "paper-four-threats", "--planner", "optimal", "--plot3d", str(deep))
    assert out.returncode == 2
    assert f"{deep}: --plot3d draws routes over terrain; the scenario has no [terrain]" in (
        out.stderr
    )


def test_the_flat_model_drops_the_terrain_and_its_route_is_measured_in_3d():
    from antroute.experiments.reproduce_terrain import flat_model, shares

    s = antroute.load_scenario("terrain-valley-radar")
    flat = flat_model(s)
    d = json.loads(flat.to_json())
    assert "terrain" not in d and all("height_m" not in r for r in d["radar"])
    r = antroute.plan(flat, planner="optimal")
    # the flat route keeps out of the 2D circle; the terrain route flies into it, hidden
    inside, hidden = shares(s, r.waypoints, [2000.0] * len(r.waypoints))
    assert inside == 0.0 and hidden == 0.0
    deep = antroute.plan(s, planner="optimal")
    inside, hidden = shares(s, deep.waypoints, deep.altitudes_m)
    assert inside > 0.2 and hidden == pytest.approx(inside)
    assert deep.masked_crossings == 1


def test_generate_terrain_writes_a_3d_scenario_with_a_proven_route(tmp_path):
    out = tmp_path / "g.toml"
    r = run("generate", "--terrain", "--size", "32", "--threats", "2..4", "--seed", "5",
            "--out", str(out))  # fmt: skip
    assert r.returncode == 0, r.stderr
    s = antroute.load_scenario(out)
    assert json.loads(s.to_json())["terrain"]["peak"]
    plan = antroute.plan(s, planner="optimal")
    assert plan.feasible and plan.altitudes_m and min(plan.agl_m) >= 100 - 1e-6
    assert antroute.generate_scenario(32, (2, 4), 5, terrain=True) == s
    bad = run("generate", "--terrain", "--size", "300")
    assert bad.returncode == 2
    assert "--size: with terrain must be in [8, 256], got 300" in bad.stderr
