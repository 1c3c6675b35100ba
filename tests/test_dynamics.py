"""Flying the plan on JSBSim (``antroute fly --dynamics jsbsim:AIRCRAFT``, ``Flight.fly_dynamics``):
short scenarios flown in seconds, what ``flight.dynamics`` reports measured again from its
track, and the one-line errors for bad requests."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import antroute
from antroute.api import track_clearance
from antroute.flight import dynamics

pytest.importorskip("jsbsim")

# a 6 km hop past one radar whose circle the shortest route touches
HOP = """
name = "hop"
start = [-6, 0]
target = [6, 0]

[map]
cells = [16, 10]
cell_km = 0.5
origin = [-8, -5]
cruise_alt_m = 300

[uav]
speed_kmh = {speed}
{turn}
turn_limit_deg = 30
headings = 16
start_heading_range_deg = [-90, 90]

[threat]
{margin}

[[radar]]
center = [0, 1]
radius = 1.5
"""


def hop(tmp_path, speed=185, turn="max_load_factor = 1.155", margin=""):
    path = tmp_path / "hop.toml"
    path.write_text(HOP.format(speed=speed, turn=turn, margin=margin))
    return path


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)], capture_output=True, text=True
    )


def clearance_of(track_cells, scenario):
    """The least distance (m) of a track polyline outside the scenario's radar circles,
    measured here from the reported track alone."""
    return _clearance_m(track_cells, json.loads(antroute.load_scenario(scenario).to_json()))


def _clearance_m(track_cells, d):
    m = d["map"]["cell_km"] * 1e3
    t = np.asarray(track_cells, float) * m
    out = math.inf
    for r in d["radar"]:
        c = np.asarray(r["center"], float) * m
        a, b = t[:-1], t[1:]
        ab = b - a
        u = np.clip(np.einsum("ij,ij->i", c - a, ab) / np.maximum((ab**2).sum(1), 1e-12), 0, 1)
        out = min(out, float(np.min(np.hypot(*(a + u[:, None] * ab - c).T))) - r["radius"] * m)
    return out


def test_fly_dynamics_reports_the_flown_track_honestly(tmp_path):
    scenario = hop(tmp_path)
    out = run("fly", scenario, "--planner", "optimal", "--dynamics", "jsbsim:c172x",
              "--json", tmp_path / "f.json", "--plot", tmp_path / "f.png",
              "--animate", tmp_path / "f.gif")  # fmt: skip
    d = json.loads((tmp_path / "f.json").read_text())["flight"]["dynamics"]
    assert d["aircraft"] == "c172x" and d["followed"] == "trajectory"
    assert d["guidance"] == "autopilot heading and altitude hold"
    assert d["reached_target"] is True
    assert 0 < d["p95_cross_track_m"] <= d["max_cross_track_m"] < 100
    assert 0 < d["max_bank_deg"] <= 31  # the c172x's heading hold banks at most 30 deg
    # the reported clearance is the track's, measured again here from the subsampled track
    again = clearance_of(d["track"], scenario)
    assert d["min_clearance_m"] == pytest.approx(again, abs=2.0)
    assert d["min_clearance_m"] == min(d["clearances_m"])
    # the shortest route touches the circle: any tracking error enters it, and it is said so:
    # a track that entered is not feasible, and the flight exits 1
    entered = d["min_clearance_m"] < 0
    assert ("ENTERED a radar area" in out.stdout) is entered
    assert d["feasible"] is not entered and bool(d["entries"]) is entered
    assert out.returncode == (1 if entered else 0), out.stderr
    assert f"clearance {d['min_clearance_m']:+.1f} m" in out.stdout
    assert (tmp_path / "f.png").stat().st_size > 10_000
    assert (tmp_path / "f.gif").stat().st_size > 10_000
    # the aircraft holds its altitude within a few tens of metres
    assert max(abs(a - 300) for a in d["track_alt_m"]) < 40


def test_a_flight_is_deterministic_and_the_api_matches_the_cli(tmp_path):
    scenario = hop(tmp_path)
    flight = antroute.Flight(scenario, planner="optimal")
    flight.advance(1e9)
    first = flight.fly_dynamics("c172x", look_ahead_m=250)
    assert flight.fly_dynamics("c172x", look_ahead_m=250) == first
    out = run("fly", scenario, "--planner", "optimal", "--dynamics", "jsbsim:c172x",
              "--json", "-")  # fmt: skip
    assert json.loads(out.stdout)["flight"]["dynamics"] == first


def test_the_look_ahead_changes_the_tracking(tmp_path):
    flight = antroute.Flight(hop(tmp_path), planner="optimal")
    flight.advance(1e9)
    short = flight.fly_dynamics("c172x", look_ahead_m=150)
    long = flight.fly_dynamics("c172x", look_ahead_m=600)
    assert short["look_ahead_m"] == 150 and long["look_ahead_m"] == 600
    # pursuit with a far carrot cuts the corners: it strays further from the trajectory
    assert long["max_cross_track_m"] > short["max_cross_track_m"]


def test_a_jet_without_autopilot_flies_on_the_bank_angle_controller(tmp_path):
    scenario = hop(tmp_path, speed=650, turn="max_load_factor = 2")
    path = tmp_path / "jet.toml"
    # the same hop at 2 km cells for a jet's turns
    path.write_text(scenario.read_text().replace("cell_km = 0.5", "cell_km = 2.0")
                    .replace("cruise_alt_m = 300", "cruise_alt_m = 1000"))  # fmt: skip
    flight = antroute.Flight(path, planner="optimal")
    flight.advance(1e9)
    d = flight.fly_dynamics("f16")
    assert d["guidance"] == "bank-angle controller"
    assert d["reached_target"] is True
    assert d["max_cross_track_m"] < 100
    # the controller banks at most the level-turn bank of the load factor: acos(1 / 2) = 60 deg
    assert d["max_bank_deg"] < 63
    assert max(abs(a - 1000) for a in d["track_alt_m"]) < 60


def test_the_plot_draws_the_jsbsim_track_over_the_routes(tmp_path):
    from antroute.viz.flight import plot_flight

    flight = antroute.Flight(hop(tmp_path), planner="optimal")
    planned = flight.route.copy()
    flight.advance(1e9)
    report = flight.report
    report["dynamics"] = flight.fly_dynamics("c172x")
    fig = plot_flight(report, flight.scenario, planned=planned)
    labels = [line.get_label() for line in fig.axes[0].get_lines()]
    assert any(label.startswith("JSBSim c172x track (cross-track max ") for label in labels), labels
    # the lattice route is not what the aircraft flew: it is labelled for what it is
    assert "lattice route flown (waypoints)" in labels and "route flown" not in labels
    # nothing replanned: the route planned before take-off is the one flown, drawn once
    assert "planned before take-off" not in labels


def test_the_replanned_trajectory_is_flown_round_a_pop_up():
    flight = antroute.Flight("c172x-four-threats", planner="optimal")
    planned = flight.route.copy()
    flight.advance(7.0)
    flight.add_radar([1.5, 4], 1.0)  # on the route planned before take-off, 60 % of the way
    flight.advance(1e9)
    assert flight.report["events"][0]["status"] == "replanned"
    d = flight.fly_dynamics("c172x")
    assert d["followed"] == "trajectory" and d["reached_target"] is True
    # one clearance per radar: the scenario's four, then the pop-up
    assert len(d["clearances_m"]) == 5
    # the route planned before take-off goes through the pop-up; the aircraft went round it,
    # as close as the replanned trajectory (which touches it) and its tracking error allow
    popup = {"radar": [{"center": [1.5, 4], "radius": 1.0}], "map": {"cell_km": 0.5}}
    assert _clearance_m(planned, popup) < -300
    assert d["clearances_m"][4] > -d["max_cross_track_m"]
    assert d["clearances_m"][4] == pytest.approx(_clearance_m(d["track"], popup), abs=2.0)


def test_unknown_aircraft_lists_those_jsbsim_has(tmp_path):
    out = run("fly", hop(tmp_path), "--dynamics", "jsbsim:c17")
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith(
        "antroute: error: --dynamics jsbsim:c17: JSBSim has no aircraft `c17`; it has: 737, "
    )
    assert ", c172x, " in lines[0] and ", f16, " in lines[0]
    with pytest.raises(ValueError, match="JSBSim has no aircraft `nope`"):
        dynamics.fly(hop(tmp_path), [[-6, 0], [6, 0]], "nope")


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ("c172x", "--dynamics: expected jsbsim:AIRCRAFT (e.g. jsbsim:c172x), got 'c172x'"),
        ("xplane:c172x", "--dynamics: expected jsbsim:AIRCRAFT (e.g. jsbsim:c172x), got "
         "'xplane:c172x'"),
    ],
)  # fmt: skip
def test_bad_dynamics_values_exit_2_in_one_line(tmp_path, value, message):
    out = run("fly", hop(tmp_path), "--dynamics", value)
    assert out.returncode == 2
    assert out.stderr == f"antroute: error: {message}\n"


def test_bad_look_ahead_exits_2(tmp_path):
    out = run("fly", hop(tmp_path), "--dynamics", "jsbsim:c172x", "--look-ahead-m", "-5")
    assert (out.returncode, out.stderr) == (
        2, "antroute: error: --look-ahead-m: must be a positive number of metres, got -5.0\n"
    )  # fmt: skip
    out = run("fly", hop(tmp_path), "--look-ahead-m", "300")
    assert (out.returncode, out.stderr) == (
        2, "antroute: error: --look-ahead-m: steers --dynamics; give --dynamics jsbsim:AIRCRAFT\n"
    )  # fmt: skip


def test_a_speed_the_aircraft_cannot_hold_exits_2_naming_the_field(tmp_path):
    scenario = hop(tmp_path, speed=400)
    out = run("fly", scenario, "--planner", "optimal", "--dynamics", "jsbsim:c172x")
    assert out.returncode == 2
    assert out.stderr == (
        f"antroute: error: {scenario}: uav.speed_kmh: the c172x cannot hold 400 km/h in level "
        "flight at 300 m (JSBSim's trim failed); choose a speed it can fly\n"
    )
    # JSBSim's own chatter stays off the user's terminal
    assert "trim" not in out.stdout.lower()


def test_without_jsbsim_the_error_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "jsbsim", None)  # as if it were not installed
    with pytest.raises(ValueError) as e:
        dynamics.parse_dynamics("jsbsim:c172x")
    assert str(e.value) == (
        "parameter `dynamics`: JSBSim is not installed; install it with "
        "pip install 'antroute[flight]'"
    )


def test_a_3d_route_over_terrain_is_flown_with_its_altitude_profile():
    r = antroute.plan("terrain-ridge", planner="optimal")
    assert r.feasible
    d = dynamics.fly("terrain-ridge", r.waypoints, "f16", altitudes_m=r.altitudes_m,
                     look_ahead_m=600)  # fmt: skip
    assert d["reached_target"] is True
    profile = np.asarray(r.altitudes_m, float)
    assert profile.max() - profile.min() > 100  # the route climbs or descends
    # the aircraft follows the profile within tens of metres and stays above the terrain
    assert d["max_altitude_error_m"] < 60
    assert d["min_agl_m"] is not None and d["min_agl_m"] > 0
    flat = dynamics.fly("f16-four-threats", [[-11, -14], [-9, -11]], "f16")
    assert flat["min_agl_m"] is None
    # the radars are measured in 3D where the terrain hides the track: the route passes
    # through their 2D circles in the ridge's shadow and is not reported as entering them
    track = np.asarray(d["track"], float) * 1000.0
    circles = [(np.asarray(c, float) * 1000.0, 9000.0, 0, len(track) - 1)
               for c in ([5, 8], [5, -9])]  # fmt: skip
    assert min(c.margin_m for c in track_clearance.clearances(track, circles, [])) < 0
    assert d["min_clearance_m"] > 0


def test_over_terrain_a_track_through_a_radar_it_sees_is_measured_inside_in_3d():
    s = antroute.load_scenario("terrain-ridge")
    (x, y), radius_m = (5.0, 8.0), 9000.0
    antenna = s.antenna_altitudes_m()[0]
    # a level pass straight over the antenna, 500 m above it: seen, 8.5 km inside the sphere
    xs = np.linspace(x - 12, x + 12, 241)
    track = np.column_stack([xs, np.full_like(xs, y)]) * 1000.0
    alt = np.full(len(xs), antenna + 500.0)
    spans = [(0, len(xs) - 1), (0, len(xs) - 1)]
    inside, _ = track_clearance.masked_clearances(s, 1000.0, track, alt, spans)
    assert inside.margin_m == pytest.approx(500.0 - radius_m, abs=1.0)
    assert inside.at_m == pytest.approx((x * 1000.0, y * 1000.0), abs=60.0)  # over the antenna
    # the same pass known only from its last point, beyond the radius: outside
    late = track_clearance.masked_clearances(s, 1000.0, track, alt, [(240, 240), (240, 240)])
    assert late[0].margin_m > 0


def test_a_margin_of_the_cross_track_error_keeps_the_flown_track_out(tmp_path):
    level = 'max_load_factor = 1.155\nturn_model = "level"'
    bare = antroute.Flight(hop(tmp_path, turn=level), planner="optimal")
    bare.advance(1e9)
    measured = bare.fly_dynamics("c172x")
    # margin 0: the route touches the circle, and what the aircraft did is what is reported
    assert measured["min_clearance_m"] == pytest.approx(
        clearance_of(measured["track"], hop(tmp_path, turn=level)), abs=2.0
    )
    margin_m = max(measured["max_cross_track_m"], 10.0) * 1.5
    scenario = hop(tmp_path, turn=level, margin=f"margin_km = {margin_m / 1e3}")
    flight = antroute.Flight(scenario, planner="optimal")
    flight.advance(1e9)
    d = flight.fly_dynamics("c172x")
    assert flight.report["feasible"] and d["reached_target"]
    assert d["max_cross_track_m"] <= margin_m  # the margin covers this flight's error too
    # clearance is measured from the radar area itself, not from area + margin
    assert d["min_clearance_m"] >= 0
    assert d["min_clearance_m"] == pytest.approx(clearance_of(d["track"], scenario), abs=2.0)


@pytest.mark.parametrize(
    ("key", "field"),
    [("max_bank_deg = 85", "uav.max_bank_deg"), ("margin_km = -0.05", "threat.margin_km")],
)
def test_a_bank_over_80_deg_or_a_negative_margin_exits_2_in_one_line(tmp_path, key, field):
    where = {"margin": key} if key.startswith("margin") else {"turn": key}
    scenario = hop(tmp_path, **where)
    out = run("fly", scenario, "--planner", "optimal", "--dynamics", "jsbsim:c172x")
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1, out.stderr
    assert lines[0].startswith(f"antroute: error: {scenario}:") and f" {field}: " in lines[0]
