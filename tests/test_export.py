"""Exports read back by the software that consumes them: pymavlink's mission loader, the geojson
and shapely packages, an XML parser for KML, and QGroundControl's required .plan fields."""

import csv
import io
import itertools
import json
import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import antroute
from antroute.io import export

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
    from antroute.api.geo import GeoFrame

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
    assert n == len(idx) + 3  # home, the take-off, the waypoints, the landing
    takeoff, land = loader.wp(1), loader.wp(n - 1)
    lat0, lon0 = geo_result.waypoints_latlon[0]
    assert (takeoff.command, takeoff.x, takeoff.y, takeoff.z) == (
        22,
        pytest.approx(lat0, abs=1e-7),
        pytest.approx(lon0, abs=1e-7),
        100.0,
    )
    lat1, lon1 = geo_result.waypoints_latlon[-1]
    assert (land.command, land.x, land.y, land.z) == (
        21,
        pytest.approx(lat1, abs=1e-7),
        pytest.approx(lon1, abs=1e-7),
        0.0,
    )
    for k, i in enumerate(idx, 2):
        wp = loader.wp(k)
        lat, lon = geo_result.waypoints_latlon[i]
        assert (wp.x, wp.y, wp.z, wp.command, wp.frame) == (
            pytest.approx(lat, abs=1e-7), pytest.approx(lon, abs=1e-7), 100.0, 16, 3,
        )  # fmt: skip
    lines = path.read_text().splitlines()
    assert lines[1].startswith("# antroute: paper-four-threats (aco), the lattice route")
    assert lines[1].endswith("checked feasible against its scenario")
    for line in lines[2:]:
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
    commands = [item["command"] for item in m["items"]]
    assert commands == [22] + [16] * (len(commands) - 2) + [21]  # take-off, waypoints, landing
    for k, item in enumerate(m["items"], 1):
        assert item["type"] == "SimpleItem" and item["frame"] == 3
        assert len(item["params"]) == 7 and item["doJumpId"] == k and item["autoContinue"]
        assert set(item) == {"type", "command", "frame", "params", "doJumpId", "autoContinue",
                             "Altitude", "AltitudeMode", "AMSLAltAboveTerrain"}  # fmt: skip
    fence = plan["geoFence"]
    assert len(fence["circles"]) == 4 and all(not c["inclusion"] for c in fence["circles"])
    assert fence["circles"][0]["circle"]["radius"] == 9000.0
    assert len(fence["polygons"]) == 1 and len(fence["polygons"][0]["polygon"]) == 4


def test_csv_rows_and_every_point(geo_result, tmp_path):
    path = tmp_path / "r.csv"
    export.export(geo_result, "csv", path, every_point=True)
    rows = list(csv.DictReader(path.open()))
    assert len(rows) == len(geo_result.waypoints)
    assert list(rows[0]) == ["index", "x", "y", "x_km", "y_km", "lat", "lon", "alt_m", "agl_m",
                             "heading_deg", "turn_radius_km", "path", "feasible",
                             "note"]  # fmt: skip
    assert {(r["path"], r["feasible"], r["turn_radius_km"]) for r in rows} == {
        ("lattice", "true", "")
    }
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


# --- the flyable trajectory as waypoints -------------------------------------------------------

ROUND_A_RADAR = "\n[[radar]]\ncenter = [1, 1]\nradius = 5\n"


@pytest.fixture(scope="module")
def round_a_radar():
    """The threat-free diagonal with a radar of 5 cells (15 km) on it: the trajectory hugs it
    for 46 degrees."""
    text = antroute.preset_toml("paper-threat-free").replace("[map]", "[map]\n" + GEO)
    scenario = antroute.Scenario.from_toml(text + ROUND_A_RADAR, "round.toml")
    r = antroute.plan(scenario, seed=1, trajectory=True)
    assert r.feasible and r.trajectory["clear"]
    assert max(abs(a["end_angle_deg"] - a["start_angle_deg"]) for a in r.trajectory["arcs"]) > 40
    return r


def _true_pieces(result):
    """The trajectory's straight segments and arcs, rebuilt from its `arcs` (cells, radians)."""
    t = result.trajectory
    cur, pieces = tuple(result.waypoints[0]), []
    for a in t["arcs"]:
        (cx, cy), r = a["center"], a["radius"]
        a0, a1 = math.radians(a["start_angle_deg"]), math.radians(a["end_angle_deg"])
        pieces.append(("line", cur, (cx + r * math.cos(a0), cy + r * math.sin(a0))))
        pieces.append(("arc", (cx, cy), r, a0, a1))
        cur = (cx + r * math.cos(a1), cy + r * math.sin(a1))
    pieces.append(("line", cur, tuple(result.waypoints[-1])))
    return pieces


def _dist_to_segment(p, a, b):
    d = np.subtract(b, a)
    t = np.clip(((p - a) @ d) / max(d @ d, 1e-300), 0.0, 1.0)
    return np.hypot(*(p - (np.asarray(a) + t[:, None] * d)).T)


def _dist_to_path(p, pieces):
    """Distance of each point in ``p`` (n x 2) to the true trajectory."""
    best = np.full(len(p), np.inf)
    for piece in pieces:
        if piece[0] == "line":
            best = np.minimum(best, _dist_to_segment(p, piece[1], piece[2]))
            continue
        _, (cx, cy), r, a0, a1 = piece
        lo, span = min(a0, a1), abs(a1 - a0)
        angle = np.arctan2(p[:, 1] - cy, p[:, 0] - cx)
        within = np.mod(angle - lo, 2 * np.pi) <= span
        radial = np.abs(np.hypot(p[:, 0] - cx, p[:, 1] - cy) - r)
        ends = np.array([[cx + r * math.cos(a), cy + r * math.sin(a)] for a in (a0, a1)])
        to_ends = np.min(np.hypot(*(p[:, None, :] - ends[None]).transpose(2, 0, 1)), axis=1)
        best = np.minimum(best, np.where(within, radial, to_ends))
    return best


@pytest.mark.parametrize("bound_m", [1.0, 10.0, 100.0])
def test_every_trajectory_leg_stays_within_the_deviation_bound(round_a_radar, bound_m):
    m = export.prepare(round_a_radar, max_deviation_m=bound_m)
    assert m.path == "trajectory" and m.feasible
    km = round_a_radar.cell_km
    bound = bound_m / (km * 1e3)  # cells
    pieces = _true_pieces(round_a_radar)
    legs = np.array(m.line)
    t = np.linspace(0.0, 1.0, 201)[:, None]
    worst = 0.0
    for a, b in itertools.pairwise(legs):
        samples = a + t * (b - a)
        worst = max(worst, _dist_to_path(samples, pieces).max())
    # the cross-track error of legs flown straight between the waypoints is within the bound ...
    assert worst <= bound * (1 + 1e-9), (worst * km * 1e3, bound_m)
    # ... and the waypoints are not denser than it needs (vertices lie out to half of it or more)
    assert worst >= bound / 4
    # every point of the true arcs is as close to some leg
    arc = next(p for p in pieces if p[0] == "arc")
    _, (cx, cy), r, a0, a1 = arc
    angles = np.linspace(a0, a1, 2001)
    on_arc = np.column_stack([cx + r * np.cos(angles), cy + r * np.sin(angles)])
    near = np.min([_dist_to_segment(on_arc, a, b) for a, b in itertools.pairwise(legs)],
                  axis=0)  # fmt: skip
    assert near.max() <= bound * (1 + 1e-9)
    # the waypoints round the arc on its outside: no leg cuts into the radar it hugs
    assert all(p["turn_radius"] == pytest.approx(r) for p in m.points[1:-1])
    assert m.points[0]["turn_radius"] is None and m.points[-1]["turn_radius"] is None


def test_a_smaller_bound_takes_more_waypoints(round_a_radar):
    counts = [len(export.prepare(round_a_radar, max_deviation_m=b).points) for b in (100, 10, 1)]
    assert [c - 2 for c in counts] == [4, 12, 35]  # the README's figures
    # the sagitta rule: shares of the 46-degree arc of R = 15 km within 10 m
    arc = round_a_radar.trajectory["arcs"][0]
    sweep = math.radians(abs(arc["end_angle_deg"] - arc["start_angle_deg"]))
    half = math.acos(15_000 / 15_010)
    assert counts[1] - 2 == math.ceil(sweep / (2 * half))


def test_each_format_carries_the_path_and_the_turn_radius(round_a_radar, tmp_path):
    from pymavlink import mavwp

    export.export(round_a_radar, "wpl", tmp_path / "t.waypoints")
    text = (tmp_path / "t.waypoints").read_text()
    assert text.splitlines()[1].startswith("# antroute: paper-threat-free (aco), the flyable "
                                           "trajectory (tangent")  # fmt: skip
    assert "its arcs as waypoints at most 10 m outside them" in text.splitlines()[1]
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(tmp_path / "t.waypoints"))
    m = export.prepare(round_a_radar)
    assert n == len(m.points) + 3  # home, take-off, the waypoints, landing
    # param 2 of a waypoint, the acceptance radius: the deviation bound
    assert {loader.wp(k).param2 for k in range(2, n - 1)} == {10.0}
    n = len(m.points) + 1  # as without the take-off and landing, for the figures below

    export.export(round_a_radar, "qgc-plan", tmp_path / "t.plan")
    plan = json.loads((tmp_path / "t.plan").read_text())
    extra = plan["antroute"]
    assert (extra["path"], extra["feasible"], extra["max_deviation_m"]) == ("trajectory", True, 10)
    radii = extra["turn_radius_km"]
    assert len(radii) == len(plan["mission"]["items"]) == len(m.points) + 2
    radii = radii[1:-1]  # the route's waypoints, between the take-off and the landing
    assert radii[0] is None and radii[-1] is None and radii[1:-1] == pytest.approx([15.0] * (n - 3))

    export.export(round_a_radar, "csv", tmp_path / "t.csv")
    rows = list(csv.DictReader((tmp_path / "t.csv").open()))
    assert [float(r["turn_radius_km"]) for r in rows[1:-1]] == pytest.approx([15.0] * (n - 3))
    assert rows[0]["turn_radius_km"] == "" and {r["path"] for r in rows} == {"trajectory"}

    export.export(round_a_radar, "geojson", tmp_path / "t.geojson")
    fc = json.loads((tmp_path / "t.geojson").read_text())
    route = next(f for f in fc["features"] if f["properties"]["kind"] == "route")
    assert route["properties"]["path"] == "trajectory" and fc["antroute"]["feasible"] is True
    wps = [f for f in fc["features"] if f["properties"]["kind"] == "waypoint"]
    assert wps[1]["properties"]["turn_radius_km"] == pytest.approx(15.0)

    export.export(round_a_radar, "kml", tmp_path / "t.kml")
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    root = ET.parse(tmp_path / "t.kml").getroot()
    assert "flyable trajectory" in root.find("k:Document/k:description", ns).text
    values = root.findall(".//k:Data[@name='turn_radius_km']/k:value", ns)
    assert len(values) == n - 3 and float(values[0].text) == pytest.approx(15.0)


def test_plan_export_defaults_to_the_trajectory_and_path_lattice_keeps_the_corners(tmp_path):
    scenario = tmp_path / "round.toml"
    text = antroute.preset_toml("paper-threat-free").replace("[map]", "[map]\n" + GEO)
    scenario.write_text(text + ROUND_A_RADAR)
    base = ["plan", str(scenario), "--seed", "1", "--quiet", "--trajectory"]
    assert main([*base, "--export", f"csv:{tmp_path / 't.csv'}"]) == 0
    assert main([*base, "--path", "lattice", "--export", f"csv:{tmp_path / 'l.csv'}"]) == 0
    traj = list(csv.DictReader((tmp_path / "t.csv").open()))
    lattice = list(csv.DictReader((tmp_path / "l.csv").open()))
    assert {r["path"] for r in traj} == {"trajectory"} and {r["path"] for r in lattice} == {
        "lattice"
    }
    assert "the lattice route, its turn points" in lattice[0]["note"]
    # without --trajectory the default is the lattice route; --path trajectory computes it
    assert main([*base[:-1], "--export", f"csv:{tmp_path / 'd.csv'}"]) == 0
    assert {r["path"] for r in csv.DictReader((tmp_path / "d.csv").open())} == {"lattice"}
    argv = [*base[:-1], "--path", "trajectory", "--export", f"csv:{tmp_path / 'p.csv'}"]
    assert main(argv) == 0
    assert [r["x"] for r in csv.DictReader((tmp_path / "p.csv").open())] == [r["x"] for r in traj]


def test_every_point_of_the_trajectory_is_its_sampled_polyline(round_a_radar):
    m = export.prepare(round_a_radar, every_point=True)
    assert m.line == [tuple(p) for p in round_a_radar.trajectory["points"]]
    assert m.feasible


@pytest.mark.parametrize("bad", ["0", "nan", "1e9", "-5"])
def test_max_deviation_is_validated(round_a_radar, tmp_path, capsys, bad):
    path = tmp_path / "r.json"
    path.write_text(round_a_radar.to_json())
    argv = ["export", str(path), "--format", "csv", "--out", str(tmp_path / "x.csv")]
    assert main([*argv, "--max-deviation-m", bad]) == 2
    err = capsys.readouterr().err
    assert f"{path}: --max-deviation-m: must be in [0.1, 10000] metres, got {float(bad)!r}" in err
    assert not (tmp_path / "x.csv").exists()


# --- no unsafe mission from a tampered or broken result file ----------------------------------


def main(argv):
    from antroute.cli import main as cli_main

    return cli_main([str(a) for a in argv])


def _export_tampered(tmp_path, capsys, data, *extra, fmt="wpl", text=None):
    """Write ``data`` (or ``text``) as a result file and export it; (exit code, stderr, out)."""
    path = tmp_path / "r.json"
    path.write_text(text if text is not None else json.dumps(data))
    out = tmp_path / f"out.{fmt}"
    code = main(["export", path, "--format", fmt, "--out", out, *extra])
    err = capsys.readouterr().err
    return code, err.replace(str(path), "r.json"), out


@pytest.fixture
def result_dict(geo_result):
    return json.loads(geo_result.to_json())


def _turn(r):
    """An interior waypoint where the heading changes."""
    h = r["headings_deg"]
    return next(i for i in range(1, len(h)) if abs(h[i] - h[i - 1]) > 1e-9)


def test_changed_headings_alone_are_refused(result_dict, tmp_path, capsys):
    # hiding a turn dropped the turn point from the export: a leg cut the corner past a radar
    k = _turn(result_dict)
    before = result_dict["headings_deg"][k]
    result_dict["headings_deg"][k] = result_dict["headings_deg"][k - 1]
    code, err, out = _export_tampered(tmp_path, capsys, result_dict)
    assert code == 2 and not out.exists()
    assert err == (
        f"antroute: error: r.json: headings_deg[{k}]: {result_dict['headings_deg'][k]:g} is not "
        f"the heading of leg {k} from its waypoints ({before:g}); the file was changed\n"
    )


def _with_headings(r):
    pts = r["waypoints"]
    r["headings_deg"] = [math.degrees(math.atan2(b[1] - a[1], b[0] - a[0])) % 360
                         for a, b in itertools.pairwise(pts)]  # fmt: skip
    return r


def test_a_waypoint_moved_into_a_radar_area_is_refused(result_dict, tmp_path, capsys):
    # radar 0 of paper-four-threats: centre (-4, 0), radius 3; move a waypoint 2.88 cells from
    # it, with consistent headings
    k = _turn(result_dict)
    result_dict["waypoints"][k] = [-4.0, 2.88]
    code, err, out = _export_tampered(tmp_path, capsys, _with_headings(result_dict))
    assert code == 2 and not out.exists()
    assert re.fullmatch(
        rf"antroute: error: r\.json: the route's leg {k - 1} \(waypoints {k - 1} to {k}\) enters "
        r"radar 0 \(radius 9 km\) by [0-9.]+ km \(and \d+ more\); refusing to export an "
        r"infeasible route \(--allow-infeasible exports it, marked as infeasible in the "
        r"mission\)\n",
        err,
    ), err


def test_an_infeasible_astar_result_is_refused_and_allowed_only_marked(tmp_path, capsys):
    text = antroute.preset_toml("paper-four-threats").replace(
        "origin = [-16, -16]", "origin = [-16, -16]\n" + GEO
    )
    r = antroute.plan(antroute.Scenario.from_toml(text, "geo.toml"), "astar")
    assert not r.feasible and r.turn_violations > 0
    data = r.to_dict()
    code, err, _ = _export_tampered(tmp_path, capsys, data)
    assert code == 2
    assert "the route's leg 1 (waypoints 1 to 2) turns 45 deg from leg 0 (turn limit 30 deg)" in err
    marks = {
        "wpl": lambda t: t.splitlines()[1],
        "kml": lambda t: ET.fromstring(t).find("{http://www.opengis.net/kml/2.2}Document/"
                                               "{http://www.opengis.net/kml/2.2}description").text,
        "geojson": lambda t: json.loads(t)["antroute"]["note"],
        "qgc-plan": lambda t: json.loads(t)["antroute"]["note"],
        "csv": lambda t: next(csv.DictReader(io.StringIO(t)))["note"],
    }  # fmt: skip
    for fmt, mark in marks.items():
        code, err, out = _export_tampered(tmp_path, capsys, data, "--allow-infeasible", fmt=fmt)
        assert code == 0, err
        assert "NOT FEASIBLE, exported with --allow-infeasible: the route's leg 1" in mark(
            out.read_text()
        ), fmt
        assert err.startswith(f"antroute: warning: {out}: antroute: paper-four-threats (astar)")
    assert json.loads((tmp_path / "out.qgc-plan").read_text())["antroute"]["feasible"] is False
    assert next(csv.DictReader((tmp_path / "out.csv").open()))["feasible"] == "false"


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda r: r["scenario_definition"]["map"].update(cruise_alt_m=float("nan")),
         "r.json: scenario_definition.map.cruise_alt_m: must be a finite number, got nan"),
        (lambda r: r["scenario_definition"]["map"].update(geo_origin=[89.9, 8.0]),
         "r.json: scenario_definition: map.geo_origin: "),
        (lambda r: r["scenario_definition"]["map"].update(geo_origin=[float("nan"), 8.0]),
         "r.json: scenario_definition.map.geo_origin[0]: must be a finite number, got nan"),
        (lambda r: r["scenario_definition"]["radar"][0].update(radius=-3),
         "r.json: scenario_definition: radar[0].radius: "),
        (lambda r: r.update(scenario_definition="paper-four-threats"),
         "r.json: scenario_definition: must be the scenario as a JSON object; got str "
         "'paper-four-threats'"),
        (lambda r: r["waypoints"].__setitem__(3, [float("nan"), 2.0]),
         "r.json: waypoints[3]: must be finite, got [nan, 2.0]"),
        (lambda r: r["waypoints"].__setitem__(3, [1.0, 2.0, 7.0]),
         "r.json: waypoints[3]: must be [x, y], two numbers; got [1.0, 2.0, 7.0]"),
        (lambda r: r["waypoints"].__setitem__(3, ["1", 2]),
         "r.json: waypoints[3]: must be [x, y], two numbers; got ['1', 2]"),
        (lambda r: r.pop("waypoints"), "r.json: waypoints: must be a list of [x, y] in cells; "
         "missing"),
        (lambda r: r.update(waypoints=r["waypoints"][:1]),
         "r.json: waypoints: a route needs at least 2 waypoints, got 1"),
        (lambda r: r.pop("headings_deg"), "r.json: headings_deg: must list one heading per leg"),
        (lambda r: r["headings_deg"].pop(), "r.json: headings_deg: must list one heading per leg"),
        (lambda r: r["headings_deg"].__setitem__(0, None),
         "r.json: headings_deg[0]: must be a finite number, got None"),
        (lambda r: r.update(status="no_path"),
         "r.json: status: the result has no route to export (no_path)"),
        (lambda r: r.update(planner="<script>"),
         "r.json: planner: must be one of aco, "),
    ],
)  # fmt: skip
def test_broken_result_files_get_one_line(result_dict, tmp_path, capsys, change, message):
    change(result_dict)
    code, err, out = _export_tampered(tmp_path, capsys, result_dict)
    assert code == 2 and not out.exists()
    assert err.startswith(f"antroute: error: {message}"), err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_far_off_waypoints_are_refused_by_the_checker(result_dict, tmp_path, capsys):
    result_dict["waypoints"][3] = [1e300, 2.0]
    code, err, _ = _export_tampered(tmp_path, capsys, _with_headings(result_dict))
    assert code == 2
    assert "the route's waypoint 3 (1.000e300, 2) lies off the map by 3.000e300 km" in err
    # and no trajectory is computed for it, even when allowed
    code, err, _ = _export_tampered(tmp_path, capsys, result_dict, "--allow-infeasible", "--path",
                                    "trajectory")  # fmt: skip
    assert code == 2
    assert "--path trajectory: parameter `waypoints[3]`: lies off the map" in err


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[1, 2]", "r.json: not a result of `antroute plan --json` or `antroute fly --json`"),
        ("{", "r.json:1: not a result JSON file: Expecting property name"),
        ("[" * 100_000 + "]" * 100_000, "r.json: not a result JSON file: nested too deeply"),
        ("\udcff", "r.json: not a result JSON file: not UTF-8 text"),
    ],
)
def test_files_that_are_not_results(tmp_path, capsys, text, message):
    path = tmp_path / "r.json"
    path.write_bytes(b"\xff\xfe" if text == "\udcff" else text.encode())
    code = main(["export", path, "--format", "wpl", "--out", tmp_path / "x.wpl"])
    err = capsys.readouterr().err.replace(str(path), "r.json")
    assert code == 2 and err.startswith(f"antroute: error: {message}"), err


def test_device_files_are_not_read(tmp_path, capsys):
    code = main(["export", "/dev/zero", "--format", "wpl", "--out", tmp_path / "x.wpl"])
    assert code == 2
    assert capsys.readouterr().err == (
        "antroute: error: /dev/zero: not a regular file (a device, pipe or folder); a result "
        "file is a regular file of at most 64 MiB\n"
    )


def test_control_characters_in_names_give_kml_that_parses(result_dict, tmp_path, capsys):
    result_dict["scenario_definition"]["name"] = "a\x01b\x1b[31m<&>\x7f"
    code, err, out = _export_tampered(tmp_path, capsys, result_dict, fmt="kml")
    assert code == 0, err
    root = ET.parse(out).getroot()
    name = root.find(
        "{http://www.opengis.net/kml/2.2}Document/{http://www.opengis.net/kml/2.2}name"
    )
    assert name.text == "a\\x01b\\x1b[31m<&>\\x7f (aco)"
    # the WPL comment and the CSV note hold no control character (a newline would end the line)
    result_dict["scenario_definition"]["name"] = "a\x01b\nc"
    for fmt in ("wpl", "csv"):
        code, err, out = _export_tampered(tmp_path, capsys, result_dict, fmt=fmt)
        assert code == 0, err
        text = out.read_text()
        assert "\x01" not in text and "a\\x01b\\x0ac" in text, fmt
    assert len(text.splitlines()) == len(export.waypoint_indices(result_dict)) + 1
