"""Flying a plan with pop-up threats: the Flight API, ``antroute fly`` (exit codes, JSON, the
animation) and the one-line errors for bad events."""

import contextlib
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
        f"antroute: error: {path}: event[0].at_km: must be within the route planned before "
        "take-off (0 to 110.597 km), got 300"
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
    assert parse_pop_up("at_km=4,center=2,3,radius=3,height_m=20")["radar"]["height_m"] == 20.0
    with pytest.raises(ValueError, match="unknown key `height`"):
        parse_pop_up("at_km=40,center=2,3,radius=3,height=4")
    with pytest.raises(ValueError, match="missing radius"):
        parse_pop_up("at_km=40,center=2,3")


def _flown(tmp_path, *extra, scenario="paper-four-threats"):
    path = tmp_path / "flight.json"
    out = run(
        "fly", scenario, "--planner", "optimal",
        "--pop-up", "at_km=40,center=2,3,radius=3", "--json", path, *extra,
    )  # fmt: skip
    return out, path


def test_fly_exports_the_flown_mission_checked_against_the_final_world(tmp_path):
    geo = tmp_path / "paper-four-threats.toml"
    geo.write_text(antroute.preset_toml("paper-four-threats").replace(
        "[map]", "[map]\ngeo_origin = [47.0, 8.0]"))  # fmt: skip
    out, path = _flown(tmp_path, "--export", f"csv:{tmp_path / 'm.csv'}",
                       "--export", f"geojson:{tmp_path / 'm.geojson'}", scenario=geo)  # fmt: skip
    assert out.returncode == 0, out.stderr
    flight = json.loads(path.read_text())["flight"]
    rows = (tmp_path / "m.csv").read_text().splitlines()
    # the checker's detection of the flown path in the final world, as the GeoJSON states it
    seen = json.loads((tmp_path / "m.geojson").read_text())["antroute"]["detection"]
    assert rows[1].endswith(
        '"antroute: paper-four-threats (optimal), the flown path, its turn points; safety '
        "margin 0 km outside every radar area and no-fly zone; detection probability "
        f'{seen:.6g}; checked feasible against the world at the end of the flight"'
    )
    points = [[float(v) for v in row.split(",")[1:3]] for row in rows[1:]]
    assert points[0] == flight["flown_waypoints"][0] == [-11.0, -14.0]
    assert points[-1] == flight["flown_waypoints"][-1] == [11.0, 15.0]
    assert all(p in flight["flown_waypoints"] for p in points)
    assert json.loads((tmp_path / "m.geojson").read_text())["type"] == "FeatureCollection"
    # the same from the flight's JSON file
    again = run("export", path, "--format", "csv", "--out", tmp_path / "again.csv")
    assert again.returncode == 0, again.stderr
    assert (tmp_path / "again.csv").read_text() == (tmp_path / "m.csv").read_text()


def _tampered(tmp_path, path, change):
    result = json.loads(path.read_text())
    change(result)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(result))
    out = run("export", bad, "--format", "csv", "--out", tmp_path / "x.csv")
    assert out.returncode == 2, out.stderr
    assert not (tmp_path / "x.csv").exists()
    return out.stderr.replace(str(bad), "bad.json").strip()


def test_a_tampered_flight_file_is_refused_naming_the_field(tmp_path):
    out, path = _flown(tmp_path)
    assert out.returncode == 0, out.stderr

    def planned(r):  # the route before the pop-up, which crosses it
        r["flight"]["flown_waypoints"] = r["planned_waypoints"]

    err = _tampered(tmp_path, path, planned)
    assert err.startswith("antroute: error: bad.json: the flown path's leg "), err
    assert "enters radar 4" in err and "refusing to export an infeasible route" in err

    # without its pop-up the path would pass: but the scenario's own events must be there
    def with_scenario_event(r):
        r["scenario_definition"]["event"] = [r["flight"]["events"][0]["event"]]
        r["flight"]["events"] = []

    assert _tampered(tmp_path, path, with_scenario_event).startswith(
        "antroute: error: bad.json: flight.events: does not hold the scenario's event[0] "
    )
    for change, message in [
        (lambda r: r["flight"].update(status="in_flight"),
         "flight.status: the flight did not reach its target ('in_flight'); only a flown "
         "mission is exported"),
        (lambda r: r["flight"].update(flown_waypoints="x"),
         "flight.flown_waypoints: must be a list of [x, y] in cells; got 'x'"),
        (lambda r: r["flight"]["flown_waypoints"].__setitem__(1, [1, None]),
         "flight.flown_waypoints[1]: must be [x, y], two numbers; got [1, None]"),
        (lambda r: r["flight"]["events"][0].update(event={"at_km": 1, "remove_radar": 99}),
         "flight.events[0].event.remove_radar: must name a radar of the scenario (0 to 3), "
         "got 99"),
        (lambda r: r["flight"]["events"][0].update(event=[]),
         "flight.events[0].event: must be the event as a JSON object with one of radar, "
         "remove_radar and no_fly; got []"),
        (lambda r: r["flight"].update(events=None),
         "flight.events: must be the list of the flight's events; got None"),
    ]:  # fmt: skip
        assert _tampered(tmp_path, path, change) == f"antroute: error: bad.json: {message}"


def test_a_pop_up_on_the_start_leaves_no_world_to_export_against(tmp_path):
    out = run(
        "fly", "paper-four-threats", "--planner", "optimal",
        "--pop-up", "at_km=0,center=-11,-14,radius=2", "--export", f"csv:{tmp_path / 'm.csv'}",
        "--allow-infeasible",
    )  # fmt: skip
    assert out.returncode == 2
    assert out.stderr.strip() == (
        "antroute: error: paper-four-threats: flight: the world at the end of the flight is no "
        "valid scenario (paper-four-threats: scenario_definition: start: [-11, -14] is inside "
        "the radar area of radar[4]), so the flown path cannot be re-checked against it; not "
        "exported"
    )
    assert not (tmp_path / "m.csv").exists()


def test_extreme_but_valid_flights_end_with_a_clear_status():
    # a reaction time of an hour: the commit point is the target, nothing is replanned
    flight = antroute.Flight("paper-four-threats", planner="optimal", reaction_s=3600)
    flight.add_event({"at_km": 40, "radar": {"center": [2, 3], "radius": 3}})
    flight.advance(1e12)
    report = flight.report
    assert report["events"][0]["status"] == "unavoidable" and report["feasible"] is False
    # a pop-up at the route's very end: the UAV is there
    flight = antroute.Flight("paper-four-threats", planner="optimal")
    end = flight.report["planned_length_km"]
    flight.add_event({"at_km": end, "radar": {"center": [5, 5], "radius": 2}})
    flight.advance(1e12)
    assert flight.report["events"][0]["status"] == "at_target" and flight.report["feasible"]
    # hundreds of small pop-ups, each replanned
    flight = antroute.Flight("paper-four-threats", planner="optimal")
    for i in range(300):
        x, y = -15 + (i * 7) % 29, -15 + (i * 11) % 29
        with contextlib.suppress(ValueError):  # one that covers the target
            flight.add_event({"at_km": i * end / 300, "radar": {"center": [x, y], "radius": 0.5}})
    flight.advance(1e12)
    report = flight.report
    assert flight.arrived and len(report["events"]) >= 290
    assert {e["status"] for e in report["events"]} <= {
        "replanned",
        "unavoidable",
        "at_target",
        "never_known",
    }
    assert report["feasible"] == all(e["status"] != "unavoidable" for e in report["events"])
    # a sensor range of 0 is refused, naming the parameter
    with pytest.raises(ValueError, match=r"sensor_range_km`: must be a positive finite distance"):
        antroute.Flight("paper-four-threats", planner="optimal", sensor_range_km=0)


def test_fly_prints_both_turn_radii_and_the_eq3_warning(tmp_path):
    out = run("fly", "c172x-slalom", "--planner", "optimal")
    assert out.returncode == 0, out.stderr
    assert "  R_min = 0.47 km (level turn, turn_model = level; eq. 3: 0.23 km)\n" in out.stdout
    assert "warning:" not in out.stdout
    text = antroute.preset_toml("c172x-slalom").replace("max_bank_deg = 30", "max_load_factor = 2")
    path = tmp_path / "n2.toml"
    path.write_text(text)
    out = run("fly", path, "--planner", "optimal")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[1].startswith("  R_min = ") and "turn_model = paper; a level turn:" in lines[1]
    assert lines[2].startswith("  warning: ") and 'uav.turn_model = "level"' in lines[2]


# a radar on a 300 m mast on terrain-ridge's optimal route over the ridge's north end: it sees
# the route there, which must go round it
RIDGE_POP_UP = "at_km=10,center=4.3,16.8,radius=3,height_m=300"


@pytest.mark.parametrize("planner", ["optimal", "aco"])
def test_a_terrain_flight_replans_in_3d_from_the_commit_altitude(tmp_path, planner):
    out = run(
        "fly", "terrain-ridge", "--planner", planner, "--pop-up", RIDGE_POP_UP, "--certify",
        "--json", tmp_path / "f.json", "--animate", tmp_path / "f.gif",
        "--export", f"csv:{tmp_path / 'm.csv'}",
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert "over terrain: flown at" in out.stdout
    result = json.loads((tmp_path / "f.json").read_text())
    flight = result["flight"]
    assert flight["feasible"] is True and flight["status"] == "arrived"
    z, agl = flight["flown_altitudes_m"], flight["flown_agl_m"]
    assert len(z) == len(agl) == len(flight["flown_waypoints"])
    assert flight["min_agl_m"] >= 100.0 - 1e-6
    assert len(flight["route_altitudes_m"]) == len(flight["route"])
    assert len(result["planned_altitudes_m"]) == len(result["planned_waypoints"])
    e = flight["events"][0]
    assert e["status"] == "replanned"
    # the new route starts at the commit state: point, heading and the old route's altitude
    assert e["route_after"][0] == e["commit_point"] == e["route_before"][0]
    assert e["route_after_altitudes_m"][0] == e["commit_altitude_m"]
    assert e["route_before_altitudes_m"][0] == e["commit_altitude_m"]
    assert e["gap_to_optimal"] >= -1e-9
    if planner == "optimal":
        assert e["gap_to_optimal"] == pytest.approx(0.0, abs=1e-9)
    # the flown path: the old route's altitudes up to the commit point, the new one's after
    k = flight["flown_waypoints"].index(e["commit_point"])
    assert z[k:] == e["route_after_altitudes_m"]
    # the export carries the altitudes, checked against the world at the end of the flight
    rows = (tmp_path / "m.csv").read_text().splitlines()
    assert rows[0].split(",")[7:9] == ["alt_m", "agl_m"]
    assert "checked feasible against the world at the end of the flight" in rows[1]
    from PIL import Image

    with Image.open(tmp_path / "f.gif") as gif:
        assert gif.n_frames > 1


def test_the_flight_api_gives_altitudes_over_terrain_and_none_flat():
    flight = antroute.Flight("terrain-valley-radar", planner="optimal")
    point, heading = flight.position
    assert point.tolist() == [-22.0, -2.0] and isinstance(heading, float)
    z = flight.route_altitudes_m
    assert z is not None and len(z) == len(flight.route)
    assert flight.altitude_m == z[0]
    flight.advance(10.0)
    assert min(z) <= flight.altitude_m <= max(z)
    flight.add_radar([0.3, 5.8], 3.0, height_m=900.0)
    flight.advance(1e9)
    report = flight.report
    assert report["feasible"] and report["events"][0]["status"] == "replanned"
    assert report["events"][0]["event"]["radar"]["height_m"] == 900.0
    assert flight.altitude_m == flight.route_altitudes_m[-1]
    flat = antroute.Flight("paper-four-threats", planner="optimal")
    assert flat.altitude_m is None and flat.route_altitudes_m is None
    assert "flown_altitudes_m" not in flat.report
    with pytest.raises(ValueError, match=r"radar\.height_m: takes effect only over terrain"):
        flat.add_radar([2, 3], 3.0, height_m=20.0)


def test_a_pop_up_antenna_height_is_refused_flat_and_out_of_range_in_one_line():
    out = run("fly", "paper-four-threats", "--pop-up", "at_km=40,center=2,3,radius=3,height_m=20")
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "antroute: error: --pop-up 'at_km=40,center=2,3,radius=3,height_m=20': radar.height_m: "
        "takes effect only over terrain (a pop-up's antenna height, for its line of sight); add "
        "a [terrain] table or remove the key"
    ]
    out = run("fly", "terrain-ridge", "--pop-up", "at_km=4,center=2,3,radius=3,height_m=5000")
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "antroute: error: --pop-up 'at_km=4,center=2,3,radius=3,height_m=5000': "
        "radar.height_m: must be from 0 to 1000 m above the ground, got 5000"
    ]
