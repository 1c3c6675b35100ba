"""Exports as whole missions for ground stations: placed on the earth for one export
(``--geo-origin``), a take-off and an end around the route, geofences grown by their margins,
and the note of a plan's trajectory."""

import json

import pytest
from cli_run import antroute as run_cli

import antroute
from antroute.io import export

GEO = "geo_origin = [47.0, 8.0]"


@pytest.fixture(scope="module")
def geo_result():
    text = antroute.preset_toml("paper-four-threats").replace(
        "origin = [-16, -16]", "origin = [-16, -16]\n" + GEO
    )
    text += "\n[[no_fly]]\npolygon = [[0, 10], [3, 10], [3, 13], [0, 13]]\n"
    return antroute.plan(antroute.Scenario.from_toml(text, "geo.toml"), seed=1)


def test_export_geo_origin_places_a_scenario_without_one(tmp_path):
    result = tmp_path / "r.json"
    assert run_cli("plan", "paper-four-threats", "--json", str(result), "--quiet").returncode == 0
    plan = tmp_path / "r.plan"
    done = run_cli(
        "export", str(result), "--format", "qgc-plan", "--out", str(plan), "--geo-origin", "47,8"
    )
    assert done.returncode == 0, done.stderr
    mission = json.loads(plan.read_text())
    lat, lon, _ = mission["mission"]["plannedHomePosition"]
    # the start (-11, -14) cells of 3 km lies south-west of the origin
    assert 46.5 < lat < 47.0 and 7.4 < lon < 8.0


def test_export_geo_origin_out_of_range_names_the_flag(tmp_path):
    result = tmp_path / "r.json"
    assert run_cli("plan", "paper-four-threats", "--json", str(result), "--quiet").returncode == 0
    done = run_cli(
        "export", str(result), "--format", "kml", "--out", str(tmp_path / "r.kml"),
        "--geo-origin", "95,8",
    )  # fmt: skip
    assert done.returncode == 2
    assert done.stderr.strip() == (
        f"antroute: error: {result}: --geo-origin: map.geo_origin: the latitude must be in "
        "[-90, 90] degrees, got 95"
    )
    assert not (tmp_path / "r.kml").exists()


def test_trajectory_export_of_a_plan_says_checked_against_its_scenario(tmp_path):
    toml = antroute.preset_toml("paper-four-threats").replace(
        "[map]", "[map]\ngeo_origin = [47.0, 8.0]", 1
    )
    r = antroute.plan(antroute.Scenario.from_toml(toml), seed=0, trajectory=True)
    mission = export.export(r, "wpl", tmp_path / "m.waypoints")
    assert mission.path == "trajectory"
    assert mission.note.endswith("; checked feasible against its scenario")
    assert "end of the flight" not in mission.note


def test_mission_end_and_takeoff_options_shape_the_mission(geo_result, tmp_path):
    out = tmp_path / "m.plan"
    commands = {}
    for end in ["land", "rtl", "loiter", "none"]:
        export.export(geo_result, "qgc-plan", out, mission_end=end)
        commands[end] = [i["command"] for i in json.loads(out.read_text())["mission"]["items"]]
    assert commands["land"][0] == 22 and commands["land"][-1] == 21
    assert commands["rtl"][-1] == 20 and commands["none"][-1] == 16
    assert commands["loiter"][-1] == 17
    export.export(geo_result, "qgc-plan", out, mission_end="loiter")
    loiter = json.loads(out.read_text())["mission"]["items"][-1]
    assert loiter["params"][2] == pytest.approx(geo_result.r_min_km * 1e3)  # the tightest circle
    export.export(geo_result, "qgc-plan", out, takeoff=False, mission_end="none")
    items = json.loads(out.read_text())["mission"]["items"]
    assert {i["command"] for i in items} == {16}
    with pytest.raises(export.ExportError, match="parameter `mission_end`: must be one of land"):
        export.export(geo_result, "qgc-plan", out, mission_end="crash")


def test_geofence_keeps_each_area_grown_by_its_margin(tmp_path):
    from shapely.geometry import LineString, Point, Polygon

    from antroute.api.geo import GeoFrame

    toml = antroute.preset_toml("paper-four-threats").replace(
        "[map]",
        "[[no_fly]]\npolygon = [[0, -6], [4, -6], [4, -3]]\n[map]\ngeo_origin = [47.0, 8.0]",
        1,
    )
    toml = toml.replace("[threat]\n", "[threat]\nmargin_km = 1.5\n", 1)
    r = antroute.plan(antroute.Scenario.from_toml(toml), "optimal")
    assert r.feasible
    export.export(r, "qgc-plan", tmp_path / "m.plan")
    fence = json.loads((tmp_path / "m.plan").read_text())["geoFence"]
    assert fence["circles"][0]["circle"]["radius"] == pytest.approx(9000.0 + 1500.0)
    frame = GeoFrame(r.scenario_definition)
    ring = [frame.from_latlon(lat, lon) for lat, lon in fence["polygons"][0]["polygon"]]
    grown = Polygon([(x * 3.0, y * 3.0) for x, y in ring])  # km
    zone = Polygon([(0, -18), (12, -18), (12, -9)])
    # the fence lies within the zone grown by the margin and holds the zone grown a little less
    assert zone.buffer(1.5 + 1e-4, quad_segs=256).contains(grown)
    assert grown.contains(zone.buffer(1.45))
    # so the route, which keeps 1.5 km from the zone, never crosses the fence
    route = LineString([(x * 3.0, y * 3.0) for x, y in r.waypoints])
    assert not route.crosses(grown) and not route.within(grown)
    for (lat, lon), c in zip(
        [c["circle"]["center"] for c in fence["circles"]],
        r.scenario_definition["radar"],
        strict=True,
    ):
        assert frame.from_latlon(lat, lon) == pytest.approx(tuple(c["center"]), abs=1e-9)
        assert route.distance(Point(c["center"][0] * 3.0, c["center"][1] * 3.0)) >= 10.5 - 1e-6
