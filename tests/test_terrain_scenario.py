"""The scenario side of terrain (issue 16): the `[terrain]`, `[uav]` altitude and radar height
keys, DEM files of every kind read onto the planning grid by `load_scenario`, and their refusals:
one line naming the file and `terrain.dem`, exit 2 from the CLI."""

import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import rasterio
from rasterio.transform import from_origin

import antroute
from antroute import Scenario, ScenarioError, load_scenario

MAP = """name = "t"
start = [1, 1]
target = [14, 10]
[map]
cells = [32, 24]
cell_km = 1.0
{map_extra}
[[radar]]
center = [8, 6]
radius = 3
[terrain]
{terrain}
"""


def write(tmp_path: Path, terrain: str, map_extra: str = "origin = [0, 0]") -> Path:
    path = tmp_path / "s.toml"
    path.write_text(MAP.format(terrain=terrain, map_extra=map_extra))
    return path


def ramp(rows: int = 24, cols: int = 32) -> np.ndarray:
    """Heights that tell every grid point apart: 300 + 10 row + column (row 0 south)."""
    return np.fromfunction(lambda j, i: 300.0 + 10.0 * j + i, (rows, cols))


def refusal(path: Path) -> str:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.path == str(path)
    assert info.value.field == "terrain.dem"
    assert "\n" not in str(info.value)
    return str(info.value)


def cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)], capture_output=True, text=True
    )


# ---------------------------------------------------------------- the keys


def test_the_keys_round_trip_and_the_heights_travel_in_json_only(tmp_path):
    np.save(tmp_path / "h.npy", ramp())
    path = write(
        tmp_path,
        'dem = "h.npy"\nbase_m = 50\n[[terrain.peak]]\ncenter = [8, 8]\nheight_m = 600\n'
        "spread = [3, 4]",
    )
    text = path.read_text().replace(
        "[[radar]]",
        "[uav]\nmin_clearance_m = 80\nceiling_m = 3000\nclimb_angle_deg = 15\n[[radar]]",
    )
    path.write_text(text.replace("radius = 3", "radius = 3\nheight_m = 25"))
    s = load_scenario(path)
    d = json.loads(s.to_json())
    assert d["uav"]["min_clearance_m"] == 80 and d["uav"]["ceiling_m"] == 3000
    assert d["radar"][0]["height_m"] == 25
    assert d["terrain"]["peak"] == [{"center": [8.0, 8.0], "height_m": 600.0, "spread": [3.0, 4.0]}]
    assert np.array_equal(d["terrain"]["heights_m"], ramp())
    # TOML keeps the file the heights are read from, not the heights
    toml = s.to_toml()
    assert 'dem = "h.npy"' in toml and "heights_m" not in toml
    assert Scenario.from_toml(toml) == Scenario.from_toml(
        text.replace("radius = 3", "radius = 3\nheight_m = 25")
    )
    # JSON, pickling and a result's definition keep them, so a result file stands on its own
    assert Scenario.from_json(s.to_json()) == s
    assert pickle.loads(pickle.dumps(s)) == s
    r = antroute.plan(s, seed=1, ants=5, iterations=3)
    again = Scenario.from_json(json.dumps(r.scenario_definition))
    assert np.array_equal(again.terrain_heights(), s.terrain_heights())


def test_a_scenario_without_terrain_is_unchanged(tmp_path):
    path = tmp_path / "flat.toml"
    path.write_text(MAP.split("[terrain]")[0].format(map_extra=""))
    s = load_scenario(path)
    assert s.terrain_heights() is None
    assert "terrain" not in s.to_json() and "height_m" not in s.to_json()
    assert Scenario.from_toml(s.to_toml()).to_toml() == s.to_toml()
    for name, _ in antroute.list_presets():
        if name.startswith("paper-"):
            preset = load_scenario(name)
            assert "terrain" not in preset.to_json(), name


def test_the_terrain_presets_load_and_jacksboro_reads_the_usgs_dem():
    names = [name for name, _ in antroute.list_presets() if name.startswith("terrain-")]
    assert names == ["terrain-valley-radar", "terrain-ridge", "terrain-jacksboro"]
    jacksboro = load_scenario("terrain-jacksboro")
    heights = jacksboro.terrain_heights()
    assert heights.shape == (60, 56)
    # the DEM spans 236 to 1076 m; the map lies inside it, reprojected bilinearly
    assert 236 <= heights.min() < 400 and 700 < heights.max() <= 1076
    for name in names[:2]:
        assert load_scenario(name).terrain_heights() is None  # eq. 9 peaks, computed by the core


RANGE_ERRORS = [
    (
        "[uav]\nceiling_m = 31000",
        "uav.ceiling_m: must be from -500 to 30000 m above mean sea level, got 31000",
    ),
    ("[uav]\nmin_clearance_m = -5", "uav.min_clearance_m: must be from 0 to 10000 m, got -5"),
    ("[uav]\nclimb_angle_deg = 75", "uav.climb_angle_deg: must be in (0, 60] degrees, got 75"),
    ("[uav]\naltitude_step_m = 9000", "uav.altitude_step_m: must be from 1 to 5000 m, got 9000"),
    (
        "[uav]\nstart_alt_m = 40000",
        "uav.start_alt_m: must be from -500 to 30000 m above mean sea level, got 40000",
    ),
    (
        "[uav]\nceiling_m = 1000\ntarget_alt_m = 1200",
        "uav.target_alt_m: 1200 m is above uav.ceiling_m = 1000 m",
    ),
    (
        "[uav]\nceiling_m = 150",
        "uav.ceiling_m: 150 m leaves no room to fly: the lowest ground is 100 m and "
        "min_clearance_m is 100 m",
    ),
]


@pytest.mark.parametrize(("uav", "expected"), RANGE_ERRORS)
def test_every_uav_key_out_of_range_is_named_with_its_line(uav, expected):
    text = MAP.format(map_extra="", terrain="base_m = 100").replace(
        "[[radar]]", uav + "\n[[radar]]"
    )
    line = text.splitlines().index(uav.splitlines()[-1]) + 1
    with pytest.raises(ScenarioError) as info:
        Scenario.from_toml(text, "s.toml")
    assert str(info.value) == f"s.toml:{line}: {expected}"


TERRAIN_ERRORS = [
    ("base_m = -600", "terrain.base_m: must be from -500 to 9000 m, got -600"),
    (
        "[[terrain.peak]]\ncenter = [1, 1]\nheight_m = 9001\nspread = [2, 2]",
        "terrain.peak[0].height_m: must be more than 0 and at most 9000 m, got 9001",
    ),
    (
        "[[terrain.peak]]\ncenter = [1, 1]\nheight_m = 100\nspread = [2, -2]",
        "terrain.peak[0].spread: must be two numbers of cells from 0.001 to 10000000, got [2, -2]",
    ),
    (
        'dem = "a.tif"\ndem_cell_km = 2000',
        "terrain.dem_cell_km: must be from 0.001 to 1000 km, got 2000",
    ),
    (
        "fill_nodata = true",
        "terrain.fill_nodata: is about a DEM, and terrain.dem is not given: add it or remove "
        "the key",
    ),
    (
        'dem = "a.tif"\nheights_m = [[1.0]]',
        "terrain.heights_m: is not written in TOML: give the elevation file as terrain.dem (the "
        "Python package reads it)",
    ),
]


@pytest.mark.parametrize(("terrain", "expected"), TERRAIN_ERRORS)
def test_every_terrain_key_out_of_range_is_named_with_its_line(terrain, expected):
    text = MAP.format(map_extra="", terrain=terrain)
    line = text.splitlines().index(terrain.splitlines()[-1]) + 1
    if "peak" in terrain:  # the line of the key refused
        key = expected.split(":")[0].rsplit(".", 1)[1]
        line = next(i for i, t in enumerate(text.splitlines(), 1) if t.startswith(key))
    with pytest.raises(ScenarioError) as info:
        Scenario.from_toml(text, "s.toml")
    assert str(info.value) == f"s.toml:{line}: {expected}"


def test_radar_height_is_checked_and_the_3d_keys_need_terrain():
    text = MAP.format(map_extra="", terrain="").replace("radius = 3", "radius = 3\nheight_m = 1500")
    with pytest.raises(ScenarioError) as info:
        Scenario.from_toml(text, "s.toml")
    assert str(info.value) == (
        "s.toml:11: radar[0].height_m: must be from 0 to 1000 m above the ground, got 1500"
    )
    flat = text.replace("[terrain]\n", "").replace("1500", "20")
    with pytest.raises(ScenarioError) as info:
        Scenario.from_toml(flat, "s.toml")
    assert str(info.value) == (
        "s.toml:11: radar[0].height_m: takes effect only over terrain (3D planning); add a "
        "[terrain] table (an empty one is flat ground at 0 m) or remove the key"
    )


def test_heights_attached_from_python_are_checked():
    s = Scenario.from_toml(MAP.format(map_extra="", terrain='dem = "x.npy"'), "s.toml")
    assert (
        s.with_terrain_heights(ramp().astype(np.float32)).terrain_heights()[23, 31]
        == 300 + 230 + 31
    )
    with pytest.raises(ScenarioError) as info:
        s.with_terrain_heights(ramp().T)
    assert str(info.value) == (
        "s.toml: terrain.heights_m: must be an array of numbers of shape (24, 32) (rows, columns: "
        "the map's grid points, row 0 at the south edge), got shape [32, 24]"
    )
    bad = ramp()
    bad[1, 2] = np.nan
    with pytest.raises(ScenarioError) as info:
        s.with_terrain_heights(bad)
    assert str(info.value) == (
        "s.toml: terrain.heights_m: heights must lie from -500 to 9000 m; 1 grid point is "
        "outside, the first NaN m at cell [-14, -11]"
    )
    with pytest.raises(ScenarioError, match=r"^s.toml: terrain.heights_m: must be an array"):
        s.with_terrain_heights([["a"] * 32] * 24)
    peaks_only = Scenario.from_toml(MAP.format(map_extra="", terrain="base_m = 5"), "s.toml")
    with pytest.raises(ScenarioError, match="whose \\[terrain\\] has dem; this one has none"):
        peaks_only.with_terrain_heights(ramp())


def test_the_core_alone_refuses_to_plan_an_unread_dem(tmp_path):
    path = write(tmp_path, 'dem = "h.npy"')
    bare = Scenario.load(str(path))  # the core's loader: no raster reading
    assert bare.terrain_heights() is None
    with pytest.raises(
        ScenarioError, match=r'terrain\.dem: "h\.npy" is read by the Python package'
    ):
        antroute.plan(bare, seed=1, ants=5, iterations=2)


# ---------------------------------------------------------------- DEM files


def test_an_npy_has_row_0_south_and_a_relative_path_is_the_scenario_files(tmp_path, monkeypatch):
    np.save(tmp_path / "h.npy", ramp())
    path = write(tmp_path, 'dem = "h.npy"', map_extra="")  # the default origin, [-16, -12]
    monkeypatch.chdir(tmp_path.parent)
    h = load_scenario(path).terrain_heights()
    assert h.dtype == np.float32 and h.shape == (24, 32)
    assert np.array_equal(h, ramp())


def test_dem_origin_and_cell_km_place_a_finer_npy(tmp_path):
    # samples every half cell, starting one cell west and south of the map
    fine = np.fromfunction(lambda j, i: 100.0 + 2.0 * i + 3.0 * j, (60, 80))
    np.save(tmp_path / "h.npy", fine)
    path = write(tmp_path, 'dem = "h.npy"\ndem_origin = [-1, -1]\ndem_cell_km = 0.5')
    h = load_scenario(path).terrain_heights()
    i, j = np.meshgrid(np.arange(32), np.arange(24))
    assert np.allclose(h, 100.0 + 2.0 * 2 * (i + 1) + 3.0 * 2 * (j + 1))


def test_a_matplotlib_npz_has_row_0_north(tmp_path):
    north_first = ramp()[::-1]
    np.savez(tmp_path / "h.npz", elevation=north_first, xmin=8.0, xmax=8.1, ymin=47.1, ymax=47.0)
    h = load_scenario(write(tmp_path, 'dem = "h.npz"')).terrain_heights()
    assert np.array_equal(h, ramp())


def test_the_jacksboro_sample_on_cells_and_reprojected(tmp_path):
    z = np.load(os.path.join(_sample_dir(), "jacksboro_fault_dem.npz"))
    on_cells = load_scenario(write(tmp_path, 'dem = "sample:jacksboro_fault_dem.npz"'))
    assert np.array_equal(on_cells.terrain_heights(), z["elevation"][::-1][:24, :32])
    # under map.geo_origin the raster is placed by its coordinates: centre of the sample
    lat = (z["ymin"] + z["ymax"]) / 2
    lon = (z["xmin"] + z["xmax"]) / 2
    geo = write(
        tmp_path,
        'dem = "sample:jacksboro_fault_dem.npz"',
        map_extra=f"origin = [-16, -12]\ngeo_origin = [{lat}, {lon}]",
    )
    geo.write_text(geo.read_text().replace("cell_km = 1.0", "cell_km = 0.5"))
    h = load_scenario(geo).terrain_heights()
    assert h.shape == (24, 32)
    assert 236 <= h.min() < h.max() <= 1076
    assert h.max() - h.min() > 200  # real relief, not a constant


def _sample_dir() -> str:
    import matplotlib

    return os.path.join(matplotlib.get_data_path(), "sample_data")


def _geotiff(path: Path, values: np.ndarray, transform, crs="EPSG:4326", nodata=None) -> None:
    with rasterio.open(
        path,
        "w",
        driver="GTiff",
        height=values.shape[0],
        width=values.shape[1],
        count=1,
        dtype="float32",
        crs=crs,
        transform=transform,
        nodata=nodata,
    ) as dst:
        dst.write(values.astype(np.float32), 1)


def test_a_georeferenced_geotiff_is_reprojected_under_geo_origin(tmp_path):
    from pyproj import Transformer

    # a plane in degrees, 0.001 deg samples around (47, 8): bilinear reprojection keeps it
    lat0, lon0 = 47.0, 8.0
    west, north, step = 7.7, 47.3, 0.001
    rows, cols = 600, 600
    lon = west + (np.arange(cols) + 0.5) * step
    lat = north - (np.arange(rows) + 0.5) * step
    plane = lambda la, lo: 500.0 + 2000.0 * (lo - lon0) + 1000.0 * (la - lat0)  # noqa: E731
    _geotiff(
        tmp_path / "dem.tif",
        plane(lat[:, None], lon[None, :]),
        from_origin(west, north, step, step),
    )
    path = write(
        tmp_path, 'dem = "dem.tif"', map_extra=f"origin = [-16, -12]\ngeo_origin = [{lat0}, {lon0}]"
    )
    h = load_scenario(path).terrain_heights()
    local = f"+proj=aeqd +lat_0={lat0} +lon_0={lon0} +x_0=0 +y_0=0 +ellps=WGS84"
    to_geo = Transformer.from_crs(local, "EPSG:4326", always_xy=True)
    x, y = np.meshgrid((np.arange(32) - 16) * 1000.0, (np.arange(24) - 12) * 1000.0)
    glon, glat = to_geo.transform(x, y)
    assert np.abs(h - plane(glat, glon)).max() < 0.1  # m, on a 1100 m relief
    # placed by its own coordinates: dem_origin has no meaning there
    path.write_text(
        path.read_text().replace('dem = "dem.tif"', 'dem = "dem.tif"\ndem_origin = [0, 0]')
    )
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert info.value.field == "terrain.dem_origin"


def test_a_geotiff_without_geo_origin_is_taken_on_the_cells(tmp_path):
    _geotiff(tmp_path / "dem.tif", ramp()[::-1], from_origin(8.0, 47.0, 0.01, 0.01))
    h = load_scenario(write(tmp_path, 'dem = "dem.tif"')).terrain_heights()
    assert np.array_equal(h, ramp())


def _asc(path: Path, values: np.ndarray, nodata: float = -9999) -> None:
    rows, cols = values.shape
    head = (
        f"ncols {cols}\nnrows {rows}\nxllcorner 0\nyllcorner 0\ncellsize 30\n"
        f"NODATA_value {nodata:g}\n"
    )
    body = "\n".join(" ".join(f"{v:g}" for v in row) for row in values[::-1])
    path.write_text(head + body + "\n")


def test_an_esri_ascii_grid(tmp_path):
    _asc(tmp_path / "dem.asc", ramp())
    h = load_scenario(write(tmp_path, 'dem = "dem.asc"')).terrain_heights()
    assert np.array_equal(h, ramp())


def test_no_data_inside_the_map_is_refused_with_count_and_place_or_filled(tmp_path):
    values = ramp()
    values[5, 7] = values[6, 9] = -9999
    _asc(tmp_path / "dem.asc", values)
    path = write(tmp_path, 'dem = "dem.asc"')
    assert refusal(path) == (
        f"{path}: terrain.dem: no data at 2 grid points inside the map, cells x 7 to 9, y 5 to 6; "
        "set terrain.fill_nodata = true to fill them from their neighbours"
    )
    path.write_text(
        path.read_text().replace('dem = "dem.asc"', 'dem = "dem.asc"\nfill_nodata = true')
    )
    h = load_scenario(path).terrain_heights()
    assert np.isfinite(h).all()
    assert ramp()[4, 7] - 5 < h[5, 7] < ramp()[6, 7] + 5  # from its neighbours
    assert h[0, 0] == ramp()[0, 0]


def test_a_dem_not_covering_the_map_is_refused_with_the_uncovered_extent(tmp_path):
    np.save(tmp_path / "h.npy", ramp()[:20, :30])
    path = write(tmp_path, 'dem = "h.npy"')
    assert refusal(path) == (
        f"{path}: terrain.dem: the DEM does not cover the map: it misses 168 of its 768 grid "
        "points, cells x 0 to 31, y 0 to 23"
    )
    np.save(tmp_path / "h.npy", ramp())
    path.write_text(path.read_text().replace('dem = "h.npy"', 'dem = "h.npy"\ndem_origin = [2, 0]'))
    assert refusal(path) == (
        f"{path}: terrain.dem: the DEM does not cover the map: it misses 48 of its 768 grid "
        "points, cells x 0 to 1, y 0 to 23"
    )


def test_missing_junk_and_absurd_files_get_one_line_naming_file_and_field(tmp_path):
    path = write(tmp_path, 'dem = "missing.tif"')
    assert refusal(path) == (
        f"{path}: terrain.dem: {tmp_path / 'missing.tif'}: No such file or directory"
    )
    (tmp_path / "junk.tif").write_text("not a raster\n")
    path = write(tmp_path, 'dem = "junk.tif"')
    assert refusal(path).startswith(
        f"{path}: terrain.dem: {tmp_path / 'junk.tif'}: not a raster GDAL reads ("
    )
    for name in ("junk.npy", "junk.npz"):
        (tmp_path / name).write_bytes(b"")
        path = write(tmp_path, f'dem = "{name}"')
        kind = "array" if name.endswith("npy") else "archive"
        assert refusal(path).startswith(
            f"{path}: terrain.dem: {tmp_path / name}: not a numpy .{name[-3:]} {kind} ("
        )
    np.savez(tmp_path / "other.npz", heights=ramp())
    path = write(tmp_path, 'dem = "other.npz"')
    assert refusal(path) == (
        f"{path}: terrain.dem: {tmp_path / 'other.npz'}: an .npz DEM holds elevation, xmin, xmax, "
        "ymin, ymax (matplotlib's sample layout), got heights"
    )
    high = ramp()
    high[3, 4] = 20000
    np.save(tmp_path / "h.npy", high)
    path = write(tmp_path, 'dem = "h.npy"')
    assert refusal(path) == (
        f"{path}: terrain.dem: heights must lie from -500 to 9000 m; outside that at 1 grid "
        "point, the first 20000 m at cell [4, 3] (an undeclared no-data value?)"
    )


def test_the_cli_exits_2_with_the_one_line(tmp_path):
    high = ramp()
    high[3, 4] = 20000
    np.save(tmp_path / "h.npy", high)
    path = write(tmp_path, 'dem = "h.npy"')
    out = cli("plan", path)
    assert out.returncode == 2
    assert out.stderr == (
        f"antroute: error: {path}: terrain.dem: heights must lie from -500 to 9000 m; outside "
        "that at 1 grid point, the first 20000 m at cell [4, 3] (an undeclared no-data value?)\n"
    )
    np.save(tmp_path / "h.npy", ramp())
    ok = cli("plan", path, "--ants", "5", "--iterations", "3", "--json", tmp_path / "r.json")
    assert ok.returncode == 0, ok.stderr
    definition = json.loads((tmp_path / "r.json").read_text())["scenario_definition"]
    assert np.array_equal(definition["terrain"]["heights_m"], ramp())


def test_a_refusal_found_in_planning_names_the_file_not_only_the_scenario(tmp_path):
    # the layer count needs the ground, so it is checked when the 3D lattice is made, not when
    # the file is read; the error still names the file, the field and what is allowed
    path = tmp_path / "deep.toml"
    path.write_text(
        MAP.format(map_extra="origin = [0, 0]", terrain="base_m = 0")
        + "[uav]\naltitude_step_m = 1\nceiling_m = 3000\n"
    )
    scenario = load_scenario(path)
    with pytest.raises(antroute.LimitError) as info:
        antroute.plan(scenario, planner="optimal")
    assert info.value.path == str(path)
    assert info.value.field == "uav.altitude_step_m"
    assert str(info.value) == (
        f"{path}: uav.altitude_step_m: 1 m layers from 100 m to the ceiling, 3000 m, are 2901 "
        "layers (limit 254); use a larger altitude_step_m or a lower ceiling_m"
    )
    done = cli("plan", path)
    assert done.returncode == 2
    assert done.stderr == f"antroute: error: {info.value}\n"
    # a scenario made from text keeps the name it was given: no file to name
    text = Scenario.from_toml(path.read_text())
    with pytest.raises(antroute.LimitError) as info:
        antroute.plan(text, planner="optimal")
    assert str(info.value).startswith("t: uav.altitude_step_m: ")
