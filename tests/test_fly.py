"""Flying a plan with pop-up threats: the Flight API, ``antroute fly`` (exit codes, JSON, the
animation) and the one-line errors for bad events."""

import json
import subprocess
import sys

import pytest

import antroute
from antroute.flight import parse_pop_up


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


@pytest.mark.parametrize("planner", ["optimal", "aco"])
def test_a_flight_driven_step_by_step_replans_round_a_pop_up(planner):
    colony = {"ants": 20, "iterations": 60} if planner == "aco" else {}
    flight = antroute.Flight("paper-four-threats", planner=planner, seed=0, **colony)
    before = flight.route.copy()
    flight.advance(40.0)
    assert flight.flown_km == pytest.approx(40.0)
    flight.add_radar([2, 3], 3.0)
    flight.advance(0.0)
    after = flight.route
    assert not (before.shape == after.shape and (before == after).all())
    flight.advance(1e9)
    report = flight.report
    assert flight.arrived and report["status"] == "arrived" and report["feasible"]
    event = report["events"][0]
    assert event["status"] == "replanned" and event["known_at_km"] == pytest.approx(40.0)
    # the new route starts at the commit point, on the old route, with its heading
    assert event["route_after"][0] == event["commit_point"] == event["route_before"][0]
    assert flight.position[0].tolist() == [11.0, 15.0]


def test_fly_writes_json_and_a_gif_that_shows_the_replan(tmp_path):
    out = run(
        "fly", "paper-four-threats", "--pop-up", "at_km=40,center=2,3,radius=3",
        "--certify", "--json", tmp_path / "flight.json", "--animate", tmp_path / "flight.gif",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    result = json.loads((tmp_path / "flight.json").read_text())
    flight = result["flight"]
    for key in ("flown_waypoints", "flown_length_km", "feasible", "events"):
        assert key in flight
    assert flight["feasible"] is True
    event = flight["events"][0]
    for key in (
        "at_km", "known_at_km", "position", "heading_deg", "replan_ms", "commit_at_km",
        "route_before", "route_after", "gap_to_optimal", "late",
    ):  # fmt: skip
        assert key in event
    assert event["gap_to_optimal"] == pytest.approx(0.0, abs=1e-9)
    assert "replanned in" in out.stdout
    from PIL import Image

    with Image.open(tmp_path / "flight.gif") as gif:
        assert gif.n_frames > 1


def test_events_of_the_scenario_file_are_flown(tmp_path):
    text = antroute.preset_toml("paper-four-threats")
    text += "\n[[event]]\nat_km = 30\nradar = { center = [2, 3], radius = 3 }\n"
    path = tmp_path / "my.toml"
    path.write_text(text)
    out = run("fly", path, "--planner", "optimal", "--json", "-", "--quiet")
    assert out.returncode == 0, out.stderr
    flight = json.loads(out.stdout)["flight"]
    assert flight["events"][0]["at_km"] == 30 and flight["events"][0]["status"] == "replanned"


def test_bad_events_exit_2_with_file_line_and_field(tmp_path):
    text = antroute.preset_toml("paper-four-threats")
    lines = text.count("\n")
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n[[event]]\nat_km = 30\nradar = { center = [40, 3], radius = 3 }\n")
    out = run("fly", path)
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"antroute: error: {path}:{lines + 4}: event[0].radar.center: must lie on the map "
        "(x from -16 to 15, y from -16 to 15), got [40, 3]"
    )
    path.write_text(text + "\n[[event]]\nat_km = 30\nremove_radar = 9\n")
    out = run("fly", path)
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"antroute: error: {path}:{lines + 4}: event[0].remove_radar: there is no radar 9: the "
        "scenario has 4, numbered 0 to 3"
    )
    path.write_text(text + "\n[[event]]\nat_km = 300\nremove_radar = 1\n")
    out = run("fly", path)
    assert out.returncode == 2
    assert out.stderr.strip() == (
        "antroute: error: paper-four-threats: event[0].at_km: must be within the route planned "
        "before take-off (0 to 110.597 km), got 300"
    )


def test_bad_pop_ups_exit_2_naming_the_option():
    out = run("fly", "paper-four-threats", "--pop-up", "at_km=40,center=2,radius=3")
    assert out.returncode == 2
    assert out.stderr.strip() == (
        "antroute: error: --pop-up 'at_km=40,center=2,radius=3': `center` takes 2 number(s), got 1"
    )
    out = run("fly", "paper-four-threats", "--pop-up", "at_km=400,center=2,3,radius=3")
    assert out.returncode == 2
    assert out.stderr.strip() == (
        "antroute: error: --pop-up 'at_km=400,center=2,3,radius=3': at_km must be within the "
        "route planned before take-off (0 to 110.597 km), got 400"
    )
    out = run("fly", "paper-four-threats", "--pop-up", "at_km=40,center=99,3,radius=3")
    assert out.returncode == 2
    assert out.stderr.strip() == (
        "antroute: error: --pop-up 'at_km=40,center=99,3,radius=3': radar.center: must lie on "
        "the map (x from -16 to 15, y from -16 to 15), got [99, 3]"
    )


def test_a_pop_up_on_the_uav_is_unavoidable_and_exits_1():
    # 40 km along the optimal route the UAV is at about (-2.6, -4.9)
    flight = antroute.Flight("paper-four-threats", planner="optimal")
    flight.advance(40.0)
    (x, y), _ = flight.position
    out = run(
        "fly", "paper-four-threats", "--planner", "optimal",
        "--pop-up", f"at_km=40,center={x:.3f},{y:.3f},radius=2", "--json", "-", "--quiet",
    )  # fmt: skip
    assert out.returncode == 1, out.stderr
    flight = json.loads(out.stdout)["flight"]
    assert flight["status"] == "unavoidable" and flight["feasible"] is False
    assert flight["events"][0]["status"] == "unavoidable"
    assert flight["flown_waypoints"][-1] == [11.0, 15.0]


def test_pop_up_text_is_read_exactly():
    assert parse_pop_up("at_km=40,center=2,3,radius=3") == {
        "at_km": 40.0,
        "radar": {"center": [2.0, 3.0], "radius": 3.0},
    }
    with pytest.raises(ValueError, match="unknown key `height`"):
        parse_pop_up("at_km=40,center=2,3,radius=3,height=4")
    with pytest.raises(ValueError, match="missing radius"):
        parse_pop_up("at_km=40,center=2,3")
