"""Terrain masking against GDAL's viewshed: agreement and speed (issue 16).

For each DEM side (default 1024 2048 4096 8192) this writes one synthetic DEM (eq. 9 peaks plus
rough multi-scale relief, 30 m cells, 236 to about 2500 m), runs ``gdal_viewshed -om DEM -cc 0.75
-oz 10`` on it from the highest point of its central quarter, and antroute's masking surface (the
``terrain_mask`` example) on the same heights, observer and curvature (k = 4/3 on a sphere of
6371 km: the DEM's CRS is a transverse Mercator on that sphere, so both use the same radius). It
prints a Markdown table: the share of grid points where both call a point visible or both hidden,
at the ground (``-tz 0``) and 100 m above it (``-tz 100``), the same among the points that either
calls visible, the median and 99th percentile of |difference| of the masking altitudes, and grid
points per second of each on one core (``taskset -c 0``; GDAL's time is the whole command, reading
and writing an uncompressed GeoTIFF on /dev/shm; antroute's the sweep).

Needs ``gdal_viewshed`` and ``gdal_translate`` (Debian: ``apt-get install -y gdal-bin``) and numpy.
Run: ``.venv/bin/python benches/terrain_gdal.py [--sides 1024 2048] [--repeats 2]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
CELL_M = 30.0
ANTENNA_M = 10.0
SPHERE = "+proj=tmerc +lat_0=0 +lon_0=15 +k=1 +x_0=500000 +y_0=0 +R=6371000 +units=m +no_defs"


def synthetic_dem(side: int, seed: int = 16) -> np.ndarray:
    """Heights (rows x cols, row 0 south) in metres: eq. 9 peaks and rough relief."""
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:side, 0:side].astype(np.float32)
    dem = np.full((side, side), 236.0, dtype=np.float32)
    for _ in range(24):
        x0, y0 = rng.uniform(0, side, 2)
        xs, ys = rng.uniform(0.02, 0.12, 2) * side
        dem += rng.uniform(200, 1500) * np.exp(-(((x - x0) / xs) ** 2) - ((y - y0) / ys) ** 2)
    # Rough relief: random grids of 8 to side/8 points, interpolated up and summed.
    n = 8
    while n <= side // 8:
        coarse = rng.normal(0.0, 400.0 * n / side + 5.0, (n + 1, n + 1)).astype(np.float32)
        t = np.linspace(0, n, side, dtype=np.float32)
        i0 = np.minimum(t.astype(int), n - 1)
        f = t - i0
        rows = coarse[i0] * (1 - f)[:, None] + coarse[i0 + 1] * f[:, None]
        dem += rows[:, i0] * (1 - f)[None, :] + rows[:, i0 + 1] * f[None, :]
        n *= 4
    return np.clip(dem, 0.0, 8000.0)


def run(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def observer(dem: np.ndarray) -> tuple[int, int]:
    """The highest grid point (column, row) of the central quarter: a radar on a hilltop."""
    side = dem.shape[0]
    lo, hi = side // 2 - side // 8, side // 2 + side // 8
    r, c = np.unravel_index(np.argmax(dem[lo:hi, lo:hi]), (hi - lo, hi - lo))
    return int(c) + lo, int(r) + lo


def gdal_surface(
    dem: np.ndarray, obs: tuple[int, int], work: Path, repeats: int
) -> tuple[np.ndarray, float]:
    """GDAL's -om DEM masking altitudes (row 0 south) and its best wall time in seconds."""
    side = dem.shape[0]
    raw = work / "dem.bil"
    np.flipud(dem).astype("<f4").tofile(raw)  # GDAL's row 0 is the north edge
    (work / "dem.hdr").write_text(
        f"BYTEORDER I\nLAYOUT BIL\nNROWS {side}\nNCOLS {side}\nNBANDS 1\nNBITS 32\n"
        f"PIXELTYPE FLOAT\nULXMAP {CELL_M / 2}\nULYMAP {side * CELL_M - CELL_M / 2}\n"
        f"XDIM {CELL_M}\nYDIM {CELL_M}\n"
    )
    tif = work / "dem.tif"
    run(["gdal_translate", "-q", "-of", "GTiff", "-a_srs", SPHERE, str(raw), str(tif)])
    # Column c's centre is at x = (c + 0.5) cells; row r from the south is row side - 1 - r from
    # the north, whose centre is at y = (r + 0.5) cells up from the south edge.
    ox, oy = (obs[0] + 0.5) * CELL_M, (obs[1] + 0.5) * CELL_M
    out = work / "gdal.tif"
    best = float("inf")
    for _ in range(repeats):
        out.unlink(missing_ok=True)
        start = time.perf_counter()
        run(
            [
                *("taskset", "-c", "0", "gdal_viewshed", "-q", "-om", "DEM", "-cc", "0.75"),
                *("-oz", str(ANTENNA_M), "-ox", str(ox), "-oy", str(oy), str(tif), str(out)),
            ]
        )
        best = min(best, time.perf_counter() - start)
    run(["gdal_translate", "-q", "-of", "EHdr", "-ot", "Float32", str(out), str(work / "g.bil")])
    got = np.fromfile(work / "g.bil", dtype="<f4").reshape(side, side)
    return np.flipud(got), best


def antroute_surface(
    dem: np.ndarray, obs: tuple[int, int], work: Path, repeats: int
) -> tuple[np.ndarray, float]:
    side = dem.shape[0]
    raw, out = work / "dem.f32", work / "ours.f32"
    dem.astype("<f4").tofile(raw)
    exe = ROOT / "target" / "release" / "examples" / "terrain_mask"
    args = [str(raw), str(side), str(side), str(CELL_M / 1000), *map(str, obs), str(ANTENNA_M)]
    res = run(["taskset", "-c", "0", str(exe), *args, str(out), str(repeats)])
    report = json.loads(res.stdout.strip().splitlines()[-1])
    return np.fromfile(out, dtype="<f4").reshape(side, side), report["seconds"]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sides", type=int, nargs="+", default=[1024, 2048, 4096, 8192])
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args()
    for tool in ("gdal_viewshed", "gdal_translate", "taskset"):
        if shutil.which(tool) is None:
            print(f"{tool} not found: apt-get install -y gdal-bin", file=sys.stderr)
            return 2
    run(
        [
            "cargo",
            "build",
            "--release",
            "--quiet",
            "-p",
            "antroute-core",
            "--example",
            "terrain_mask",
        ],
        cwd=ROOT,
    )
    print(
        "| DEM | seen at ground / + 100 m (GDAL) | agree at ground | agree at ground + 100 m "
        "| of those either sees, both see (ground / + 100 m) | median / p99 abs. diff (m) "
        "| GDAL (M cells/s) | antroute (M cells/s) | ratio |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    base = "/dev/shm" if os.path.isdir("/dev/shm") else None
    for side in args.sides:
        dem = synthetic_dem(side)
        with tempfile.TemporaryDirectory(dir=base) as tmp:
            work = Path(tmp)
            obs = observer(dem)
            gdal, t_gdal = gdal_surface(dem, obs, work, args.repeats)
            ours, t_ours = antroute_surface(dem, obs, work, args.repeats)
        ok = np.isfinite(gdal) & np.isfinite(ours) & (gdal > -1e30)
        cells = side * side
        agree = [
            float(np.mean((ours[ok] <= dem[ok] + tz) == (gdal[ok] <= dem[ok] + tz)))
            for tz in (0.0, 100.0)
        ]
        diff = np.abs(ours[ok].astype(np.float64) - gdal[ok])
        seen = [float(np.mean(gdal[ok] <= dem[ok] + tz)) for tz in (0.0, 100.0)]
        both = []
        for tz in (0.0, 100.0):
            a, b = ours[ok] <= dem[ok] + tz, gdal[ok] <= dem[ok] + tz
            both.append(float(np.sum(a & b)) / max(1, int(np.sum(a | b))))
        print(
            f"| {side} x {side} | {100 * seen[0]:.0f} % / {100 * seen[1]:.0f} % "
            f"| {100 * agree[0]:.2f} % | {100 * agree[1]:.2f} % "
            f"| {100 * both[0]:.1f} % / {100 * both[1]:.1f} % "
            f"| {np.median(diff):.2f} / {np.percentile(diff, 99):.1f} "
            f"| {cells / t_gdal / 1e6:.1f} | {cells / t_ours / 1e6:.1f} "
            f"| {t_gdal / t_ours:.1f} x |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
