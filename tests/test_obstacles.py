"""Obstacle rasters (`[[obstacles]]`): every file kind read onto the grid, planned around, carried
by the JSON definition, and every bad raster refused in one line naming the file (exit code 2)."""

import json
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import antroute
from antroute.api.obstacles import merged_polygons

BASE = """name = "rasters"
start = [0, 0]
target = [11, 9]
[map]
cells = [12, 10]
cell_km = 3.0
origin = [0, 0]
[uav]
headings = 8
turn_limit_deg = 180
"""


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def wall() -> np.ndarray:
    """A wall across x = 5 (row 0 south) with a gap at the top row."""
    cells = np.zeros((10, 12), dtype=bool)
    cells[:9, 5] = True
    return cells


def scenario_file(tmp_path, layer: str, extra: str = "") -> str:
    path = tmp_path / "s.toml"
    path.write_text(BASE + extra + "[[obstacles]]\n" + layer)
    return str(path)


def test_a_npy_raster_is_planned_around_and_carried_by_the_json(tmp_path):
    np.save(tmp_path / "wall.npy", wall())
    s = antroute.load_scenario(scenario_file(tmp_path, 'raster = "wall.npy"\n'))
    assert (s.obstacle_cells() == wall()).all()
    for planner in ("astar", "optimal", "theta-star"):
        r = antroute.plan(s, planner, seed=1)
        assert r.no_fly_violations == 0 and r.waypoints
        # round the wall's end at (5, 8): through the gap at y = 9
        assert max(y for _, y in r.waypoints) >= 9 - 1e-9
    # the JSON definition alone (as a result file holds it) re-reads the cells
    back = antroute.Scenario.from_json(s.to_json(), "r.json")
    assert (back.obstacle_cells() == wall()).all()
    assert 'raster = "wall.npy"' in s.to_toml() and "bits" not in s.to_toml()


def test_an_image_blocks_its_dark_pixels_or_one_colour(tmp_path):
    from PIL import Image

    rgb = np.full((10, 12, 3), 255, dtype=np.uint8)
    rgb[::-1][wall()] = (20, 20, 20)  # the image's first row is the north one
    rgb[0, 0] = (255, 0, 0)  # a red pixel at the north-west corner
    Image.fromarray(rgb).save(tmp_path / "wall.png")
    s = antroute.load_scenario(scenario_file(tmp_path, 'raster = "wall.png"\nthreshold = 50\n'))
    assert (s.obstacle_cells() == wall()).all()
    s = antroute.load_scenario(
        scenario_file(tmp_path, 'raster = "wall.png"\ncolor = [255, 0, 0]\n')
    )
    red = np.zeros((10, 12), dtype=bool)
    red[9, 0] = True
    assert (s.obstacle_cells() == red).all()


def test_a_movingai_map_is_a_raster_too(tmp_path):
    rows = ["".join("@" if b else "." for b in row) for row in wall()[::-1]]
    (tmp_path / "wall.map").write_text("type octile\nheight 10\nwidth 12\nmap\n" + "\n".join(rows))
    s = antroute.load_scenario(scenario_file(tmp_path, 'raster = "wall.map"\n'))
    assert (s.obstacle_cells() == wall()).all()


def test_a_geotiff_is_read_by_value_and_reprojected_with_geo_origin(tmp_path):
    import rasterio
    from rasterio.crs import CRS
    from rasterio.transform import Affine

    codes = np.where(wall()[::-1], 7, 1).astype(np.uint8)  # land-use codes, 7 = built up
    # in the map's own local frame (antroute.api.geo), 3 km pixels centred on the grid points
    local = CRS.from_proj4("+proj=aeqd +lat_0=47 +lon_0=8 +x_0=0 +y_0=0 +ellps=WGS84")
    transform = Affine(3000.0, 0, -1500.0, 0, -3000.0, 9.5 * 3000.0)
    with rasterio.open(
        tmp_path / "use.tif", "w", driver="GTiff", width=12, height=10, count=1,
        dtype="uint8", crs=local, transform=transform,
    ) as dst:  # fmt: skip
        dst.write(codes, 1)
    layer = 'raster = "use.tif"\nblocked_values = [7]\n'
    s = antroute.load_scenario(scenario_file(tmp_path, layer))
    assert (s.obstacle_cells() == wall()).all()  # not geo-referenced: pixel per cell
    text = BASE.replace("origin = [0, 0]\n", "origin = [0, 0]\ngeo_origin = [47, 8]\n")
    (tmp_path / "g.toml").write_text(text + "[[obstacles]]\n" + layer)
    s = antroute.load_scenario(str(tmp_path / "g.toml"))
    assert (s.obstacle_cells() == wall()).all()


def bad(tmp_path, name: str) -> subprocess.CompletedProcess:
    return cli("plan", scenario_file(tmp_path, f'raster = "{name}"\n'), "--planner", "astar")


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda p: None, "obstacles[0].raster: {p}/r.npy: No such file or directory"),
        (lambda p: (p / "r.png").write_bytes(b"not an image"), "not an image Pillow reads"),
        (lambda p: np.save(p / "r.npy", np.zeros((10, 12), int)), "must be an array of booleans"),
        (lambda p: np.save(p / "r.npy", np.ones((10, 12), bool)), "every pixel is blocked"),
        (lambda p: np.save(p / "r.npy", np.zeros((4097, 2), bool)), "2 x 4097 pixels; at most"),
        (lambda p: np.save(p / "r.npy", np.zeros((2, 2, 2), bool)), "must be a 2-D array"),
    ],
)
def test_a_bad_raster_is_one_line_naming_the_file_exit_2(tmp_path, make, message):
    make(tmp_path)
    name = "r.png" if "Pillow" in message else "r.npy"
    out = bad(tmp_path, name)
    assert out.returncode == 2, out.stderr
    assert out.stderr.count("\n") == 1, out.stderr
    assert f"{tmp_path}/s.toml: obstacles[0].raster: " in out.stderr
    assert message.format(p=tmp_path) in out.stderr, out.stderr


def test_a_raster_blocking_the_start_names_it(tmp_path):
    cells = wall()
    cells[0, 0] = True
    np.save(tmp_path / "r.npy", cells)
    out = bad(tmp_path, "r.npy")
    assert out.returncode == 2
    assert out.stderr == (
        f"antroute: error: {tmp_path}/s.toml: start: [0, 0] is a blocked cell of obstacles[0] "
        "(r.npy)\n"
    )


def test_merged_polygons_outline_regions_not_cells():
    polys = merged_polygons(wall(), (0.0, 0.0))
    assert len(polys) == 1
    xs, ys = zip(*polys[0], strict=True)
    assert (min(xs), max(xs), min(ys), max(ys)) == (4.5, 5.5, -0.5, 8.5)


@settings(max_examples=15, deadline=None)
@given(st.lists(st.booleans(), min_size=80, max_size=80), st.sampled_from(["astar", "optimal"]))
def test_a_raster_plans_as_the_same_squares_given_as_polygons(bits, planner):
    cells = np.array(bits, dtype=bool).reshape(8, 10)
    cells[0, 0] = cells[7, 9] = False
    text = BASE.replace("[12, 10]", "[10, 8]").replace("[11, 9]", "[9, 7]")
    raster = antroute.Scenario.from_toml(text + '[[obstacles]]\nraster = "r.npy"\n', "r.toml")
    raster = raster.with_obstacle_cells(0, cells)
    zones = "".join(
        f"[[no_fly]]\npolygon = [[{x - 0.5}, {y - 0.5}], [{x + 0.5}, {y - 0.5}], "
        f"[{x + 0.5}, {y + 0.5}], [{x - 0.5}, {y + 0.5}]]\n"
        for y, x in zip(*np.nonzero(cells), strict=True)
    )
    polygons = antroute.Scenario.from_toml(text + zones, "p.toml")
    a, b = antroute.plan(raster, planner, seed=1), antroute.plan(polygons, planner, seed=1)
    assert a.waypoints == b.waypoints and a.status == b.status


def test_the_cells_must_be_booleans_of_the_maps_shape():
    s = antroute.Scenario.from_toml(BASE + '[[obstacles]]\nraster = "r.npy"\n', "r.toml")
    with pytest.raises(antroute.ScenarioError, match=r"r.toml: obstacles\[0\].cells: must be an "
                       r"array of booleans of shape \(10, 12\).*got shape \[3, 3\]"):  # fmt: skip
        s.with_obstacle_cells(0, np.zeros((3, 3), bool))
    with pytest.raises(antroute.ScenarioError, match="got dtype float64"):
        s.with_obstacle_cells(0, np.zeros((10, 12)))
    assert json.loads(s.to_json())["obstacles"] == [{"raster": "r.npy"}]


def test_exports_carry_the_raster_as_merged_polygons_and_plots_draw_it(tmp_path):
    np.save(tmp_path / "wall.npy", wall())
    text = BASE.replace("origin = [0, 0]\n", "origin = [0, 0]\ngeo_origin = [47, 8]\n")
    (tmp_path / "s.toml").write_text(text + '[[obstacles]]\nraster = "wall.npy"\n')
    out = cli("plan", "s.toml", "--planner", "optimal", "--json", "r.json", "--plot", "r.png",
              cwd=tmp_path)  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "r.png").stat().st_size > 10_000
    (tmp_path / "wall.npy").unlink()  # the result file alone is exported and re-checked
    out = cli("export", "r.json", "--format", "geojson", "--out", "r.geojson", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    features = json.loads((tmp_path / "r.geojson").read_text())["features"]
    walls = [f for f in features if f["properties"]["kind"] == "obstacles"]
    assert len(walls) == 1 and len(walls[0]["geometry"]["coordinates"][0]) == 5  # one rectangle
    assert (
        cli("export", "r.json", "--format", "kml", "--out", "r.kml", cwd=tmp_path).returncode == 0
    )
    assert "obstacles 0" in (tmp_path / "r.kml").read_text()
