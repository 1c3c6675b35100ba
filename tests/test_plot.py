"""Route figures, asserted on matplotlib's objects: the legend beside the map, the refined
route's label, degree axes on geo-referenced maps, and no pheromone layer where no route
can exist."""

import json

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt

import antroute
from antroute.api import PlanResult
from antroute.api.geo import GeoFrame
from antroute.viz.common import LIMITS_TITLE, UNREACHABLE_TITLE, finish_figure, new_figure
from antroute.viz.map import draw_map, plot_result

GEO_TOML = """\
name = "geo"
start = [-10, -10]
target = [10, 12]
[map]
cells = [32, 32]
cell_km = 3.0
origin = [-16, -16]
geo_origin = [47.0, 8.0]
[[radar]]
center = [-12.0, 12.0]
radius = 3.5
"""


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _extent(artist, fig):
    return artist.get_window_extent(fig.canvas.get_renderer())


def _map_axes(fig):
    return fig.axes[0]


def test_legend_stands_outside_the_map_and_off_every_radar(tmp_path):
    # a radar in the map's upper-left corner, where the legend used to be drawn
    r = antroute.plan(antroute.Scenario.from_toml(GEO_TOML, "geo"), seed=1, ants=10, iterations=10)
    fig = plot_result(r)
    fig.canvas.draw()
    ax = _map_axes(fig)
    assert ax.get_legend() is None and len(fig.legends) == 1
    legend, axes_box = _extent(fig.legends[0], fig), _extent(ax, fig)
    assert legend.x0 > axes_box.x1, (legend, axes_box)
    # beyond the latitude axis and the colour bar too
    for other in fig.axes[1:]:
        assert legend.x0 >= other.get_tightbbox(fig.canvas.get_renderer()).x1
    radar = next(p for p in ax.patches if p.get_label().startswith("radar"))
    assert not legend.overlaps(_extent(radar, fig))
    # and the saved image holds it
    fig = plot_result(r, tmp_path / "route.png")
    assert (tmp_path / "route.png").stat().st_size > 10_000


def test_comparison_helpers_put_the_legend_outside_too():
    scenario = json.loads(antroute.load_scenario("paper-four-threats").to_json())
    fig, ax = new_figure(None, (8, 7))
    draw_map(ax, scenario)
    ax.plot([0, 10], [0, 10], label="aco: 10.0 km")
    finish_figure(fig, ax, None)
    fig.canvas.draw()
    legend = _extent(fig.legends[0], fig)
    assert legend.x0 > _extent(ax, fig).x1
    assert [t.get_text() for t in fig.legends[0].get_texts()][-1] == "aco: 10.0 km"


def _route_label(fig):
    return next(
        t.get_text() for t in fig.legends[0].get_texts() if t.get_text().startswith("route")
    )


def test_refined_route_is_labelled_with_the_colonys_own_length():
    r = antroute.plan("paper-four-threats", seed=1, ants=20, iterations=40)
    assert r.refined_length_cells < r.colony_length_cells - 1e-6
    assert r.path_source == "pheromone"
    own = r.colony_length_cells * r.cell_km
    assert _route_label(plot_result(r)) == (
        f"route (refined by local search; colony's own from the pheromone trail: {own:.1f} km)"
    )
    assert f"{own:.1f}" == "112.0"


def test_unrefined_route_is_just_the_route():
    r = antroute.plan("paper-four-threats", seed=1, ants=20, iterations=40, refine=False)
    assert r.refined_length_cells is None
    assert _route_label(plot_result(r)) == "route"
    assert _route_label(plot_result(antroute.plan("paper-four-threats", "optimal"))) == "route"


def test_geo_referenced_map_has_longitude_and_latitude_axes():
    scenario = antroute.Scenario.from_toml(GEO_TOML, "geo")
    r = antroute.plan(scenario, seed=1, ants=10, iterations=10)
    fig = plot_result(r)
    fig.canvas.draw()
    ax = _map_axes(fig)
    assert len(ax.child_axes) == 2
    top, right = ax.child_axes
    assert "longitude" in top.get_xlabel() and "latitude" in right.get_ylabel()
    lon_labels = [t.get_text() for t in top.get_xticklabels() if t.get_text()]
    lat_labels = [t.get_text() for t in right.get_yticklabels() if t.get_text()]
    assert lon_labels and all(t.endswith("°E") for t in lon_labels), lon_labels
    assert lat_labels and all(t.endswith("°N") for t in lat_labels), lat_labels
    # the degree axes span the map's km extent as the projection gives it
    frame = GeoFrame(json.loads(scenario.to_json()))
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    assert top.get_xlim() == pytest.approx(
        (frame.to_latlon(x0 / 3.0, 0)[1], frame.to_latlon(x1 / 3.0, 0)[1]), abs=1e-6
    )
    assert right.get_ylim() == pytest.approx(
        (frame.to_latlon(0, y0 / 3.0)[0], frame.to_latlon(0, y1 / 3.0)[0]), abs=1e-6
    )
    assert top.get_xlim()[0] < 8.0 < top.get_xlim()[1]


def test_map_without_geo_origin_has_km_axes_only():
    fig = plot_result(antroute.plan("paper-four-threats", "optimal"))
    fig.canvas.draw()
    ax = _map_axes(fig)
    assert ax.child_axes == []
    assert ax.get_xlabel() == "east (km)"
    assert not any("°" in t.get_text() for t in ax.get_xticklabels())


def _assert_bare_map(fig):
    ax = _map_axes(fig)
    assert len(fig.axes) == 1, "no colour bar"
    assert len(ax.images) == 0
    assert ax.get_title().endswith(UNREACHABLE_TITLE)
    assert UNREACHABLE_TITLE == "no route: the target cannot be reached"


def test_unreachable_target_is_drawn_without_pheromone_or_colour_bar(enclosed_toml):
    r = antroute.plan(enclosed_toml, seed=1)
    assert r.status == "no_path" and r.termination == "unreachable"
    _assert_bare_map(plot_result(r))
    # the exact planner: no pheromone at all
    r = antroute.plan(enclosed_toml, "optimal")
    assert r.pheromone is None
    _assert_bare_map(plot_result(r))


def test_colony_out_of_steps_is_titled_limits_not_unreachable():
    # the ants cannot reach the target in 3 moves: the colony stops at its limits, proving nothing
    r = antroute.plan("paper-four-threats", seed=0, ants=5, iterations=3, max_steps=3)
    assert r.status == "no_path" and r.termination == "max_iterations"
    assert not r.unreachable
    ax = _map_axes(plot_result(r))
    assert ax.get_title() == "paper-four-threats (aco): no route found within the planner's limits"
    assert LIMITS_TITLE == "no route found within the planner's limits"


def test_optimal_stopped_at_its_time_limit_is_not_unreachable(enclosed_toml):
    r = antroute.plan(enclosed_toml, "optimal")
    stopped = PlanResult({**r.to_dict(), "termination": "time_limit"}, None, r.source_scenario)
    assert r.unreachable and not stopped.unreachable


def test_engine_saying_unreachable_is_trusted_over_any_pheromone(enclosed_toml):
    r = antroute.plan(enclosed_toml, seed=1)
    data = {**r.to_dict(), "termination": "unreachable"}
    noisy = np.random.default_rng(0).random((32, 32))
    _assert_bare_map(plot_result(PlanResult(data, noisy, r.source_scenario)))


def test_found_route_keeps_its_pheromone_layer_and_colour_bar():
    fig = plot_result(antroute.plan("paper-four-threats", seed=1, ants=20, iterations=40))
    ax = _map_axes(fig)
    assert len(ax.images) == 1
    assert [a.get_ylabel() for a in fig.axes[1:]] == ["pheromone"]
