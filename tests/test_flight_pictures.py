"""The pictures of a flight and of a route over terrain (issue 30, "Flight pictures"), asserted
on matplotlib's objects: the animation's first frame draws the route planned ahead, its legend
names the pop-up and the routes before and after the replan; with JSBSim the lattice route is
labelled so and the trajectory JSBSim followed is drawn; a terrain flight shows each radar's
area at the flight's altitude with every label inside the canvas; the terrain colour scale
spans the ground's own range; the profile shows a masking altitude finite at isolated samples;
the 3D view has its start and target."""

import json

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt

import antroute
from antroute.flight import fly, parse_pop_up
from antroute.viz.flight import flight_animation, plot_flight
from antroute.viz.terrain import draw_profile, plot_3d, plot_terrain_result

POP_UP = "at_km=40,center=2,3,radius=3"


@pytest.fixture(scope="module")
def replanned():
    """paper-four-threats flown with the README's pop-up (3 km cells): replanned at 49.8 km."""
    out = fly("paper-four-threats", [parse_pop_up(POP_UP)], planner="optimal")
    assert out["flight"]["events"][0]["status"] == "replanned"
    return out


def _line(ax, label):
    return next(line for line in ax.get_lines() if line.get_label() == label)


@pytest.mark.parametrize("given", [True, False], ids=["planned-given", "planned-from-report"])
def test_the_first_frame_of_the_animation_draws_the_route_planned_ahead(replanned, given):
    flight = replanned["flight"]
    km = replanned["scenario_definition"]["map"]["cell_km"]
    cells = replanned["planned_waypoints"]
    planned = np.asarray(cells, dtype=float) * km
    fig, frame = flight_animation(flight, "paper-four-threats", planned=cells if given else None)
    ax = fig.axes[0]
    frame(0)
    ahead = _line(ax, "route planned ahead")
    assert ahead.get_visible()
    assert np.allclose(ahead.get_xydata(), planned)
    # frame 19 of 60 (36.9 of 114.6 km), before the pop-up is known: the rest of the route
    # planned before take-off, from where the UAV is
    frame(19)
    uav = _line(ax, "UAV").get_xydata()[0]
    rest = ahead.get_xydata()
    assert np.allclose(rest[0], uav)
    assert np.allclose(rest[1:], planned[len(planned) - len(rest) + 1 :])
    # frame 40 (77.7 km), after the replan: the rest of the replanned route
    frame(40)
    after = np.asarray(flight["events"][0]["route_after"], dtype=float) * km
    rest = ahead.get_xydata()
    assert np.allclose(rest[0], _line(ax, "UAV").get_xydata()[0])
    assert np.allclose(rest[1:], after[len(after) - len(rest) + 1 :])
    plt.close(fig)


def test_the_animation_legend_names_the_pop_up_and_the_routes_before_and_after_the_replan(
    replanned,
):
    flight = replanned["flight"]
    event = flight["events"][0]
    km = replanned["scenario_definition"]["map"]["cell_km"]
    fig, frame = flight_animation(flight, "paper-four-threats")
    ax = fig.axes[0]
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    pop_up = "pop-up radar (event 0), known at 40.0 km"
    for label in ("route planned ahead", "route flown", pop_up, "route before the replan",
                  "replanned route", "UAV"):  # fmt: skip
        assert label in labels, labels
    # the key shows every entry from the first frame, though its line appears later
    assert all(handle.get_visible() for handle in legend.legend_handles)
    circle = next(p for p in ax.patches if p.get_label() == pop_up)
    before, after = _line(ax, "route before the replan"), _line(ax, "replanned route")
    frame(0)
    assert not circle.get_visible() and not before.get_visible() and not after.get_visible()
    frame(40)
    assert circle.get_visible() and before.get_visible() and after.get_visible()
    assert circle.center == pytest.approx((2 * km, 3 * km)) and circle.radius == 3 * km
    assert np.allclose(before.get_xydata(), np.asarray(event["route_before"]) * km)
    assert np.allclose(after.get_xydata(), np.asarray(event["route_after"]) * km)
    plt.close(fig)


def test_with_jsbsim_the_lattice_route_is_labelled_so_and_the_trajectory_followed_is_drawn():
    pytest.importorskip("jsbsim")
    flight = antroute.Flight("c172x-four-threats", planner="optimal")
    planned = flight.route.copy()
    flight.advance(1e9)
    report = flight.report
    report["dynamics"] = d = flight.fly_dynamics("c172x")
    assert d["followed"] == "trajectory"
    km = 0.5
    path = np.asarray(d["followed_path"], dtype=float) * km
    flown = np.asarray(report["flown_waypoints"], dtype=float) * km
    # the trajectory of the flown route: from its start to its end, in steps of 0.1 cell at most
    assert np.allclose(path[0], flown[0]) and np.allclose(path[-1], flown[-1])
    assert len(path) > len(flown)
    fig = plot_flight(report, flight.scenario, planned=planned)
    ax = fig.axes[0]
    labels = [line.get_label() for line in ax.get_lines()]
    assert "route flown" not in labels
    assert np.allclose(_line(ax, "lattice route flown (waypoints)").get_xydata(), flown)
    assert np.allclose(_line(ax, "trajectory JSBSim followed").get_xydata(), path)
    track = [label for label in labels if label.startswith("JSBSim c172x track (cross-track max ")]
    assert len(track) == 1, labels
    plt.close(fig)
    # the animation: the same lines, the path followed whole by the last frame
    fig, frame = flight_animation(report, flight.scenario)
    frame(59)
    ax = fig.axes[0]
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "lattice route flown (waypoints)" in labels and "route flown" not in labels
    assert track[0] in labels
    assert np.allclose(_line(ax, "trajectory JSBSim followed").get_xydata(), path)
    plt.close(fig)


@pytest.fixture(scope="module")
def wide_geo_terrain():
    """terrain-valley-radar on a map twice as wide as tall, geo-referenced: the degree axes
    stand where a square canvas would cut them off."""
    d = json.loads(antroute.load_scenario("terrain-valley-radar").to_json())
    d["map"].update(cells=[72, 40], origin=[-36, -20], geo_origin=[36.5, -84.3])
    scenario = antroute.Scenario.from_json(json.dumps(d), "wide")
    return scenario, fly(scenario, [], planner="optimal")["flight"]


def _inside(fig, artist, renderer):
    box = artist.get_tightbbox(renderer) if hasattr(artist, "get_tightbbox") else None
    box = box or artist.get_window_extent(renderer)
    page = fig.bbox
    return (box.x0 >= page.x0 - 1 and box.x1 <= page.x1 + 1 and box.y0 >= page.y0 - 1
            and box.y1 <= page.y1 + 1)  # fmt: skip


def test_a_terrain_flight_draws_each_radars_area_at_its_altitude_inside_the_canvas(
    wide_geo_terrain,
):
    scenario, flight = wide_geo_terrain
    level = float(np.median(flight["flown_altitudes_m"]))
    area = f"radar area at {level:.0f} m (the flight's median altitude)"
    fig, frame = flight_animation(flight, scenario)
    frame(0)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    ax = fig.axes[0]
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert "radar circle of the 2D model" in labels and area in labels
    # the 2D circle is not drawn as the radar's area: unfilled, dashed
    assert "radar area (P > 10 %)" not in labels
    circle = next(p for p in ax.patches if p.get_label() == "radar circle of the 2D model")
    assert not circle.get_fill() and circle.get_linestyle() == "--"
    # every axis label (the latitude's on the right), the colour bar and the legend are inside
    # the canvas
    latitude = ax.child_axes[1].yaxis.label
    assert latitude.get_text().startswith("latitude")
    assert _inside(fig, latitude, renderer)
    for a in [*fig.axes, *ax.child_axes, *fig.legends]:
        assert _inside(fig, a, renderer), a
    plt.close(fig)
    # the still draws the same
    fig = plot_flight(flight, scenario)
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert area in labels and "radar area (P > 10 %)" not in labels
    plt.close(fig)


def test_the_terrain_colour_bar_spans_the_grounds_own_range():
    r = antroute.plan("terrain-jacksboro", planner="optimal")
    s = r.source_scenario
    ground, masks = s.ground_heights(), s.masking_altitudes()
    assert ground.min() > 200
    fig = plot_terrain_result(r, None, ground, masks)
    (bar,) = [a for a in fig.axes if a.get_ylabel() == "terrain (m)"]
    assert bar.get_ylim() == pytest.approx((ground.min(), ground.max()))
    plt.close(fig)


def test_the_profile_marks_a_masking_altitude_finite_at_isolated_samples():
    # a radar's masking altitude finite on one cell only, which the track crosses at a corner:
    # one sample of it finite, between two that are not
    scenario = {"map": {"cells": [13, 13], "cell_km": 1.0, "origin": [0, 0]}}
    ground = np.zeros((13, 13))
    masks = np.full((1, 13, 13), np.inf)
    masks[0, 5:7, 5:7] = 300.0
    waypoints = [[0.0, 11.95], [5.97, 5.98], [11.95, 0.0]]
    fig, ax = plt.subplots()
    draw_profile(ax, scenario, ground, masks, waypoints, [500.0] * 3)
    line = _line(ax, "radar 0 sees above")
    y = line.get_ydata()
    finite = np.flatnonzero(np.isfinite(y))
    assert len(finite) == 1
    # a line through NaN on both sides draws nothing: the sample has a marker
    assert line.get_marker() not in ("None", "", None)
    assert list(line.get_markevery()) == finite.tolist()
    assert y[finite[0]] == pytest.approx(300.0)
    plt.close(fig)


def test_the_3d_view_has_the_start_and_the_target_at_the_routes_ends():
    r = antroute.plan("terrain-valley-radar", planner="optimal")
    fig = plot_3d(r, None, r.source_scenario.ground_heights())
    ax = fig.axes[0]
    handles, labels = ax.get_legend_handles_labels()
    marks = dict(zip(labels, handles, strict=True))
    km = r.cell_km
    for end, point, z in (("start", r.waypoints[0], r.altitudes_m[0]),
                          ("target", r.waypoints[-1], r.altitudes_m[-1])):  # fmt: skip
        xs, ys, zs = marks[end]._offsets3d
        assert (xs[0], ys[0], zs[0]) == pytest.approx((point[0] * km, point[1] * km, z))
    plt.close(fig)
