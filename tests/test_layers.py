"""GIS layers in scenarios (issue 19): `[[no_fly]] file = ...` and `[[radar]] file = ...` read
through pyogrio from GeoPackage, Shapefile and GeoJSON, projected onto the grid, planned from the
CLI and the Python API; every refusal one line naming the file and the key, exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import antroute

pyogrio = pytest.importorskip("pyogrio")
# layers without a CRS hold cell coordinates; pyogrio warns that they have none
pytestmark = pytest.mark.filterwarnings("ignore:'crs' was not provided")
shapely = pytest.importorskip("shapely")

ZONES = [
    [[6.0, 2.0], [9.0, 2.0], [9.0, 14.0], [6.0, 14.0]],
    [[12.0, 6.0], [15.0, 6.0], [15.0, 18.0], [12.0, 18.0]],
]
MAP = 'name = "layers"\nstart = [1, 1]\ntarget = [18, 17]\n[map]\ncells = [20, 20]\n'
MAP += "cell_km = 3.0\norigin = [0, 0]\n"
UAV = "[uav]\nheadings = 8\nturn_limit_deg = 180\n"
HEAD = MAP + UAV
#: A geo-referenced map: its cell (x, y) lies x * 3 km east and y * 3 km north of (33, -98).
GEO = MAP + "geo_origin = [33.0, -98.0]\n" + UAV


def write_layer(path, geometries, fields=None, crs=None, layer=None, driver=None, append=False):
    fields = fields or {}
    pyogrio.raw.write(
        str(path),
        np.array([shapely.to_wkb(g) for g in geometries], dtype=object),
        [np.asarray(v) for v in fields.values()],
        list(fields),
        layer=layer,
        driver=driver,
        geometry_type=geometries[0].geom_type,
        crs=crs,
        append=append,
    )


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *args], capture_output=True, text=True, cwd=cwd
    )


def route(scenario, planner="astar"):
    r = antroute.plan(scenario, planner, seed=1)
    assert r.feasible, r.termination
    return r.waypoints, r.length_cells


def toml_zones(zones, key="polygon"):
    return "".join(f"[[no_fly]]\n{key} = {json.dumps(z)}\n" for z in zones)


def test_a_geopackage_of_cell_polygons_plans_as_the_same_toml_polygons(tmp_path):
    write_layer(tmp_path / "zones.gpkg", [shapely.Polygon(z) for z in ZONES], layer="zones")
    (tmp_path / "layer.toml").write_text(HEAD + '[[no_fly]]\nfile = "zones.gpkg"\n')
    (tmp_path / "listed.toml").write_text(HEAD + toml_zones(ZONES))
    layered = antroute.load_scenario(tmp_path / "layer.toml")
    listed = antroute.load_scenario(tmp_path / "listed.toml")
    zones = json.loads(layered.to_json())["no_fly"]
    assert [z["polygon"] for z in zones] == ZONES
    assert [z["name"] for z in zones] == ["zones 1", "zones 2"]
    for planner in ("astar", "optimal", "theta-star"):
        assert route(layered, planner) == route(listed, planner)
    # the zones matter: without them the route is shorter
    free = antroute.api.scenario_from_text(HEAD, "free.toml")
    assert route(free)[1] < route(listed)[1] - 1

    done = cli("plan", "layer.toml", "--planner", "astar", "--json", "r.json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    result = json.loads((tmp_path / "r.json").read_text())
    assert [list(p) for p in result["waypoints"]] == [list(p) for p in route(listed)[0]]


def test_a_geojson_layer_in_degrees_plans_as_polygon_latlon(tmp_path):
    from antroute.api.geo import GeoFrame

    frame = GeoFrame({"name": "g", "map": {"geo_origin": [33.0, -98.0], "cell_km": 3.0}})
    latlon = [[list(frame.to_latlon(x, y)) for x, y in z] for z in ZONES]
    features = [
        {
            "type": "Feature",
            "properties": {"name": f"zone {k}"},
            "geometry": {
                "type": "Polygon",
                "coordinates": [[[lon, lat] for lat, lon in [*ring, ring[0]]]],
            },
        }
        for k, ring in enumerate(latlon)
    ]
    (tmp_path / "zones.geojson").write_text(
        json.dumps({"type": "FeatureCollection", "features": features})
    )
    (tmp_path / "layer.toml").write_text(
        GEO + '[[no_fly]]\nfile = "zones.geojson"\nname_field = "name"\n'
    )
    (tmp_path / "listed.toml").write_text(GEO + toml_zones(latlon, "polygon_latlon"))
    layered = antroute.load_scenario(tmp_path / "layer.toml")
    listed = antroute.load_scenario(tmp_path / "listed.toml")
    zones = json.loads(layered.to_json())["no_fly"]
    assert [z["name"] for z in zones] == ["zone 0", "zone 1"]
    got = np.array([z["polygon"] for z in zones])
    assert np.allclose(got, np.array(ZONES), atol=1e-6)
    assert route(layered, "optimal") == route(listed, "optimal")


def test_a_shapefile_in_utm_is_reprojected_onto_the_grid(tmp_path):
    from pyproj import Transformer

    from antroute.api.geo import GeoFrame

    frame = GeoFrame({"name": "g", "map": {"geo_origin": [33.0, -98.0], "cell_km": 3.0}})
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32614", always_xy=True)
    utm = []
    for z in ZONES:
        ring = [frame.to_latlon(x, y) for x, y in z]
        utm.append([to_utm.transform(lon, lat) for lat, lon in ring])
    write_layer(
        tmp_path / "zones.shp",
        [shapely.Polygon(z) for z in utm],
        {"kind": np.array(["restricted", "danger"], dtype=object)},
        crs="EPSG:32614",
    )
    (tmp_path / "s.toml").write_text(
        GEO + '[[no_fly]]\nfile = "zones.shp"\nwhere = "kind = \'danger\'"\n'
    )
    zones = json.loads(antroute.load_scenario(tmp_path / "s.toml").to_json())["no_fly"]
    assert len(zones) == 1, "the filter keeps the second feature only"
    # the same square (a Shapefile turns outer rings clockwise)
    got, wanted = shapely.Polygon(zones[0]["polygon"]), shapely.Polygon(ZONES[1])
    assert got.symmetric_difference(wanted).area < 1e-9


def test_radars_from_a_point_layer_with_a_radius_attribute(tmp_path):
    points = [shapely.Point(5.0, 12.0), shapely.Point(14.0, 4.0)]
    write_layer(
        tmp_path / "radars.gpkg",
        points,
        {"range_km": np.array([9.0, 12.0]), "site": np.array(["north", "south"], dtype=object)},
        layer="radars",
    )
    write_layer(tmp_path / "radars.gpkg", [shapely.Polygon(ZONES[0])], layer="zones", append=True)
    (tmp_path / "layer.toml").write_text(
        HEAD + '[[radar]]\nfile = "radars.gpkg"\nlayer = "radars"\nradius_field = "range_km"\n'
        'name_field = "site"\n'
    )
    (tmp_path / "listed.toml").write_text(
        HEAD + '[[radar]]\ncenter = [5.0, 12.0]\nradius = 3.0\nname = "north"\n'
        '[[radar]]\ncenter = [14.0, 4.0]\nradius = 4.0\nname = "south"\n'
    )
    layered = antroute.load_scenario(tmp_path / "layer.toml")
    listed = antroute.load_scenario(tmp_path / "listed.toml")
    assert json.loads(layered.to_json())["radar"] == json.loads(listed.to_json())["radar"]
    assert route(layered, "optimal") == route(listed, "optimal")
    done = cli("plan", "layer.toml", "--planner", "optimal", cwd=tmp_path)
    assert done.returncode == 0, done.stderr


def refused(tmp_path, toml: str) -> str:
    (tmp_path / "bad.toml").write_text(toml)
    done = cli("plan", "bad.toml", "--planner", "astar", cwd=tmp_path)
    assert done.returncode == 2, (done.stdout, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    with pytest.raises(antroute.ScenarioError) as e:
        antroute.load_scenario(tmp_path / "bad.toml")
    # the CLI was given bad.toml in its folder, the API the whole path
    message = str(e.value).replace(f"{tmp_path}/", "")
    assert lines[0].replace(f"{tmp_path}/", "") == f"antroute: error: {message}"
    return message


def test_bad_layers_are_refused_in_one_line_naming_the_file_and_the_key(tmp_path):
    write_layer(tmp_path / "zones.gpkg", [shapely.Polygon(z) for z in ZONES], layer="zones")
    write_layer(tmp_path / "lines.gpkg", [shapely.LineString([(1, 1), (5, 5)])], layer="lines")
    write_layer(tmp_path / "radars.gpkg", [shapely.Point(5, 5)], {"range_km": np.array([6.0])})
    write_layer(tmp_path / "wgs.gpkg", [shapely.Polygon(ZONES[0])], crs="EPSG:4326")
    write_layer(tmp_path / "neg.gpkg", [shapely.Point(5, 5)], {"range_km": np.array([-1.0])})
    nofly = '[[no_fly]]\nfile = "{}"\n'
    cases = [
        (
            HEAD + nofly.format("missing.gpkg"),
            "bad.toml: no_fly[0].file: ",
            "missing.gpkg: No such file or directory",
        ),
        (
            HEAD + nofly.format("zones.gpkg") + 'layer = "roads"\n',
            "bad.toml: no_fly[0].layer: ",
            "zones.gpkg has no layer 'roads'; it has zones",
        ),
        (
            HEAD + nofly.format("lines.gpkg"),
            "bad.toml: no_fly[0].file: ",
            "lines.gpkg: feature 1 is a LineString; a no_fly layer holds polygons",
        ),
        (
            HEAD + '[[radar]]\nfile = "zones.gpkg"\nradius_field = "range_km"\n',
            "bad.toml: radar[0].radius_field: ",
            "zones.gpkg: no attribute 'range_km'; the layer has no attributes",
        ),
        (
            HEAD + '[[radar]]\nfile = "radars.gpkg"\n',
            "bad.toml: radar[0].radius_field: ",
            "a radar layer names the attribute holding each radar's radius in km",
        ),
        (
            HEAD + '[[radar]]\nfile = "radars.gpkg"\nradius_field = "range_km"\n'
            '[[radar]]\nfile = "zones.gpkg"\nradius_field = "range_km"\n',
            "bad.toml: radar[1].radius_field: ",
            "no attribute 'range_km'",
        ),
        (
            HEAD + '[[radar]]\nfile = "neg.gpkg"\nradius_field = "range_km"\n',
            "bad.toml: radar[0].radius_field: ",
            "neg.gpkg: range_km of feature 1 must be a positive number of km, got -1.0",
        ),
        (
            HEAD + nofly.format("radars.gpkg"),
            "bad.toml: no_fly[0].file: ",
            "radars.gpkg: feature 1 is a Point; a no_fly layer holds polygons",
        ),
        (
            HEAD + nofly.format("zones.gpkg") + 'where = "kind = 1"\n',
            "bad.toml: no_fly[0].where: ",
            "zones.gpkg: OGR refused the filter",
        ),
        (
            HEAD + nofly.format("zones.gpkg") + "polygon = [[0, 0], [1, 0], [1, 1]]\n",
            "bad.toml: no_fly[0].polygon: ",
            "not a key of a no_fly layer entry (file = ...); allowed: file, layer, where, "
            "name_field",
        ),
        (
            HEAD + nofly.format("wgs.gpkg"),
            "bad.toml: no_fly[0].file: ",
            "wgs.gpkg: its features are in EPSG:4326; map.geo_origin = [latitude, longitude] "
            "is needed to place them on the grid",
        ),
    ]
    for toml, start, end in cases:
        message = refused(tmp_path, toml)
        assert message.startswith(start) and end in message, message


def test_a_crs_that_cannot_be_projected_is_refused(tmp_path):
    engineering = (
        'ENGCRS["plant floor",EDATUM["floor"],CS[Cartesian,2],'
        'AXIS["x",east,LENGTHUNIT["metre",1]],AXIS["y",north,LENGTHUNIT["metre",1]]]'
    )
    write_layer(tmp_path / "floor.gpkg", [shapely.Polygon(ZONES[0])], crs=engineering)
    message = refused(tmp_path, GEO + '[[no_fly]]\nfile = "floor.gpkg"\n')
    assert message.startswith("bad.toml: no_fly[0].file: "), message
    assert "floor.gpkg: its CRS" in message and "cannot be projected onto the map" in message


def test_a_core_error_on_a_zone_made_from_a_layer_names_the_layer(tmp_path):
    # the start lies inside the layer's first zone: the core's refusal names the layer entry
    write_layer(tmp_path / "zones.gpkg", [shapely.Polygon([(0, 0), (3, 0), (3, 3), (0, 3)])])
    message = refused(tmp_path, HEAD + '[[no_fly]]\nfile = "zones.gpkg"\n')
    assert message == (
        "bad.toml: start: [1, 1] is inside no_fly[0] (no_fly[0].file = 'zones.gpkg', feature 1)"
    )


def test_a_layer_with_more_features_than_a_scenario_holds_is_refused_unread(tmp_path):
    # 10,001 tiny squares: the reader stops one past the core's limit and says so
    n = antroute._core.MAX_NO_FLY_ZONES + 1
    x = (np.arange(n) % 100) * 0.1 + 0.01
    y = (np.arange(n) // 100) * 0.1 + 0.01
    squares = shapely.box(x, y, x + 0.02, y + 0.02)
    write_layer(tmp_path / "many.gpkg", list(squares))
    (tmp_path / "s.toml").write_text(HEAD + '[[no_fly]]\nfile = "many.gpkg"\n')
    out = cli("plan", "s.toml", "--planner", "astar", cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        f"antroute: error: s.toml: no_fly[0].file: {tmp_path / 'many.gpkg'}: more than 10,000 "
        "features; a scenario holds at most 10,000 no-fly zones (filter the layer with `where`)"
    ]
