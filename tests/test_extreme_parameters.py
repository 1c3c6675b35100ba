"""Colony parameters at the corners of their ranges (issue 14): the two commands that crashed
the interpreter (tau^alpha overflowed and the roulette walked ants off the map) now plan."""

import json
import subprocess
import sys

import pytest

import antroute


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
    )


@pytest.mark.parametrize(
    ("alpha", "q", "seed"),
    [
        # aborted with "double free or corruption" (exit 134) before, seed 0 segfaulted here
        (10, "1e40", 0),
        (10, "1e40", 2),
        # segfaulted before
        (20, "1e100", 5),
    ],
)
def test_the_issue_commands_exit_0_with_a_feasible_route(tmp_path, alpha, q, seed):
    out_json = tmp_path / "route.json"
    out = run(
        "plan", "paper-four-threats", "--variant", "paper", "--alpha", alpha, "--rho", 1,
        "--q", q, "--seed", seed, "--json", out_json,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    result = json.loads(out_json.read_text())
    assert result["status"] == "found"
    assert result["feasible"] is True
    assert result["parameters"]["alpha"] == alpha
    assert result["parameters"]["q"] == float(q)


def test_corner_parameters_plan_from_python_without_killing_the_interpreter():
    scenario = antroute.load_scenario("paper-four-threats")
    for params in [
        {"variant": "paper", "alpha": 10, "rho": 1, "q": 1e40},
        {"variant": "paper", "alpha": 20, "beta": 20, "gamma": 20, "rho": 1, "q": 1e100},
        {"variant": "mmas", "alpha": 20, "rho": 5e-324, "q": 1e100, "tau0": 1e100},
        {"variant": "mmas", "alpha": 20, "rho": 1e-300, "q": 1e-308, "p_best": 1e-300},
        {"variant": "paper", "alpha": 20, "q": 5e-324, "tau0": 1e-308, "pheromone": "move"},
    ]:
        statuses = set()
        for seed in range(5):
            result = antroute.plan(scenario, seed=seed, ants=10, iterations=40, **params)
            # a small colony may find nothing; what it finds keeps out of every radar area
            assert result.status in ("found", "no_path"), params
            assert result.feasible or result.status == "no_path", params
            statuses.add(result.status)
        assert "found" in statuses, params
