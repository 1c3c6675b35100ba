"""Issue 21 A as a user sees it: both turning radii with every plan, the warning on eq. 3 at a
low load factor, the safety margin kept by the plan and stated by every export, and bad turn or
margin keys refused in one line with exit 2."""

import csv
import io
import itertools
import json
import math
import subprocess
import sys

import pytest

import antroute
from antroute.io import export

# a corridor: y = 10 passes 1 cell (0.5 km) from a radar area and from a no-fly zone
CORRIDOR = """\
name = "corridor"
start = [2, 10]
target = [37, 10]
[map]
cells = [40, 21]
cell_km = 0.5
origin = [0, 0]
geo_origin = [47.0, 8.0]
[uav]
speed_kmh = 185
max_load_factor = 1.155
turn_limit_deg = 45
[threat]
{margin}
[[radar]]
center = [24, 6]
radius = 3
[[no_fly]]
polygon = [[10, 11], [15, 11], [15, 15], [10, 15]]
"""

WARNING = (
    "uav.max_load_factor = 1.155 is under 3: eq. 3 (R = v^2 / (n g)) gives R_min = 0.233 km, "
    "50.0 % smaller than the 0.466 km of a level coordinated turn (v^2 / (g sqrt(n^2 - 1))), so "
    'the route may ask for turns the aircraft cannot fly; set uav.turn_model = "level"'
)


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)], capture_output=True, text=True
    )


def write(tmp_path, text, name="s.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_every_plan_prints_both_radii_and_warns_on_eq_3_at_a_low_load_factor(tmp_path):
    path = write(tmp_path, CORRIDOR.format(margin=""))
    out = run("plan", path, "--planner", "optimal", "--json", tmp_path / "r.json")
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[1] == (
        "  R_min = 0.23 km (eq. 3, turn_model = paper; a level turn: 0.47 km), turn limit 45 deg"
    )
    assert f"  warning: {WARNING}" in lines
    data = json.loads((tmp_path / "r.json").read_text())
    v2_g = (185 / 3.6) ** 2 / 9.80665 / 1000
    assert data["turn_model"] == "paper"
    assert data["r_min_km"] == data["r_min_paper_km"] == pytest.approx(v2_g / 1.155, rel=1e-12)
    assert data["r_min_level_km"] == pytest.approx(v2_g / math.sqrt(1.155**2 - 1), rel=1e-12)
    assert WARNING in data["warnings"]
    # the key the warning names fixes it
    level = write(
        tmp_path, CORRIDOR.format(margin="").replace("[threat]", 'turn_model = "level"\n[threat]')
    )
    out = run("plan", level, "--planner", "optimal")
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines()[1] == (
        "  R_min = 0.47 km (level turn, turn_model = level; eq. 3: 0.23 km), turn limit 45 deg"
    )
    assert "turn_model" not in out.stdout.split("turn limit")[1]


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("max_load_factor = 1.155", "max_bank_deg = 85"),
         "s.toml:11: uav.max_bank_deg: must be more than 0 and at most 80 degrees, got 85"),
        (("max_load_factor = 1.155", "max_load_factor = 2\nmax_bank_deg = 30"),
         "s.toml:12: uav.max_bank_deg: give either max_load_factor or max_bank_deg, not both"),
        (("[threat]\n", "[threat]\nmargin_km = -0.05\n"),
         "s.toml:14: threat.margin_km: must be a distance from 0 to 10000 km, got -0.05"),
        (("radius = 3\n", "radius = 3\nmargin_km = -1\n"),
         "s.toml:18: radar[0].margin_km: must be a distance from 0 to 10000 km, got -1"),
    ],
)  # fmt: skip
def test_bad_turn_and_margin_keys_exit_2_with_one_line(tmp_path, edit, message):
    path = write(tmp_path, CORRIDOR.format(margin="").replace(*edit))
    out = run("plan", path)
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].endswith(message), out.stderr


def _point_segment(p, c, d):
    dx, dy = d[0] - c[0], d[1] - c[1]
    len2 = dx * dx + dy * dy
    t = max(0.0, min(1.0, ((p[0] - c[0]) * dx + (p[1] - c[1]) * dy) / len2)) if len2 else 0.0
    return math.hypot(c[0] + t * dx - p[0], c[1] + t * dy - p[1])


def _distance_to_square(a, b):
    """Least distance from the segment a-b to the zone's square (the route starts outside the
    convex zone, so a leg entering it would cross an edge: distance 0 at the crossing, which
    the end-to-edge distances of two crossing segments do not show, hence the crossing test)."""
    zone = [(10, 11), (15, 11), (15, 15), (10, 15)]

    def side(o, p, q):
        return (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])

    best = math.inf
    for k in range(4):
        c, d = zone[k], zone[(k + 1) % 4]
        if side(a, b, c) * side(a, b, d) < 0 and side(c, d, a) * side(c, d, b) < 0:
            return 0.0
        best = min(best, _point_segment(a, c, d), _point_segment(b, c, d))
        best = min(best, _point_segment(c, a, b), _point_segment(d, a, b))
    return best


def test_a_plan_with_a_margin_keeps_it_and_every_export_states_it(tmp_path):
    scenario = antroute.Scenario.from_toml(CORRIDOR.format(margin="margin_km = 0.75"), "m.toml")
    r = antroute.plan(scenario, planner="optimal", trajectory=True)
    assert r.feasible and r.trajectory["clear"]
    km = 0.5
    for line in (r.waypoints, r.trajectory["points"]):
        for a, b in itertools.pairwise(line):
            radar = _point_segment((24, 6), a, b) - 3
            assert radar * km >= 0.75 - 1e-6
            assert _distance_to_square(a, b) * km >= 0.75 - 1e-6
    assert r.min_clearance_km >= 0.75 - 1e-9
    # without the margin the route runs straight, 0.5 km from both
    assert antroute.plan(
        antroute.Scenario.from_toml(CORRIDOR.format(margin=""), "m.toml"), planner="optimal"
    ).min_clearance_km == pytest.approx(0.5)
    stated = "safety margin 0.75 km outside every radar area and no-fly zone"
    m = export.export(r, "geojson", tmp_path / "m.geojson")
    assert stated in m.note
    features = json.loads((tmp_path / "m.geojson").read_text())["features"]
    kinds = {f["properties"]["kind"]: f["properties"] for f in features}
    assert kinds["radar"]["margin_km"] == 0.75 and kinds["no_fly"]["margin_km"] == 0.75
    assert stated in kinds["route"]["note"]
    export.export(r, "csv", tmp_path / "m.csv")
    assert stated in next(csv.DictReader(io.StringIO((tmp_path / "m.csv").read_text())))["note"]
    export.export(r, "kml", tmp_path / "m.kml")
    assert stated in (tmp_path / "m.kml").read_text()
    export.export(r, "qgc-plan", tmp_path / "m.plan")
    assert stated in json.loads((tmp_path / "m.plan").read_text())["antroute"]["note"]


def test_a_route_without_margin_is_refused_by_the_export_recheck_with_one(tmp_path):
    r = antroute.plan(
        antroute.Scenario.from_toml(CORRIDOR.format(margin=""), "m.toml"), planner="optimal"
    )
    data = r.to_dict()
    assert "safety margin 0 km" in export.prepare(data).note
    data["scenario_definition"]["threat"]["margin_km"] = 0.75
    with pytest.raises(
        export.ExportError, match=r"inside its 0\.75 km margin \(and \d+ more\); refusing"
    ):
        export.prepare(data)


def test_a_radar_added_from_python_keeps_its_own_margin():
    s = antroute.Scenario.from_toml(CORRIDOR.format(margin=""), "m.toml")
    with pytest.raises(antroute.ScenarioError, match=r"radar\[1\]\.margin_km: must be a distance"):
        s.with_radar([30, 15], 1, margin_km=-1)
    wider = s.without_radar(0).with_radar([24, 6], 3, margin_km=0.75)
    assert antroute.plan(wider, planner="optimal").min_clearance_km >= 0.75 - 1e-9
