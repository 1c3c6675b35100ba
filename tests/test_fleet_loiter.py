"""Loiter turns from the CLI and the Python API: a member that slowing to min_speed_kmh leaves
too early flies whole turns of its tightest circle, and the summary and JSON say where."""

from __future__ import annotations

import json

from cli_run import antroute as run_cli

import antroute

UNEQUAL = """
name = "unequal"
start = [-15, -12]
target = [15, -12]
[map]
cells = [40, 48]
cell_km = 1.0
[uav]
speed_kmh = 360
headings = 8
turn_limit_deg = 45
[fleet]
separation_km = 2
arrival_window_s = 10
min_speed_kmh = 300
[[member]]
name = "long"
[[member]]
name = "short"
start = [-15, 4]
target = [0, 4]
"""


def test_a_member_too_early_at_min_speed_loiters_and_the_summary_and_json_say_where(tmp_path):
    path = tmp_path / "unequal.toml"
    path.write_text(UNEQUAL)
    out = tmp_path / "fleet.json"
    done = run_cli("plan", path, "--planner", "prioritised", "--json", out)
    assert done.returncode == 0, done.stderr
    assert "short: route feasible: 24.66 km" in done.stdout
    assert ", after 1 loiter turn at (-14, 4); violations" in done.stdout
    members = json.loads(out.read_text())["members"]
    assert [(m["loiter_turns"], m["loiter_at"]) for m in members] == [(0, None), (1, [-14, 4])]
    fleet = antroute.plan(antroute.load_scenario(path), "prioritised")
    assert fleet.feasible and fleet.arrival_spread_s <= 10.0
    assert fleet.member("short").loiter_turns == 1
