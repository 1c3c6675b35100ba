"""Summaries that say what the result holds (issue 29, "Honest summaries"): a JSBSim track that
enters a radar area or zone is not feasible (status line, ``flight.dynamics``, exit code, plot),
its entries measured exactly; a trajectory that is not clear is said so in the result's
``warnings`` (the ones printed) and is not what an export writes by default."""

import itertools
import json
import math

import numpy as np
import pytest
import shapely
from cli_run import antroute as run

from antroute.api import track_clearance

WARNING = "  warning: "


# ---- the flown track against circles and polygons ------------------------------------------


def test_a_track_through_a_square_is_measured_at_its_deepest_point():
    square = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    through = track_clearance.zone_clearance(np.array([[-5.0, 5.0], [15.0, 5.0]]), square, 0)
    assert through.margin_m == pytest.approx(-5.0, abs=1e-9)
    assert through.at_m == pytest.approx((5.0, 5.0), abs=1e-9)
    assert through.at_cycle == pytest.approx(0.5, abs=1e-9)
    # a leg that cuts a corner with both ends outside still enters: 0.5 deep at (0.5, 0.5)
    corner = track_clearance.zone_clearance(np.array([[-1.0, 2.0], [2.0, -1.0]]), square, 0)
    assert corner.margin_m == pytest.approx(-0.5, abs=1e-6)
    assert corner.at_m == pytest.approx((0.5, 0.5), abs=1e-6)
    # outside, the clearance is the least distance of the legs to the edges, between samples too
    past = track_clearance.zone_clearance(np.array([[-5.0, 12.0], [5.0, 10.5], [15.0, 12.0]]),
                                          square, 0)  # fmt: skip
    assert past.margin_m == pytest.approx(0.5, abs=1e-12)
    assert past.at_m == pytest.approx((5.0, 10.5))


def test_a_track_against_a_circle_is_measured_exactly_between_its_points():
    c = track_clearance.radar_clearance(np.array([[-100.0, 3.0], [100.0, 3.0]]),
                                        np.array([0.0, 0.0]), 5.0, 0, 1)  # fmt: skip
    assert (c.margin_m, c.at_m, c.at_cycle) == (-2.0, (0.0, 3.0), 0.5)


def test_entries_and_clearances_of_random_polygons_agree_with_a_dense_shapely_check():
    rng = np.random.default_rng(29)
    entered = 0
    for _ in range(120):
        n = int(rng.integers(3, 12))
        angles = np.sort(rng.uniform(0, 2 * np.pi, n))
        radii = rng.uniform(20, 100, n)
        poly = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])  # star-shaped
        shape = shapely.Polygon(poly)
        track = rng.uniform(-120, 120, (int(rng.integers(2, 8)), 2))
        got = track_clearance.zone_clearance(track, poly, 0)
        line, at = shapely.LineString(track), shapely.Point(got.at_m)
        dense = np.concatenate([np.linspace(p, q, 4001) for p, q in itertools.pairwise(track)])
        inside = shapely.contains_xy(shape, dense[:, 0], dense[:, 1])
        assert line.distance(at) < 1e-6  # the reported place is on the track
        if inside.any():
            entered += 1
            depth = shapely.distance(shape.exterior, shapely.points(dense[inside])).max()
            # a real point of the track that deep, and no sampled point deeper
            assert shape.exterior.distance(at) == pytest.approx(-got.margin_m, abs=1e-6)
            assert depth <= -got.margin_m + track_clearance.DEPTH_TOLERANCE_M
        else:
            assert got.margin_m == pytest.approx(line.distance(shape), abs=1e-9)
    assert entered > 50


# ---- flown on JSBSim -----------------------------------------------------------------------


def test_a_jsbsim_track_that_enters_a_radar_area_is_not_feasible_and_exits_1(tmp_path):
    pytest.importorskip("jsbsim")
    from antroute.viz.flight import plot_flight

    out = run("fly", "c172x-four-threats", "--planner", "optimal", "--dynamics", "jsbsim:c172x",
              "--json", tmp_path / "f.json")  # fmt: skip
    assert out.returncode == 1, out.stderr
    result = json.loads((tmp_path / "f.json").read_text())
    flight = result["flight"]
    d = flight["dynamics"]
    # the route flown is feasible; the aircraft's track is not
    assert flight["feasible"] is True
    assert d["feasible"] is False
    assert [e["threat"] for e in d["entries"]] == ["radar 0", "radar 1"]
    # each entry is the deepest point of the track in that radar's area, on its circle's inside
    scenario = result["scenario_definition"]
    cell_m = scenario["map"]["cell_km"] * 1e3
    for e, radar, clearance in zip(d["entries"], scenario["radar"], d["clearances_m"],
                                   strict=False):  # fmt: skip
        assert e["depth_m"] == -clearance > 0
        off = math.dist(e["at"], radar["center"]) * cell_m
        assert off == pytest.approx(radar["radius"] * cell_m - e["depth_m"], abs=0.01)
        assert 0 < e["at_s"] < d["flown_s"]
    deepest = max(d["entries"], key=lambda e: e["depth_m"])
    lines = out.stdout.splitlines()
    assert lines[0] == (
        "c172x-four-threats: flew 18.43 km (planned 18.43 km), arrived, NOT feasible as flown: "
        f"the JSBSim c172x track entered {deepest['threat']} by {deepest['depth_m']:.3f} m "
        "(and 1 more)"
    )
    for e in d["entries"]:
        x, y = e["at"]
        assert (
            f"  entered {e['threat']}: the c172x went {e['depth_m']:.3f} m deep at "
            f"({x:.3f}, {y:.3f}) cells, {e['at_s']:.1f} s into the flight"
        ) in lines
    # the plot marks each entry where it went deepest
    fig = plot_flight(flight, "c172x-four-threats", planned=result["planned_waypoints"])
    marks = {line.get_label(): line.get_xydata()[0] for line in fig.axes[0].get_lines()}
    for e in d["entries"]:
        label = f"entered {e['threat']} by {e['depth_m']:.1f} m"
        km = scenario["map"]["cell_km"]
        assert marks[label] == pytest.approx([e["at"][0] * km, e["at"][1] * km])


def test_a_jsbsim_track_across_a_no_fly_zone_names_the_zone_and_its_depth(tmp_path):
    pytest.importorskip("jsbsim")
    from antroute.flight import dynamics

    path = tmp_path / "zone.toml"
    path.write_text(
        'name = "zone"\nstart = [-6, 0]\ntarget = [6, 0]\n'
        "[map]\ncells = [16, 10]\ncell_km = 0.5\norigin = [-8, -5]\ncruise_alt_m = 300\n"
        "[uav]\nspeed_kmh = 185\nmax_load_factor = 1.155\nturn_limit_deg = 30\nheadings = 16\n"
        "start_heading_range_deg = [-90, 90]\n"
        "[[no_fly]]\npolygon = [[-1, -1], [1, -1], [1, 1], [-1, 1]]\n"
    )
    # straight across the 1 km square, as no planner would: about 500 m deep at its middle
    d = dynamics.fly(path, [[-6, 0], [6, 0]], "c172x")
    assert d["feasible"] is False
    [entry] = d["entries"]
    assert entry["threat"] == "no-fly zone 0"
    assert entry["depth_m"] == -d["clearances_m"][0]
    assert 450 < entry["depth_m"] <= 500
    x, y = entry["at"]
    assert abs(x) < 0.2 and abs(y) < 0.2
    # the deepest point is as far from the square's edges as reported (to the rounding of `at`)
    square = shapely.Polygon([(-500, -500), (500, -500), (500, 500), (-500, 500)])
    assert square.exterior.distance(shapely.Point(x * 500, y * 500)) == pytest.approx(
        entry["depth_m"], abs=0.01
    )


# ---- a trajectory that is not clear ---------------------------------------------------------


def _printed_warnings(stdout: str) -> list[str]:
    return [line[len(WARNING) :] for line in stdout.splitlines() if line.startswith(WARNING)]


@pytest.mark.parametrize(
    ("generate", "areas"),
    [
        (["--terrain", "--seed", "8"], "a radar's 2D circle (the trajectory carries no altitude, "
         "so terrain masking is not counted)"),
        (["--size", "24", "--threats", "4..12", "--seed", "92"], "a radar area"),
    ],
)  # fmt: skip
def test_a_trajectory_that_is_not_clear_is_warned_in_the_result_and_not_exported(
    tmp_path, generate, areas
):
    scenario = tmp_path / "s.toml"
    assert run("generate", *generate, "--out", scenario).returncode == 0
    out = run("plan", scenario, "--planner", "optimal", "--trajectory", "--json",
              tmp_path / "r.json", "--export", f"csv:{tmp_path / 'r.csv'}")  # fmt: skip
    # the route is feasible, so the plan exits 0; its trajectory is not clear, and says so
    assert out.returncode == 0, out.stderr
    r = json.loads((tmp_path / "r.json").read_text())
    assert r["feasible"] is True
    assert r["trajectory"]["clear"] is False
    assert r["warnings"] == [
        "the flyable trajectory (fillet) is not clear: it enters " + areas + " or a no-fly zone, "
        "or leaves the map; fly the route's waypoints (an export writes them by default)"
    ]
    # every warning printed is one of the result's, and every one of them is printed
    assert _printed_warnings(out.stdout) == r["warnings"]
    assert "WARNING" not in out.stdout
    assert "flyable trajectory (fillet): " in out.stdout and "; NOT clear (see its warning)" in (
        out.stdout
    )
    # the default export is the lattice route, checked feasible
    rows = (tmp_path / "r.csv").read_text().splitlines()
    assert ",lattice," in rows[1] and "the lattice route, its turn points" in rows[1]
    assert "checked feasible against its scenario" in rows[1]
    # and so is `antroute export`'s, from the result file
    again = run("export", tmp_path / "r.json", "--format", "csv", "--out", tmp_path / "e.csv")
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "e.csv").read_text() == (tmp_path / "r.csv").read_text()


def test_asked_for_a_trajectory_that_is_not_clear_the_export_refuses_it(tmp_path):
    scenario = tmp_path / "s.toml"
    assert run("generate", "--size", "24", "--threats", "4..12", "--seed", "92", "--out",
               scenario).returncode == 0  # fmt: skip
    assert run("plan", scenario, "--planner", "optimal", "--trajectory", "--json",
               tmp_path / "r.json", "--quiet").returncode == 0  # fmt: skip
    out = run("export", tmp_path / "r.json", "--format", "csv", "--out", tmp_path / "t.csv",
              "--path", "trajectory")  # fmt: skip
    assert out.returncode == 2
    assert out.stderr.startswith(f"antroute: error: {tmp_path / 'r.json'}: the exported "
                                 "trajectory's leg ")  # fmt: skip
    assert "refusing to export an infeasible route" in out.stderr


def test_the_warnings_fly_prints_are_the_ones_in_its_json(tmp_path):
    from antroute import api

    toml = api.preset_toml("paper-four-threats").replace(
        "max_load_factor = 15", "max_load_factor = 2"
    )
    (tmp_path / "s.toml").write_text(toml)
    out = run("fly", tmp_path / "s.toml", "--planner", "optimal", "--json", tmp_path / "f.json")
    assert out.returncode == 0, out.stderr
    warnings = json.loads((tmp_path / "f.json").read_text())["warnings"]
    assert [w.split(" ", 1)[0] for w in warnings] == ["uav.max_load_factor", "map.cell_km"]
    assert _printed_warnings(out.stdout) == warnings
