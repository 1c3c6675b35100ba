"""`antroute generate --raster` (issue 19): random obstacle maps (rooms, a perfect maze, random
blocks) written as a scenario and its MovingAI raster, seeded, with a route from start to target."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

import antroute
from antroute import api
from antroute.api.obstacles import cells_of, read_movingai_map


def cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def generated(tmp_path, kind, size, seed, name="m"):
    done = cli(
        "generate", "--raster", kind, "--size", size, "--seed", seed, "--out", f"{name}.toml",
        cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    return tmp_path / f"{name}.toml", tmp_path / f"{name}.map"


@pytest.mark.parametrize("kind", ["rooms", "maze", "blocks"])
def test_each_kind_is_written_with_its_raster_and_plans_from_the_cli(tmp_path, kind):
    toml, raster = generated(tmp_path, kind, 64, 2)
    assert f'raster = "{raster.name}"' in toml.read_text()
    blocked = read_movingai_map(str(raster))[::-1]  # north row first in the file
    definition = json.loads(antroute.load_scenario(toml).to_json())
    assert (cells_of(definition) == blocked).all()
    assert 0.05 < blocked.mean() < 0.8
    sx, sy = definition["start"]
    tx, ty = definition["target"]
    assert not blocked[sy, sx] and not blocked[ty, tx]
    assert sx + sy <= 4 and tx + ty >= 2 * 63 - 4, "start and target near opposite corners"
    plan = cli("plan", toml.name, "--planner", "astar", "--json", "r.json", cwd=tmp_path)
    assert plan.returncode == 0, plan.stderr
    assert json.loads((tmp_path / "r.json").read_text())["feasible"]


def test_the_same_seed_writes_the_same_map_and_another_seed_another(tmp_path):
    a = generated(tmp_path, "rooms", 48, 5, "a")
    b = generated(tmp_path, "rooms", 48, 5, "b")
    c = generated(tmp_path, "rooms", 48, 6, "c")
    assert a[1].read_bytes() == b[1].read_bytes()
    assert a[1].read_bytes() != c[1].read_bytes()
    same = api.generate_scenario(48, seed=5, raster="rooms", raster_file="a.map")
    assert same.to_toml() == a[0].read_text()


def test_a_maze_is_perfect_one_route_between_any_two_free_cells(tmp_path):
    _, raster = generated(tmp_path, "maze", 65, 3)
    free = ~read_movingai_map(str(raster))
    nodes = int(free.sum())
    edges = int((free[:, 1:] & free[:, :-1]).sum() + (free[1:, :] & free[:-1, :]).sum())
    assert edges == nodes - 1, "no loop"
    # and connected: a flood from one free cell reaches them all
    seen = np.zeros_like(free)
    stack = [tuple(np.argwhere(free)[0])]
    seen[stack[0]] = True
    while stack:
        r, c = stack.pop()
        for rr, cc in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if 0 <= rr < 65 and 0 <= cc < 65 and free[rr, cc] and not seen[rr, cc]:
                seen[rr, cc] = True
                stack.append((rr, cc))
    assert (seen == free).all()
    # the route through it is the one corridor: astar and optimal agree exactly
    s = antroute.load_scenario(tmp_path / "m.toml")
    assert antroute.plan(s, "astar").length_cells == pytest.approx(
        antroute.plan(s, "optimal").length_cells, abs=1e-9
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["--raster", "caves", "--out", "x.toml"],
            "--raster: must be one of rooms, maze, blocks, got 'caves'",
        ),
        (["--raster", "maze"], "--raster: needs --out PATH (the raster is written beside it)"),
        (
            ["--raster", "maze", "--threats", "3", "--out", "x.toml"],
            "--raster: a raster map has no radars; drop --threats",
        ),
        (
            ["--raster", "maze", "--terrain", "--out", "x.toml"],
            "--raster: a raster map has no terrain; drop --terrain",
        ),
        (
            ["--raster", "maze", "--size", "5000", "--out", "x.toml"],
            "--size: must be a whole number from 8 to 4,096, got 5000",
        ),
    ],
)
def test_bad_raster_options_exit_2_in_one_line(tmp_path, args, message):
    done = cli("generate", *args, cwd=tmp_path)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [f"antroute: error: {message}"]
    assert not (tmp_path / "x.toml").exists() and not (tmp_path / "x.map").exists()


@pytest.mark.parametrize("kind", ["rooms", "maze", "blocks"])
def test_generated_map_has_a_movingai_scen_whose_lengths_a_plain_dijkstra_confirms(tmp_path, kind):
    from test_movingai import octile_dijkstra

    from antroute.io.movingai import read_scen

    _, raster = generated(tmp_path, kind, 32, 3)
    scen = tmp_path / "m.map.scen"
    problems = read_scen(str(scen))
    assert scen.read_text().startswith("version 1\n")
    assert len(problems) == 40
    rows = raster.read_text().splitlines()[4:]
    buckets = [p.bucket for p in problems]
    assert buckets == sorted(buckets)
    for p in problems:
        assert (p.map, p.width, p.height) == ("m.map", 32, 32)
        assert p.optimal == pytest.approx(octile_dijkstra(rows, p.start, p.goal), abs=1e-6)
        assert p.bucket == int(p.optimal // 4)
    done = cli("movingai", raster.name, scen.name, cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr


def test_generated_scen_is_the_same_for_the_same_seed(tmp_path):
    first = tmp_path / "a"
    second = tmp_path / "b"
    first.mkdir(), second.mkdir()
    generated(first, "maze", 24, 5)
    generated(second, "maze", 24, 5)
    assert (first / "m.map.scen").read_bytes() == (second / "m.map.scen").read_bytes()
