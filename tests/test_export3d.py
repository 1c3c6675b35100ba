"""Exports of 3D routes (issue 16): every format carries the route's own altitudes, checked by the
independent 3D checker, in the frame `map.alt_reference` names."""

import csv
import io
import itertools
import json

import pytest

import antroute
from antroute.io.export import FRAME_GLOBAL, FRAME_TERRAIN, export, prepare

GEO = "[map]\ngeo_origin = [47.0, 8.0]"


@pytest.fixture(scope="module")
def route3d():
    text = antroute.preset_toml("terrain-valley-radar").replace("[map]", GEO)
    return antroute.plan(antroute.Scenario.from_toml(text, "valley.toml"), planner="optimal")


@pytest.fixture(scope="module")
def route3d_terrain_frame():
    text = antroute.preset_toml("terrain-valley-radar").replace(
        "[map]", GEO + '\nalt_reference = "terrain"'
    )
    return antroute.plan(antroute.Scenario.from_toml(text, "valley.toml"), planner="optimal")


def test_the_exported_waypoints_keep_every_change_of_heading_and_of_climb(route3d):
    m = prepare(route3d)
    alts = route3d.altitudes_m
    kept = [p["index"] for p in m.points]
    assert kept[0] == 0 and kept[-1] == len(alts) - 1
    # between two kept waypoints the route flies one straight 3D leg: its altitudes are linear
    wps = route3d.waypoints
    for a, b in itertools.pairwise(kept):
        for i in range(a + 1, b):
            t = (i - a) / (b - a)
            assert alts[i] == pytest.approx(alts[a] + t * (alts[b] - alts[a]), abs=1e-6)
            x = wps[a][0] + t * (wps[b][0] - wps[a][0])
            assert wps[i][0] == pytest.approx(x, abs=1e-9)
    assert [p["alt_m"] for p in m.points] == pytest.approx([alts[i] for i in kept])
    assert min(p["agl_m"] for p in m.points) >= 100 - 1e-6  # min_clearance_m
    assert m.feasible


def test_qgc_plan_flies_the_altitudes_above_sea_level_or_above_terrain(
    route3d, route3d_terrain_frame, tmp_path
):
    out = tmp_path / "m.plan"
    export(route3d, "qgc-plan", out)
    items = json.loads(out.read_text())["mission"]["items"]
    m = prepare(route3d)
    assert {i["frame"] for i in items} == {FRAME_GLOBAL}
    alts = [p["alt_m"] for p in m.points]
    ground = m.points[-1]["alt_m"] - m.points[-1]["agl_m"]
    # the take-off climbs to the first waypoint's altitude; the landing is on the target's ground
    assert [i["params"][6] for i in items] == pytest.approx([alts[0], *alts, ground])
    assert {i["AltitudeMode"] for i in items} == {2}
    export(route3d_terrain_frame, "qgc-plan", out)
    items = json.loads(out.read_text())["mission"]["items"]
    m = prepare(route3d_terrain_frame)
    assert {i["frame"] for i in items} == {FRAME_TERRAIN}
    agl = [p["agl_m"] for p in m.points]
    assert [i["params"][6] for i in items] == pytest.approx([agl[0], *agl, 0.0])
    assert {i["AltitudeMode"] for i in items} == {4}


def test_wpl_kml_geojson_and_csv_carry_the_altitudes(route3d, tmp_path):
    m = prepare(route3d)
    alts = [p["alt_m"] for p in m.points]
    export(route3d, "wpl", tmp_path / "m.txt")
    lines = (tmp_path / "m.txt").read_text().splitlines()
    home, rows = lines[2], lines[4:-1]  # home, the take-off, the waypoints, the landing
    assert [float(r.split("\t")[10]) for r in rows] == pytest.approx(alts)
    assert {int(r.split("\t")[2]) for r in rows} == {FRAME_GLOBAL}
    # home is the start on its ground, above sea level (not 0 under a route over 200 m ground)
    first = m.points[0]
    assert float(home.split("\t")[10]) == pytest.approx(first["alt_m"] - first["agl_m"])
    assert float(home.split("\t")[10]) > 0
    export(route3d, "kml", tmp_path / "m.kml")
    kml = (tmp_path / "m.kml").read_text()
    assert "<altitudeMode>absolute</altitudeMode>" in kml and "relativeToGround" not in kml
    export(route3d, "geojson", tmp_path / "m.geojson")
    fc = json.loads((tmp_path / "m.geojson").read_text())
    line = next(f for f in fc["features"] if f["properties"]["kind"] == "route")
    assert [c[2] for c in line["geometry"]["coordinates"]] == pytest.approx(route3d.altitudes_m)
    points = [f for f in fc["features"] if f["properties"]["kind"] == "waypoint"]
    assert [f["geometry"]["coordinates"][2] for f in points] == pytest.approx(alts)
    export(route3d, "csv", tmp_path / "m.csv")
    table = list(csv.DictReader(io.StringIO((tmp_path / "m.csv").read_text())))
    assert [float(r["alt_m"]) for r in table] == pytest.approx(alts)
    assert [float(r["agl_m"]) for r in table] == pytest.approx([p["agl_m"] for p in m.points])


def test_a_3d_result_with_tampered_altitudes_is_refused(route3d, tmp_path):
    d = route3d.to_dict()
    d["altitudes_m"] = [a - 300 for a in d["altitudes_m"]]  # into the ground
    with pytest.raises(antroute.io.export.ExportError, match="clearance"):
        prepare(d, source="tampered.json")
    d = route3d.to_dict()
    d["altitudes_m"] = d["altitudes_m"][:-1]
    with pytest.raises(antroute.io.export.ExportError, match="altitudes_m"):
        prepare(d, source="tampered.json")


def test_a_2d_route_keeps_its_cruise_altitude_and_csv_leaves_the_3d_columns_empty(tmp_path):
    text = antroute.preset_toml("paper-threat-free").replace("[map]", GEO)
    r = antroute.plan(antroute.Scenario.from_toml(text), seed=1, iterations=20)
    export(r, "csv", tmp_path / "m.csv")
    table = list(csv.DictReader(io.StringIO((tmp_path / "m.csv").read_text())))
    assert {row["alt_m"] for row in table} == {""} and {row["agl_m"] for row in table} == {""}
