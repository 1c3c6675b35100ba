"""What a new user met in the first hour: summaries that say what happened, in numbers that read
right (each test fails on the behaviour the user reported)."""

from __future__ import annotations

import re
import subprocess
import sys

from cli_run import antroute as cli

import antroute
from antroute.cli.plan import _num, _summary


def test_a_number_that_rounds_to_zero_is_printed_without_a_sign():
    assert _num(-1e-12, ".3f", " threat-km") == "0.000 threat-km"
    assert _num(-0.0, ".2f") == "0.00"
    assert _num(-0.004, ".2f") == "0.00"
    assert _num(-0.005001, ".2f") == "-0.01"
    assert _num(None, ".2f") == "n/a"


def test_3d_summary_says_why_a_feasible_route_is_inside_a_2d_circle():
    result = antroute.plan("terrain-valley-radar", "optimal")
    assert result.feasible and result.min_clearance_km < 0 and result.masked_crossings == 1
    line = next(ln for ln in _summary(result).splitlines() if "min clearance" in ln)
    assert line.endswith(
        "min clearance of the 2D circles -4.00 km (inside a circle where the terrain hides the "
        "route from the radar)"
    )


def test_generate_says_what_it_wrote_for_random_and_terrain_scenarios(tmp_path):
    done = cli("generate", "--size", 32, "--seed", 3, "--out", "g.toml", cwd=tmp_path)
    assert done.returncode == 0
    assert done.stderr == (
        "g.toml: random scenario: 32 x 32 cells, 7 radars, seed 3, start [-12, -13], target "
        "[12, 10]\n"
    )
    done = cli("generate", "--size", 32, "--seed", 3, "--terrain", cwd=tmp_path)
    assert done.stdout.startswith('name = "generated-terrain-32-3"')
    assert done.stderr.startswith("<stdout>: random terrain scenario: 32 x 32 cells")
    quiet = cli("generate", "--size", 32, "--seed", 3, "--quiet", cwd=tmp_path)
    assert quiet.stderr == ""


def test_sweep_table_shows_a_planner_once_for_values_it_does_not_take(tmp_path):
    import os

    env = {**os.environ, "COLUMNS": "150"}
    done = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "sweep", "paper-two-adjusted", "--grid",
         "planner=aco,optimal", "alpha=1,2", "--set", "iterations=20", "--seeds", "3", "--out",
         str(tmp_path / "s.db")],
        capture_output=True, text=True, env=env,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    table = done.stdout
    assert table.count("as above (optimal takes no alpha)") == 1
    # the unit follows the figures, not the count, and the reason for no interval is said once
    assert re.search(r"\d+\.\d\d ± \d+\.\d\d km \(n = 3\)", table)
    assert "n = 3 km" not in table and "too few runs for an interval" not in table
    assert table.count("fewer than 5 runs, too few for a 95 % confidence interval") == 1
    assert max(len(line) for line in table.splitlines()) <= 150


def test_summary_says_when_no_ant_reached_the_target_within_its_steps():
    r = antroute.plan("paper-four-threats", seed=0, ants=5, iterations=3, max_steps=3)
    assert r.status == "no_path"
    assert (
        "  no route found within the planner's limits: no ant reached the target in 3 "
        "iterations; a walk ends at a dead end or after max_steps = 3 moves (--max-steps; the "
        "map may need longer walks)"
    ) in _summary(r).splitlines()
