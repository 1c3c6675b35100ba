"""Exports read back by the software that consumes them: pymavlink's mission loader, the geojson
and shapely packages, an XML parser for KML, and QGroundControl's required .plan fields."""

import csv
import json
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

import antroute
from antroute import export

GEO = "geo_origin = [47.0, 8.0]"


@pytest.fixture(scope="module")
def geo_result(tmp_path_factory):
    text = antroute.preset_toml("paper-four-threats").replace(
        "origin = [-16, -16]", "origin = [-16, -16]\n" + GEO
    )
    text += "\n[[no_fly]]\npolygon = [[0, 10], [3, 10], [3, 13], [0, 13]]\n"
    scenario = antroute.Scenario.from_toml(text, "geo.toml")
    return antroute.plan(scenario, seed=1)


def test_geo_referenced_results_carry_latitude_and_longitude(geo_result):
    ll = geo_result.waypoints_latlon
    assert len(ll) == len(geo_result.waypoints)
    assert all(46 < lat < 48 and 7 < lon < 9 for lat, lon in ll)
    # the origin cell (0, 0) is the geo origin itself
    from antroute.geo import GeoFrame

    frame = GeoFrame(geo_result.scenario_definition)
    assert frame.to_latlon(0, 0) == pytest.approx((47.0, 8.0), abs=1e-12)
    for x, y in geo_result.waypoints:
        assert frame.from_latlon(*frame.to_latlon(x, y)) == pytest.approx((x, y), abs=1e-9)
    # 1 cell east is 3 km east
    lat, lon = frame.to_latlon(1, 0)
    assert lat == pytest.approx(47.0, abs=1e-3) and (lon - 8.0) * 111.32 * 0.682 == pytest.approx(
        3.0, rel=0.01
    )


def test_wpl_loads_in_pymavlink(geo_result, tmp_path):
    from pymavlink import mavwp

    path = tmp_path / "m.waypoints"
    export.export(geo_result, "wpl", path)
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(path))
    idx = export.waypoint_indices(geo_result.to_dict())
    assert n == len(idx) + 1  # home first
    for k, i in enumerate(idx, 1):
        wp = loader.wp(k)
        lat, lon = geo_result.waypoints_latlon[i]
        assert (wp.x, wp.y, wp.z, wp.command, wp.frame) == (
            pytest.approx(lat, abs=1e-7), pytest.approx(lon, abs=1e-7), 100.0, 16, 3,
        )  # fmt: skip
    for line in path.read_text().splitlines()[1:]:
        assert len(line.split("\t")) == 12


def test_geojson_validates_and_round_trips(geo_result, tmp_path):
    import geojson
    from shapely.geometry import shape

    path = tmp_path / "r.geojson"
    export.export(geo_result, "geojson", path)
    fc = geojson.loads(path.read_text())
    assert fc.is_valid, fc.errors()
    kinds = [f["properties"]["kind"] for f in fc["features"]]
    assert kinds.count("route") == 1 and kinds.count("radar") == 4 and kinds.count("no_fly") == 1
    for f in fc["features"]:
        assert shape(f["geometry"]).is_valid
    route = next(f for f in fc["features"] if f["properties"]["kind"] == "route")
    for (lon, lat), (lat0, lon0) in zip(route["geometry"]["coordinates"],
                                        geo_result.waypoints_latlon, strict=True):  # fmt: skip
        assert (lat, lon) == pytest.approx((lat0, lon0), abs=1e-6)  # geojson keeps 6 decimals
    radar = next(f for f in fc["features"] if f["properties"]["kind"] == "radar")
    assert radar["properties"]["radius_km"] == 9.0


def test_kml_parses_and_coordinates_round_trip(geo_result, tmp_path):
    path = tmp_path / "r.kml"
    export.export(geo_result, "kml", path)
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    root = ET.parse(path).getroot()
    line = root.find(".//k:LineString/k:coordinates", ns).text.split()
    got = [tuple(map(float, c.split(","))) for c in line]
    assert len(got) == len(geo_result.waypoints_latlon)
    for (lon, lat, alt), (lat0, lon0) in zip(got, geo_result.waypoints_latlon, strict=True):
        assert (lat, lon, alt) == pytest.approx((lat0, lon0, 100.0), abs=1e-6)
    assert len(root.findall(".//k:Polygon", ns)) == 5


def test_qgc_plan_has_the_fields_qgroundcontrol_requires(geo_result, tmp_path):
    path = tmp_path / "r.plan"
    export.export(geo_result, "qgc-plan", path)
    plan = json.loads(path.read_text())
    assert (plan["fileType"], plan["version"], plan["groundStation"]) == ("Plan", 1, "antroute")
    m = plan["mission"]
    for key in ["version", "firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed",
                "plannedHomePosition", "items"]:  # fmt: skip
        assert key in m
    assert m["version"] == 2 and m["vehicleType"] == 1
    for k, item in enumerate(m["items"], 1):
        assert item["type"] == "SimpleItem" and item["command"] == 16 and item["frame"] == 3
        assert len(item["params"]) == 7 and item["doJumpId"] == k and item["autoContinue"]
    fence = plan["geoFence"]
    assert len(fence["circles"]) == 4 and all(not c["inclusion"] for c in fence["circles"])
    assert fence["circles"][0]["circle"]["radius"] == 9000.0
    assert len(fence["polygons"]) == 1 and len(fence["polygons"][0]["polygon"]) == 4


def test_csv_rows_and_every_point(geo_result, tmp_path):
    path = tmp_path / "r.csv"
    export.export(geo_result, "csv", path, every_point=True)
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == len(geo_result.waypoints)
    assert list(rows[0]) == ["index", "x", "y", "x_km", "y_km", "lat", "lon", "heading_deg"]
    assert float(rows[0]["x_km"]) == -33.0 and float(rows[-1]["y"]) == 15.0
    turns = export.waypoint_indices(geo_result.to_dict())
    assert turns[0] == 0 and turns[-1] == len(geo_result.waypoints) - 1
    assert len(turns) < len(rows)


def test_export_cli_and_plan_export(geo_result, tmp_path):
    result = tmp_path / "r.json"
    result.write_text(geo_result.to_json())
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "export", result, "--format", "kml", "--out",
         tmp_path / "r.kml"], capture_output=True, text=True,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "r.kml").read_text().startswith("<?xml")


def test_exports_in_degrees_need_a_geo_origin(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "plan", "paper-four-threats", "--iterations", "5",
         "--export", f"wpl:{tmp_path / 'x.wpl'}"], capture_output=True, text=True,
    )  # fmt: skip
    assert out.returncode == 2
    assert "map.geo_origin: the scenario is not geo-referenced" in out.stderr


@pytest.mark.parametrize(
    ("origin", "message"),
    [
        ("[95.0, 8.0]", "the latitude must be in [-90, 90] degrees, got 95"),
        ("[47.0, 200.0]", "the longitude must be in [-180, 180] degrees, got 200"),
        ("[84.8, 0.0]", "keep it within 2000 km of the origin and below latitude 85"),
    ],
)
def test_absurd_geographic_extent_is_refused(origin, message):
    text = antroute.preset_toml("paper-four-threats").replace(
        "origin = [-16, -16]", f"origin = [-16, -16]\ngeo_origin = {origin}"
    )
    with pytest.raises(antroute.ScenarioError, match=r"map\.geo_origin: ") as e:
        antroute.Scenario.from_toml(text, "g.toml")
    assert message in str(e.value)


def geojson_scenario():
    def point(lat, lon, **props):
        geometry = {"type": "Point", "coordinates": [lon, lat]}
        return {"type": "Feature", "geometry": geometry, "properties": props}

    return {
        "type": "FeatureCollection",
        "antroute": {"name": "alps", "uav": {"speed_kmh": 900, "max_load_factor": 4}},
        "features": [
            point(46.50, 7.50, role="start"),
            point(46.95, 8.40, role="target"),
            point(46.70, 7.95, radius_km=12),
            point(46.85, 7.70, radius_km=8),
            {"type": "Feature", "properties": {},
             "geometry": {"type": "Polygon", "coordinates": [[[8.10, 46.55], [8.25, 46.55],
                                                              [8.25, 46.65], [8.10, 46.55]]]}},
        ],
    }  # fmt: skip


def test_geojson_scenario_plan_export_round_trip(tmp_path):
    import geojson

    path = tmp_path / "alps.geojson"
    path.write_text(json.dumps(geojson_scenario()))
    s = antroute.load_scenario(path)
    d = json.loads(s.to_json())
    assert d["name"] == "alps" and d["map"]["geo_origin"] == [46.5, 7.5]
    assert d["start"] == [0, 0] and len(d["radar"]) == 2 and len(d["no_fly"]) == 1
    assert d["radar"][0]["radius"] == pytest.approx(4.0)  # 12 km of 3 km cells
    r = antroute.plan(s, seed=2)
    assert r.feasible and r.waypoints_latlon[0] == pytest.approx([46.5, 7.5], abs=1e-9)
    out = tmp_path / "r.geojson"
    export.export(r, "geojson", out, every_point=True)
    fc = geojson.loads(out.read_text())
    wps = [f for f in fc["features"] if f["properties"]["kind"] == "waypoint"]
    for f, (lat, lon) in zip(wps, r.waypoints_latlon, strict=True):
        assert f["geometry"]["coordinates"] == pytest.approx([lon, lat], abs=1e-6)


def test_toml_keys_in_degrees_are_projected(tmp_path):
    text = antroute.preset_toml("paper-four-threats").replace(
        "origin = [-16, -16]", "origin = [-16, -16]\n" + GEO
    )
    text = text.replace(
        "center = [-4, 0]\nradius = 3", "center_latlon = [47.0, 8.0]\nradius_km = 9"
    )
    path = tmp_path / "deg.toml"
    path.write_text(text)
    d = json.loads(antroute.load_scenario(path).to_json())
    assert d["radar"][0]["center"] == pytest.approx([0, 0], abs=1e-9)
    assert d["radar"][0]["radius"] == 3.0
    bad = tmp_path / "nogeo.toml"
    bad.write_text(text.replace(GEO, ""))
    with pytest.raises(antroute.ScenarioError, match=r"map\.geo_origin: needed to place keys"):
        antroute.load_scenario(bad)


def test_trajectory_in_the_json_and_the_plot(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "plan", "paper-four-threats", "--trajectory",
         "--json", tmp_path / "t.json", "--plot", tmp_path / "t.png"],
        capture_output=True, text=True,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    data = json.loads((tmp_path / "t.json").read_text())
    t = data["trajectory"]
    assert t["source"] == "tangent" and t["clear"]
    assert data["trajectory_length_km"] == pytest.approx(data["bound_length_km"], rel=0.005)
    assert data["bound_length_km"] == pytest.approx(36.46 * 3, abs=0.05)
    assert t["points"][0] == [-11, -14] and t["points"][-1] == [11, 15]
    gaps = [((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2) ** 0.5
            for a, b in zip(t["points"], t["points"][1:], strict=False)]  # fmt: skip
    assert max(gaps) <= 0.1 + 1e-9
    for arc in t["arcs"]:
        assert set(arc) == {"center", "radius", "start_angle_deg", "end_angle_deg"}
        assert arc["radius"] >= data["r_min_km"] / 3 - 1e-9
    assert "flyable trajectory (tangent): 109.39 km; continuous bound 109.39 km" in out.stdout
    assert (tmp_path / "t.png").stat().st_size > 20_000
