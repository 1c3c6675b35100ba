"""Every file a command reads goes through one guard (a regular file of at most a size for its
kind, `antroute.api.inputs`), and a compressed or container file is checked from its header before
it is decompressed (issue 29): one line naming the file and what is allowed, exit 2, memory
bounded. Large inputs are generated here; peak memory is measured in a child process."""

import os
import struct
import subprocess
import sys
import zipfile
import zlib

import numpy as np
import pytest
import rasterio
from rasterio.windows import Window

import antroute
from antroute.api import inputs

SCENARIO = """name = "t"
start = [1, 1]
target = [14, 10]
[map]
cells = [32, 24]
cell_km = 10.0
origin = [0, 0]
[terrain]
dem = "{dem}"
"""

#: Run the CLI under an address-space cap (so that a reader that runs away fails fast instead
#: of taking the machine's memory) and report its exit code, peak memory (KiB) and stderr.
MEASURE = (
    "import resource, subprocess, sys\n"
    "def cap():\n"
    "    resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
    "out = subprocess.run([sys.executable, '-m', 'antroute.cli', *sys.argv[1:]],"
    " capture_output=True, text=True, preexec_fn=cap, timeout=120)\n"
    "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss\n"
    "print(out.returncode, peak, out.stderr, sep='\\n', end='')\n"
)


def measured(*args):
    """(exit code, peak MiB, stderr) of `antroute ARGS` in a child process."""
    out = subprocess.run(
        [sys.executable, "-c", MEASURE, *map(str, args)], capture_output=True, text=True, check=True
    )
    code, peak_kib, stderr = out.stdout.split("\n", 2)
    return int(code), int(peak_kib) >> 10, stderr


def movingai_files(tmp_path):
    (tmp_path / "ok.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n..@\n")
    (tmp_path / "ok.scen").write_text("version 1\n0\tok.map\t3\t2\t0\t0\t1\t1\t1.41421356\n")
    return tmp_path / "ok.map", tmp_path / "ok.scen"


def test_movingai_refuses_dev_zero_as_map_or_problems_in_one_line(tmp_path):
    # both read until memory ran out (5.9 GB), then MemoryError and exit 1
    ok_map, ok_scen = movingai_files(tmp_path)
    code, peak, err = measured("movingai", ok_map, "/dev/zero")
    assert (code, err) == (
        2,
        "antroute: error: /dev/zero: not a regular file (a device, pipe or folder); a MovingAI "
        "scenario file is a regular file of at most 64 MiB\n",
    )
    assert peak < 400, f"peak {peak} MiB"
    code, peak, err = measured("movingai", "/dev/zero", ok_scen)
    assert (code, err) == (
        2,
        "antroute: error: /dev/zero: map: /dev/zero: not a regular file (a device, pipe or "
        "folder); a MovingAI map is a regular file of at most 32 MiB\n",
    )
    assert peak < 400, f"peak {peak} MiB"


def test_movingai_refuses_more_problems_than_it_plans_before_parsing_them(tmp_path):
    _, ok_scen = movingai_files(tmp_path)
    many = tmp_path / "many.scen"
    many.write_text("version 1\n" + ok_scen.read_text().split("\n", 1)[1] * 100_001)
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "movingai", str(tmp_path / "ok.map"), str(many)],
        capture_output=True,
        text=True,
    )
    assert (out.returncode, out.stderr) == (
        2,
        f"antroute: error: {many}: 100,002 lines; a scenario file holds at most 100,000 "
        "problems (split it)\n",
    )


def test_movingai_refuses_a_pipe_without_waiting_for_a_writer(tmp_path):
    ok_map, _ = movingai_files(tmp_path)
    fifo = tmp_path / "p.scen"
    os.mkfifo(fifo)
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "movingai", str(ok_map), str(fifo)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert (out.returncode, out.stderr) == (
        2,
        f"antroute: error: {fifo}: not a regular file (a device, pipe or folder); a MovingAI "
        "scenario file is a regular file of at most 64 MiB\n",
    )


@pytest.mark.parametrize(
    ("table", "key", "what"),
    [
        ("terrain", "dem", "a DEM"),
        ("[obstacles]", "raster", "an obstacle raster"),
        ("[no_fly]", "file", "a GIS layer"),
    ],
)
def test_every_scenario_file_key_refuses_a_device_and_a_folder_naming_what_is_allowed(
    tmp_path, table, key, what
):
    head = SCENARIO.split("[terrain]")[0]
    field = {"terrain": "terrain.dem", "[obstacles]": "obstacles[0].raster"}.get(
        table, "no_fly[0].file"
    )
    for target in ("/dev/zero", str(tmp_path)):
        path = tmp_path / "s.toml"
        path.write_text(f'{head}[{table}]\n{key} = "{target}"\n')
        with pytest.raises(antroute.ScenarioError) as e:
            antroute.load_scenario(str(path))
        assert str(e.value) == (
            f"{path}: {field}: {target}: not a regular file (a device, pipe or folder); {what} "
            "is a regular file of at most 2 GiB"
        )


def test_read_text_refuses_a_file_over_its_limit_and_one_that_is_not_its_encoding(tmp_path):
    path = tmp_path / "big.txt"
    path.write_bytes(b"x" * 101)
    with pytest.raises(inputs.FileRefused) as e:
        inputs.read_text(path, "a test file", limit=100)
    assert str(e.value) == f"{path}: 101 bytes; a test file is a regular file of at most 100 bytes"
    assert inputs.read_text(path, "a test file", limit=101) == "x" * 101
    path.write_bytes(b"\xff")
    with pytest.raises(UnicodeDecodeError):
        inputs.read_text(path, "a test file")


def npz_of_zeros(path, rows, cols):
    """A matplotlib-style .npz DEM whose `elevation` is rows x cols float64 zeros, streamed
    (never held in memory): a few MB on disk."""
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as z:
        with z.open("elevation.npy", "w", force_zip64=True) as f:
            header = {"descr": "<f8", "fortran_order": False, "shape": (rows, cols)}
            np.lib.format.write_array_header_1_0(f, header)
            chunk, left = bytes(1 << 24), rows * cols * 8
            while left:
                f.write(chunk[: min(left, len(chunk))])
                left -= min(left, len(chunk))
        for k, v in (("xmin", 8.0), ("xmax", 8.1), ("ymin", 47.1), ("ymax", 47.0)):
            with z.open(k + ".npy", "w") as f:
                np.lib.format.write_array(f, np.asarray(v))


def test_an_npz_decompression_bomb_is_refused_from_its_header(tmp_path):
    # 12000 x 12000 float64 zeros (1.07 GiB) in 5 MB: the loader decompressed it all (twice)
    # before the shape check (1.1 GB peak)
    npz_of_zeros(tmp_path / "bomb.npz", 12000, 12000)
    scenario = tmp_path / "s.toml"
    scenario.write_text(SCENARIO.format(dem="bomb.npz"))
    code, peak, err = measured("plan", scenario, "--planner", "astar")
    assert (code, err) == (
        2,
        f"antroute: error: {scenario}: terrain.dem: {tmp_path / 'bomb.npz'}: 12000 x 12000 "
        "samples; at most 67,108,864 (8192 x 8192)\n",
    )
    assert peak < 400, f"peak {peak} MiB"


def test_an_npz_member_that_is_not_numbers_or_not_one_number_is_refused_before_reading(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(dem="h.npz"))
    ramp = np.zeros((24, 32))
    np.savez(tmp_path / "h.npz", elevation=ramp.astype("U3"), xmin=8, xmax=9, ymin=47, ymax=46)
    with pytest.raises(antroute.ScenarioError, match=r"elevation must hold numbers, got dtype <U3"):
        antroute.load_scenario(str(path))
    np.savez(tmp_path / "h.npz", elevation=ramp, xmin=[8, 9], xmax=9, ymin=47, ymax=46)
    with pytest.raises(antroute.ScenarioError, match=r"xmin must be one number, got shape \(2,\)"):
        antroute.load_scenario(str(path))


def geotiff_of_zeros(path, side):
    """A deflate-compressed, tiled side x side float64 GeoTIFF of zeros, written tile by tile."""
    with rasterio.open(
        path, "w", driver="GTiff", width=side, height=side, count=1, dtype="float64",
        compress="deflate", tiled=True, blockxsize=512, blockysize=512,
    ) as d:  # fmt: skip
        tile = np.zeros((512, 512))
        for r in range(0, side, 512):
            for c in range(0, side, 512):
                d.write(tile, 1, window=Window(c, r, 512, 512))


def test_a_deflate_geotiff_of_zeros_is_read_only_where_the_map_lies(tmp_path):
    # 8192 x 8192 zeros in 0.5 MB: the loader decoded the whole raster and copied it three
    # times as float64 (1.3 GB peak) for a 32 x 24 map
    geotiff_of_zeros(tmp_path / "zeros.tif", 8192)
    scenario = tmp_path / "s.toml"
    scenario.write_text(SCENARIO.format(dem="zeros.tif"))
    code, peak, err = measured("plan", scenario, "--planner", "optimal")
    assert (code, err) == (0, "")  # and no NotGeoreferencedWarning on stderr
    assert peak < 400, f"peak {peak} MiB"


@pytest.mark.parametrize("kind", ["npy", "tif"])
def test_a_part_read_gives_the_heights_of_the_whole(tmp_path, kind):
    rng = np.random.default_rng(7)
    south_first = rng.uniform(0, 900, size=(300, 400))
    if kind == "npy":
        np.save(tmp_path / "h.npy", south_first)
    else:
        with rasterio.open(
            tmp_path / "h.tif", "w", driver="GTiff", width=400, height=300, count=1,
            dtype="float64",
        ) as d:  # fmt: skip
            d.write(south_first[::-1], 1)
    path = tmp_path / "s.toml"
    path.write_text(
        SCENARIO.format(dem=f"h.{kind}") + "dem_origin = [-117.25, -81.5]\ndem_cell_km = 5.0\n"
    )
    heights = antroute.load_scenario(str(path)).terrain_heights()
    # the map's point (i, j) is sample ((i + 117.25) / 0.5, (j + 81.5) / 0.5), bilinear
    i, j = np.meshgrid(np.arange(32), np.arange(24))
    u, v = (i + 117.25) * 2, (j + 81.5) * 2
    i0, j0 = np.floor(u).astype(int), np.floor(v).astype(int)
    fu, fv = u - i0, v - j0
    h = south_first
    want = (h[j0, i0] * (1 - fu) + h[j0, i0 + 1] * fu) * (1 - fv) + (
        h[j0 + 1, i0] * (1 - fu) + h[j0 + 1, i0 + 1] * fu
    ) * fv
    assert np.allclose(heights, want.astype(np.float32), rtol=0, atol=1e-3)


def png_header_only(path, width, height):
    """A PNG whose header declares width x height 8-bit grey pixels and holds one row."""

    def chunk(kind, data):
        crc = struct.pack(">I", zlib.crc32(kind + data))
        return struct.pack(">I", len(data)) + kind + data + crc

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    idat = zlib.compress(b"\0" * (width + 1))
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")
    )


@pytest.mark.parametrize("side", [10_000, 20_000])
def test_a_huge_png_is_refused_from_its_header_in_one_line(tmp_path, side):
    # 10000 x 10000 also printed Pillow's DecompressionBombWarning; 20000 x 20000 was "not an
    # image Pillow reads"
    png_header_only(tmp_path / "wall.png", side, side)
    scenario = tmp_path / "s.toml"
    scenario.write_text(SCENARIO.split("[terrain]")[0] + '[[obstacles]]\nraster = "wall.png"\n')
    code, peak, err = measured("plan", scenario, "--planner", "astar")
    prefix = f"antroute: error: {scenario}: obstacles[0].raster: {tmp_path / 'wall.png'}: "
    assert code == 2 and err.count("\n") == 1 and err.startswith(prefix), err
    if side == 10_000:
        assert err == prefix + "10000 x 10000 pixels; at most 4096 x 4096 are read\n"
    else:
        assert err.startswith(prefix + "at most 4096 x 4096 pixels are read (Image size ")
    assert peak < 400, f"peak {peak} MiB"


def test_an_npz_of_many_members_is_refused_from_the_zip_end_record(tmp_path):
    # zipfile reads the whole central directory (a few hundred bytes of memory a member) first
    with zipfile.ZipFile(tmp_path / "many.npz", "w") as z:
        for i in range(70_000):  # past 65,535: the count is in the ZIP64 end record
            z.writestr(f"m{i}.npy", b"")
    path = tmp_path / "s.toml"
    path.write_text(SCENARIO.format(dem="many.npz"))
    with pytest.raises(antroute.ScenarioError) as e:
        antroute.load_scenario(str(path))
    assert str(e.value) == (
        f"{path}: terrain.dem: {tmp_path / 'many.npz'}: 70,000 members in a 3,908,890-byte "
        "directory; an .npz DEM holds elevation, xmin, xmax, ymin, ymax, and at most 64 members "
        "are read"
    )


def test_a_georeferenced_part_read_reprojects_as_the_whole_raster(tmp_path):
    # 0.001 deg samples around (47, 8): the 32 x 24 km map needs about 400 x 220 of 1200 x 1200
    rng = np.random.default_rng(3)
    heights = rng.uniform(100, 900, size=(1200, 1200))
    with rasterio.open(
        tmp_path / "h.tif", "w", driver="GTiff", width=1200, height=1200, count=1,
        dtype="float64", crs="EPSG:4326",
        transform=rasterio.transform.from_origin(7.4, 47.6, 0.001, 0.001),
    ) as d:  # fmt: skip
        d.write(heights, 1)
    base = SCENARIO.format(dem="h.tif").replace(
        "cell_km = 10.0\norigin = [0, 0]", "cell_km = 1.0\norigin = [-16, -12]\n"
        "geo_origin = [47.0, 8.0]"
    )  # fmt: skip
    path = tmp_path / "s.toml"
    path.write_text(base)
    part = antroute.load_scenario(str(path)).terrain_heights()
    # fill_nodata reads the whole raster (a fill looks at every sample); none is missing here
    path.write_text(base + "fill_nodata = true\n")
    whole = antroute.load_scenario(str(path)).terrain_heights()
    # GDAL's source coordinates are taken from the part's own origin: equal to rounding
    assert np.allclose(part, whole, rtol=0, atol=1e-6)
    assert 100 <= part.min() < part.max() <= 900


def test_a_georeferenced_deflate_geotiff_is_read_only_where_the_map_lies(tmp_path):
    # 8192 x 8192 samples of 300 m around (47, 8) in 0.8 MB: 1.8 GB peak, the whole raster read
    with rasterio.open(
        tmp_path / "geo.tif", "w", driver="GTiff", width=8192, height=8192, count=1,
        dtype="float64", crs="EPSG:4326", compress="deflate", tiled=True, blockxsize=512,
        blockysize=512, transform=rasterio.transform.from_origin(7.5, 47.5, 1 / 8192, 1 / 8192),
    ) as d:  # fmt: skip
        tile = np.full((512, 512), 300.0)
        for r in range(0, 8192, 512):
            for c in range(0, 8192, 512):
                d.write(tile, 1, window=Window(c, r, 512, 512))
    scenario = tmp_path / "s.toml"
    placed = "cell_km = 1.0\norigin = [-16, -12]\ngeo_origin = [47.0, 8.0]\n[uav]\nspeed_kmh = 100"
    scenario.write_text(
        SCENARIO.format(dem="geo.tif").replace("cell_km = 10.0\norigin = [0, 0]", placed)
    )
    code, peak, err = measured("plan", scenario, "--planner", "optimal")
    assert (code, err) == (0, "")
    assert peak < 600, f"peak {peak} MiB"  # 290 MiB measured: the part read and GDAL's warp
