"""The wander walk (`walk = "wander"`, `--walk wander`): the paper's NetLogo turtles plan every
paper map feasibly, reproducibly, nearly every ant arrives, and a bad walk or step limit is
refused by name."""

import json
import subprocess
import sys

import pytest

import antroute

PAPER_MAPS = [
    "paper-threat-free",
    "paper-two-transverse",
    "paper-two-longitudinal",
    "paper-two-adjusted",
    "paper-three-threats",
    "paper-four-threats",
]


def cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)], capture_output=True, text=True
    )


@pytest.mark.parametrize("name", PAPER_MAPS)
@pytest.mark.parametrize("variant", ["paper", "mmas"])
def test_wander_plans_every_paper_map_feasibly(name, variant):
    r = antroute.plan(
        name, walk="wander", variant=variant, ants=20, iterations=20, seed=1, certify=True
    )
    assert r.status == "found"
    assert r.feasible, (name, variant)
    assert r.parameters["walk"] == "wander"
    # the route is a simple path: the checker's turn and threat counts are 0 and no cell repeats
    cells = [tuple(p) for p in r.waypoints]
    assert len(set(cells)) == len(cells)
    assert r.turn_violations == 0 and r.threat_violations == 0


def test_wander_same_seed_same_route_and_more_steps_than_tabu():
    a = antroute.plan("paper-four-threats", walk="wander", variant="paper", ants=20,
                      iterations=10, seed=5)  # fmt: skip
    b = antroute.plan("paper-four-threats", walk="wander", variant="paper", ants=20,
                      iterations=10, seed=5, threads=2)  # fmt: skip
    assert a.waypoints == b.waypoints and a.steps_total == b.steps_total
    tabu = antroute.plan("paper-four-threats", variant="paper", ants=20, iterations=10, seed=5)
    assert a.steps_total > tabu.steps_total


def test_nearly_every_wander_ant_arrives_on_paper_four_threats():
    r = antroute.plan("paper-four-threats", walk="wander", variant="paper", ants=50,
                      iterations=20, seed=0)  # fmt: skip
    arrived = sum(it["arrived"] for it in r.per_iteration)
    assert arrived / (50 * 20) >= 0.95
    # the default step limit, filled in for the result
    assert r.parameters["max_steps"] == 4096


def test_cli_walk_wander_exits_feasible_and_bad_values_exit_2():
    out = cli("plan", "paper-four-threats", "--walk", "wander", "--variant", "paper",
              "--ants", "20", "--iterations", "20", "--json", "-", "--quiet")  # fmt: skip
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["parameters"]["walk"] == "wander"
    bad = cli("plan", "paper-four-threats", "--walk", "roam")
    assert bad.returncode == 2
    assert "argument --walk: invalid choice: 'roam'" in bad.stderr
    assert "tabu" in bad.stderr and "wander" in bad.stderr
    limit = cli("plan", "paper-four-threats", "--walk", "wander", "--max-steps", "2000000")
    assert limit.returncode == 2, limit.stderr
    # the CLI names the option the user typed (cli.common.in_flags), the engine the parameter
    assert (
        '--max-steps: with walk = "wander" at most 1000000 are supported (every ant keeps its '
        "path of max_steps moves), got 2000000" in limit.stderr
    )
