"""The colony's step limit on a maze (issue 30): the default `aco` plans the generated 256 maze,
whose shortest route (9,708 moves) is far longer than 4 x (columns + rows) = 2,048, to a feasible
route, its limit derived from the distance field; a given limit too short for any route is said in
the summary and in the result's warnings."""

from __future__ import annotations

import json

import pytest
from cli_run import antroute


@pytest.fixture(scope="module")
def maze(tmp_path_factory):
    folder = tmp_path_factory.mktemp("maze")
    done = antroute(
        "generate", "--raster", "maze", "--size", 256, "--seed", 1, "--out", "maze.toml",
        cwd=folder,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return folder


def test_the_default_colony_plans_the_256_maze_to_a_feasible_route(maze):
    done = antroute("plan", "maze.toml", "--json", "r.json", "--quiet", cwd=maze)
    assert done.returncode == 0, done.stderr
    result = json.loads((maze / "r.json").read_text())
    assert result["feasible"]
    # the limit covers twice the shortest route, which the field finds 9,708 cells long
    assert result["parameters"]["max_steps"] == 2 * 9708
    assert len(result["waypoints"]) - 1 >= 9708
    assert not result["warnings"]


def test_a_step_limit_too_short_for_the_maze_is_said_in_the_summary_and_the_warnings(maze):
    done = antroute(
        "plan", "maze.toml", "--max-steps", 2048, "--iterations", 2, "--json", "r.json",
        cwd=maze,
    )  # fmt: skip
    assert done.returncode == 1, done.stderr
    warning = (
        "parameter `max_steps`: 2048 moves are too few to reach the target: the shortest route "
        "that keeps out of radar areas is 9708 cells long, at least 6865 moves (ignoring the turn "
        "limit), so every ant's walk ended at the step limit or a dead end (leave max_steps empty "
        "for a limit that covers the route)"
    )
    assert f"  warning: {warning}" in done.stdout.splitlines()
    assert json.loads((maze / "r.json").read_text())["warnings"] == [warning]
