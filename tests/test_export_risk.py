"""The exported missions state the route's detection probability (issue 34): each format carries
the checker's figure of the line it exports, the same as the result's for the lattice route, per
radar where the format has properties; in risk mode also the budget and its violations, and no
radar geofence; over terrain no figure at all."""

import csv
import io
import json
import xml.etree.ElementTree as ET

import pytest

import antroute
from antroute.api.engine import check_route
from antroute.io.export import export

GEO = "[map]\ngeo_origin = [47.0, 8.0]"
KML = "{http://www.opengis.net/kml/2.2}"
BUDGET_KM = 130.0


def risk_scenario(budget: str) -> antroute.Scenario:
    text = antroute.preset_toml("paper-four-threats").replace(
        "detection_at_radius = 0.1", f'detection_at_radius = 0.1\nmode = "risk"\n{budget}'
    )
    return antroute.Scenario.from_toml(text.replace("[map]", GEO), "risk.toml")


@pytest.fixture(scope="module")
def risk_result():
    r = antroute.plan(risk_scenario(f"max_length_km = {BUDGET_KM}"), "optimal", trajectory=True)
    assert r.feasible
    return r.to_dict()


def written(result, fmt, tmp_path, **options):
    out = tmp_path / f"m.{fmt}"
    mission = export(result, fmt, out, **options)
    return mission, out.read_text()


def kml_route_data(text: str) -> dict[str, str]:
    doc = ET.fromstring(text).find(f"{KML}Document")
    route = doc.find(f"{KML}Placemark")
    return {d.get("name"): d.find(f"{KML}value").text for d in route.iter(f"{KML}Data")}


def test_every_format_states_the_risk_mode_routes_detection_and_budget(risk_result, tmp_path):
    d, by_radar = risk_result["detection"], risk_result["detection_by_radar"]
    assert 0.05 < d < 0.5 and len(by_radar) == 4
    said = (f"; detection probability {d:.6g}; risk mode, budget max_length_km = 130, 0 budget "
            "violations; checked feasible against its scenario")  # fmt: skip

    _, text = written(risk_result, "qgc-plan", tmp_path, path="lattice")
    plan = json.loads(text)["antroute"]
    assert plan["detection"] == d and plan["detection_by_radar"] == by_radar
    assert plan["mode"] == "risk" and plan["budget"] == {"max_length_km": BUDGET_KM}
    assert plan["budget_violations"] == 0
    assert plan["note"].endswith(said)

    _, text = written(risk_result, "geojson", tmp_path, path="lattice")
    fc = json.loads(text)
    route = fc["features"][0]["properties"]
    assert route["kind"] == "route" and route["detection"] == d
    assert route["detection_by_radar"] == by_radar and route["budget_violations"] == 0
    assert route["budget"] == {"max_length_km": BUDGET_KM}
    radars = [f["properties"] for f in fc["features"] if f["properties"]["kind"] == "radar"]
    assert [p["detection"] for p in radars] == by_radar
    assert fc["antroute"]["detection"] == d

    _, text = written(risk_result, "kml", tmp_path, path="lattice")
    data = kml_route_data(text)
    assert float(data["detection"]) == d
    assert [float(data[f"detection_radar_{k}"]) for k in range(4)] == by_radar
    assert data["mode"] == "risk" and float(data["max_length_km"]) == BUDGET_KM
    assert data["budget_violations"] == "0"
    description = ET.fromstring(text).find(f"{KML}Document/{KML}description").text
    assert description.endswith(said)

    _, text = written(risk_result, "wpl", tmp_path, path="lattice")
    assert text.splitlines()[1].endswith(said)

    _, text = written(risk_result, "csv", tmp_path, path="lattice")
    assert next(csv.DictReader(io.StringIO(text)))["note"].endswith(said)


def test_a_risk_mode_mission_keeps_the_no_fly_margin_and_fences_no_radar_area(
    risk_result, tmp_path
):
    mission, text = written(risk_result, "qgc-plan", tmp_path, path="lattice")
    # the route flies through radar areas: an exclusion circle there would stop the mission
    assert json.loads(text)["geoFence"]["circles"] == []
    assert "outside every no-fly zone (risk mode: the radar areas are open)" in mission.note


def test_an_exported_trajectory_states_its_own_detection(risk_result, tmp_path):
    mission, text = written(risk_result, "geojson", tmp_path, path="trajectory")
    scenario = risk_scenario(f"max_length_km = {BUDGET_KM}")
    line = check_route(scenario, [tuple(p) for p in mission.line])
    route = json.loads(text)["features"][0]["properties"]
    assert route["path"] == "trajectory"
    assert route["detection"] == line["detection"]
    assert route["detection_by_radar"] == line["detection_by_radar"]


def test_a_risk_mode_route_without_a_budget_says_so(tmp_path):
    r = antroute.plan(risk_scenario(""), "optimal")
    mission, text = written(r, "qgc-plan", tmp_path)
    plan = json.loads(text)["antroute"]
    assert plan["budget"] == {} and plan["detection"] == r.to_dict()["detection"]
    assert "risk mode, budget none (the least risk), 0 budget violations" in mission.note


def test_a_forbid_mode_mission_states_its_detection_and_fences_the_radars(tmp_path):
    text = antroute.preset_toml("paper-four-threats").replace("[map]", GEO)
    r = antroute.plan(antroute.Scenario.from_toml(text, "geo.toml"), seed=1, iterations=20)
    d = r.to_dict()
    mission, text = written(d, "qgc-plan", tmp_path)
    plan = json.loads(text)
    assert plan["antroute"]["detection"] == d["detection"]
    assert plan["antroute"]["detection_by_radar"] == d["detection_by_radar"]
    assert "mode" not in plan["antroute"] and "budget" not in plan["antroute"]
    assert len(plan["geoFence"]["circles"]) == 4
    assert f"; detection probability {d['detection']:.6g}; checked feasible" in mission.note


def test_over_terrain_the_missions_state_the_masked_detection_of_the_3d_checker(tmp_path):
    text = antroute.preset_toml("terrain-valley-radar").replace("[map]", GEO)
    r = antroute.plan(antroute.Scenario.from_toml(text, "valley.toml"), planner="optimal")
    d = r.to_dict()
    assert 0.0 <= d["detection"] < 1.0 and len(d["detection_by_radar"]) >= 1
    mission, text = written(r, "geojson", tmp_path)
    route = json.loads(text)["features"][0]["properties"]
    assert route["detection"] == d["detection"]
    assert route["detection_by_radar"] == d["detection_by_radar"]
    assert f"detection probability {d['detection']:.6g}" in mission.note
    _, text = written(r, "kml", tmp_path)
    assert kml_route_data(text)["detection"] == repr(d["detection"])


def test_a_fleets_geojson_states_each_members_detection(tmp_path):
    from antroute.io.fleet_export import export_fleet

    fleet = antroute.plan(antroute.load_scenario("fleet-four-threats"), "prioritised").to_dict()
    export_fleet(fleet, "geojson", tmp_path / "f.geojson")
    features = json.loads((tmp_path / "f.geojson").read_text())["features"]
    routes = {f["properties"]["member"]: f["properties"] for f in features
              if f["properties"]["kind"] == "route"}  # fmt: skip
    assert len(routes) == len(fleet["members"]) == 4
    for member in fleet["members"]:
        assert routes[member["name"]]["detection"] == member["detection"]
        assert routes[member["name"]]["detection_by_radar"] == member["detection_by_radar"]
