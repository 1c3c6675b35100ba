"""GIS layers are held to the core's rules (issue 29): a polygon that is not simple (OGC) is
refused with its file, feature and first crossing, in the layer's own coordinates; a layer with
nothing on the map is warned of, in the result's warnings too; a coordinate that does not
project (outside its CRS's domain) is refused with the file, feature and key."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_run import antroute as cli
from test_layers import refused

import antroute

pyogrio = pytest.importorskip("pyogrio")
shapely = pytest.importorskip("shapely")
# layers without a CRS hold cell coordinates; pyogrio warns that they have none
pytestmark = pytest.mark.filterwarnings("ignore:'crs' was not provided")

MAP = 'name = "layers"\nstart = [10, 10]\ntarget = [11, 10]\n[map]\ncells = [20, 20]\n'
MAP += "cell_km = 3.0\norigin = [0, 0]\n"
UAV = "[uav]\nheadings = 8\nturn_limit_deg = 180\n"
HEAD = MAP + UAV
#: A geo-referenced map in Texas: cell (x, y) lies x * 3 km east and y * 3 km north of (33, -98).
GEO = MAP + "geo_origin = [33.0, -98.0]\n" + UAV
#: The issue's pentagram: its centre, around (10, 10), has winding number 2.
STAR = [[18, 10], [3.53, 14.7], [12.47, 2.39], [12.47, 17.61], [3.53, 5.3]]
SIMPLE = (
    "a polygon must be simple (OGC): its edges may meet only where consecutive edges share a vertex"
)


def write_layer(path, geometries, fields=None, crs=None):
    fields = fields or {}
    pyogrio.raw.write(
        str(path),
        np.array([shapely.to_wkb(g) for g in geometries], dtype=object),
        [np.asarray(v) for v in fields.values()],
        list(fields),
        geometry_type=geometries[0].geom_type,
        crs=crs,
    )


def write_geojson(path, rings_lonlat):
    features = [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": r}}
        for r in rings_lonlat
    ]
    path.write_text(json.dumps({"type": "FeatureCollection", "features": features}))


def test_a_pentagram_in_toml_is_refused_at_its_first_crossing(tmp_path):
    message = refused(tmp_path, HEAD + f"[[no_fly]]\npolygon = {json.dumps(STAR)}\n")
    assert message == (
        "bad.toml:12: no_fly[0].polygon: edge 1 ([3.53, 14.7] to [12.47, 2.39]) and edge 3 "
        f"([12.47, 17.61] to [3.53, 5.3]) cross at [6.943323, 10]; {SIMPLE}"
    )


def test_a_pentagram_layer_in_cells_is_refused_naming_the_feature(tmp_path):
    write_layer(tmp_path / "star.gpkg", [shapely.Polygon(STAR)])
    message = refused(tmp_path, HEAD + '[[no_fly]]\nfile = "star.gpkg"\n')
    assert message == (
        "bad.toml: no_fly[0].file: star.gpkg: feature 1: edge 1 ([3.53, 14.7] to [12.47, 2.39]) "
        f"and edge 3 ([12.47, 17.61] to [3.53, 5.3]) cross at [6.943323, 10]; {SIMPLE}"
    )


def test_a_pentagram_geojson_layer_is_refused_in_its_own_degrees(tmp_path):
    # the star at 0.01 degrees a cell about (33, -98)
    star = [[18, 10], [4, 15], [12, 2], [12, 18], [4, 5]]
    ring = [[-98 + x / 100, 33 + y / 100] for x, y in star]
    write_geojson(tmp_path / "star.geojson", [[[*ring, ring[0]]]])
    message = refused(tmp_path, GEO + '[[no_fly]]\nfile = "star.geojson"\n')
    assert message == (
        "bad.toml: no_fly[0].file: star.geojson: feature 0 (in EPSG:4326): edge 0 ([-97.82, "
        "33.1] to [-97.96, 33.15]) and edge 3 ([-97.88, 33.18] to [-97.96, 33.05]) cross at "
        f"[-97.90955, 33.131982]; {SIMPLE}"
    )


def test_a_ring_traced_twice_in_a_layer_is_refused(tmp_path):
    square = [[5, 5], [15, 5], [15, 15], [5, 15]]
    write_layer(tmp_path / "twice.gpkg", [shapely.Polygon(square + square)])
    message = refused(tmp_path, HEAD + '[[no_fly]]\nfile = "twice.gpkg"\n')
    assert message == (
        "bad.toml: no_fly[0].file: twice.gpkg: feature 1: edge 0 ([5, 5] to [15, 5]) and edge "
        f"3 ([5, 15] to [5, 5]) touch at [5, 5]; {SIMPLE}"
    )


def test_a_hole_outside_its_shell_is_refused(tmp_path):
    shell = [[2, 2], [8, 2], [8, 8], [2, 8]]
    hole = [[12, 12], [14, 12], [14, 14]]
    write_layer(tmp_path / "hole.gpkg", [shapely.Polygon(shell, [hole])])
    message = refused(tmp_path, HEAD + '[[no_fly]]\nfile = "hole.gpkg"\n')
    assert message == (
        "bad.toml: no_fly[0].file: hole.gpkg: feature 1: hole 0 lies outside its shell (at "
        "[12, 12]); a hole must lie inside its shell (OGC)"
    )


def test_a_valid_concave_layer_polygon_with_a_hole_is_still_planned_around(tmp_path):
    u = [[5, 5], [15, 5], [15, 15], [12, 15], [12, 8], [8, 8], [8, 15], [5, 15]]
    hole = [[6, 6], [7, 6], [7, 7]]
    write_layer(tmp_path / "u.gpkg", [shapely.Polygon(u, [hole])])
    toml = HEAD.replace("start = [10, 10]", "start = [10, 12]").replace(
        "target = [11, 10]", "target = [10, 2]"
    )
    (tmp_path / "u.toml").write_text(toml + '[[no_fly]]\nfile = "u.gpkg"\n')
    s = antroute.load_scenario(tmp_path / "u.toml")
    assert json.loads(s.to_json())["no_fly"][0]["polygon"] == u
    for planner in ("astar", "optimal", "theta-star"):
        r = antroute.plan(s, planner, seed=1)
        assert r.feasible and r.no_fly_violations == 0, planner


def test_a_layer_with_nothing_on_the_map_is_warned_of_in_the_result(tmp_path):
    # a zone in Sydney on a map in Texas
    sydney = [[151.2, -33.9], [151.3, -33.9], [151.3, -33.8], [151.2, -33.8], [151.2, -33.9]]
    write_geojson(tmp_path / "sydney.geojson", [[sydney]])
    (tmp_path / "s.toml").write_text(GEO + '[[no_fly]]\nfile = "sydney.geojson"\n')
    s = antroute.load_scenario(tmp_path / "s.toml")
    (warning,) = [w for w in s.warnings if "sydney" in w]
    assert warning.startswith(
        "no_fly[0].file sydney.geojson: none of its 1 zones lies on the map; they span cells ["
    )
    assert warning.endswith("] (check the layer's CRS and map.geo_origin)")
    r = antroute.plan(s, "astar", seed=1)
    assert warning in r.warnings
    done = cli("plan", "s.toml", "--planner", "astar", "--json", "r.json", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert warning in done.stdout + done.stderr
    assert warning in json.loads((tmp_path / "r.json").read_text())["warnings"]
    # one feature on the map is enough: no warning
    on_map = [[-97.9, 33.05], [-97.85, 33.05], [-97.85, 33.1], [-97.9, 33.05]]
    write_geojson(tmp_path / "both.geojson", [[sydney], [on_map]])
    (tmp_path / "b.toml").write_text(GEO + '[[no_fly]]\nfile = "both.geojson"\n')
    both = antroute.load_scenario(tmp_path / "b.toml")
    assert not any("lies on the map" in w for w in both.warnings)


def test_a_radar_layer_off_the_map_is_warned_of(tmp_path):
    write_layer(tmp_path / "far.gpkg", [shapely.Point(500, 500)], {"range_km": np.array([6.0])})
    (tmp_path / "s.toml").write_text(
        HEAD + '[[radar]]\nfile = "far.gpkg"\nradius_field = "range_km"\n'
    )
    s = antroute.load_scenario(tmp_path / "s.toml")
    assert (
        "radar[0].file far.gpkg: none of its 1 radars lies on the map; they span cells [498, "
        "498] to [502, 502] (check the layer's CRS and map.geo_origin)"
    ) in s.warnings


def test_a_radar_that_does_not_project_is_refused(tmp_path):
    # 1e300 metres in Web Mercator: pyproj puts it on the North Pole
    write_layer(
        tmp_path / "pole.gpkg",
        [shapely.Point(1e300, 1e300)],
        {"range_km": np.array([6.0])},
        crs="EPSG:3857",
    )
    message = refused(tmp_path, GEO + '[[radar]]\nfile = "pole.gpkg"\nradius_field = "range_km"\n')
    assert message == (
        "bad.toml: radar[0].file: pole.gpkg: feature 1: [1e300, 1e300] cannot be projected "
        "from EPSG:3857 onto the map (outside the CRS's domain: it does not project back)"
    )


def test_the_core_agrees_with_geos_on_random_degenerate_polygons():
    # small grids make touches, collinear overlaps, spikes and repeated vertices common; the
    # 0.1 steps make coordinates whose rounded determinants are inexact
    rng = np.random.default_rng(29)
    for case in range(6000):
        rings = [rng.integers(0, 5, size=(int(rng.integers(3, 9)), 2)).astype(float)]
        if case % 3 == 0:  # with a hole
            rings.append(rng.integers(0, 5, size=(int(rng.integers(3, 5)), 2)).astype(float))
        if case % 2:
            rings = [r * 0.1 + [0.3, -7.7] for r in rings]
        ring, holes = rings[0], rings[1:]
        ours = antroute._core.polygon_fault(ring.tolist(), [h.tolist() for h in holes])
        distinct = len({tuple(p) for p in ring}) >= 3 and all(
            len({tuple(p) for p in h}) >= 3 for h in holes
        )
        geos = distinct and shapely.Polygon(ring, holes).is_valid
        assert (ours is None) == geos, (ring.tolist(), [h.tolist() for h in holes], ours)


@pytest.mark.filterwarnings("ignore:invalid value encountered in linearrings")
def test_a_coordinate_that_is_not_a_finite_number_is_refused(tmp_path):
    write_layer(tmp_path / "nan.gpkg", [shapely.Polygon([(2, 2), (8, 2), (8, np.nan), (2, 8)])])
    message = refused(tmp_path, HEAD + '[[no_fly]]\nfile = "nan.gpkg"\n')
    assert message == (
        "bad.toml: no_fly[0].file: nan.gpkg: feature 1: [8, nan] is not a coordinate (both must "
        "be finite numbers)"
    )
    write_layer(tmp_path / "empty.gpkg", [shapely.Point()], {"range_km": np.array([6.0])})
    message = refused(
        tmp_path, HEAD + '[[radar]]\nfile = "empty.gpkg"\nradius_field = "range_km"\n'
    )
    assert message == "bad.toml: radar[0].file: empty.gpkg: feature 1 has an empty geometry"
