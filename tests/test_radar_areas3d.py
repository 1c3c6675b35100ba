"""Issue 29: a 3D route is never called feasible while a radar sees it inside its area, and the
3D checker's clearance is exact, so that `export`, which trusts it, refuses a leg that dips below
the clearance between the sample points."""

import itertools
import json
import math

import numpy as np
import pytest
from cli_run import antroute as cli

import antroute
from antroute import load_scenario
from antroute.io.export import ExportError, _headings, prepare

TINY = """name = "tiny-radar"
start = [1, 1]
target = [38, 1]
[map]
cells = [40, 4]
cell_km = {cell_km}
origin = [0, 0]
[uav]
speed_kmh = 300
max_load_factor = 3
min_clearance_m = 100
[terrain]
[[radar]]
center = [10.05, 1.0]
radius = {radius}
height_m = 100
"""


def least_slant_cells(data, center, antenna_z, cell_km):
    """The least slant distance (cells) from the antenna to the route's straight 3D legs, found
    here on its own: the closest point of each leg, altitude linear along it."""
    m = cell_km * 1000.0
    best = math.inf
    pts, alts = data["waypoints"], data["altitudes_m"]
    for (a, b), (za, zb) in zip(itertools.pairwise(pts), itertools.pairwise(alts), strict=True):
        d = (b[0] - a[0], b[1] - a[1], (zb - za) / m)
        e = (a[0] - center[0], a[1] - center[1], (za - antenna_z) / m)
        dd = sum(x * x for x in d)
        f = min(1.0, max(0.0, -sum(x * y for x, y in zip(d, e, strict=True)) / dd)) if dd else 0.0
        best = min(best, math.dist([0, 0, 0], [ei + f * di for ei, di in zip(e, d, strict=True)]))
    return best


@pytest.mark.parametrize(
    ("cell_km", "radius", "planners"),
    [(100.0, 0.049, ["optimal"]), (1.0, 0.04, ["optimal", "aco", "astar", "theta-star"])],
)
def test_the_tiny_radar_is_gone_round_or_the_route_is_infeasible_never_flown_through(
    tmp_path, cell_km, radius, planners
):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY.format(cell_km=cell_km, radius=radius))
    out = tmp_path / "r.json"
    for planner in planners:
        done = cli("plan", path, "--planner", planner, "--json", out)
        assert done.returncode in (0, 1), done.stderr
        data = json.loads(out.read_text())
        if data["feasible"]:
            assert done.returncode == 0, planner
            # the antenna stands 100 m above flat ground at 0 m
            slant = least_slant_cells(data, (10.05, 1.0), 100.0, cell_km)
            assert slant >= radius, f"{planner}: {slant} cells from the antenna"
            assert data["threat_violations"] == 0
        else:
            assert done.returncode == 1, planner


def test_export_refuses_a_3d_result_whose_leg_dips_below_the_clearance_between_samples(tmp_path):
    # flat ground at 0 m with a wall 200 m high along column x = 5, 0.1 km cells; the route flies
    # level at 300 m, exactly 100 m over the wall
    heights = np.zeros((4, 12))
    heights[:, 5] = 200.0
    np.save(tmp_path / "wall.npy", heights)
    (tmp_path / "wall.toml").write_text(
        'name = "wall"\nstart = [1, 1]\ntarget = [10, 2]\n[map]\ncells = [12, 4]\n'
        "cell_km = 0.1\norigin = [0, 0]\n[uav]\nmin_clearance_m = 100\nstart_alt_m = 300\n"
        'target_alt_m = 300\nceiling_m = 300\n[terrain]\ndem = "wall.npy"\n'
    )
    r = antroute.plan(load_scenario(tmp_path / "wall.toml"), planner="optimal")
    assert r.feasible
    prepare(r.to_dict(), source="wall.json")
    # tampered into one straight leg at 295 m: its 92 sample points (0.1 cell apart) miss the
    # wall's crest (the nearest stand on ground 191.2 m high, 103.8 m below the leg), where it
    # is only 95 m above the ground
    d = r.to_dict()
    d["waypoints"] = [[1.0, 1.0], [10.0, 2.0]]
    d["altitudes_m"] = [295.0, 295.0]
    d["headings_deg"] = _headings([(1.0, 1.0), (10.0, 2.0)])
    with pytest.raises(ExportError, match="clearance"):
        prepare(d, source="tampered.json")
