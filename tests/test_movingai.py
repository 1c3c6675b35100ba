"""`antroute movingai`: every problem of our own MovingAI maps and scenario files, against optimal
octile lengths computed here by a plain Dijkstra (cardinal 1, diagonal sqrt 2, no corner cutting,
y downward as in the files)."""

import heapq
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from antroute.io.movingai import run as run_benchmark

SQRT2 = math.sqrt(2.0)


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
    )


def octile_dijkstra(rows: list[str], start, goal) -> float | None:
    """The MovingAI optimum in the file's own coordinates: (x, y), y the row from the top."""
    h, w = len(rows), len(rows[0])

    def free(x, y):
        return 0 <= x < w and 0 <= y < h and rows[y][x] in ".GS"

    dist = {start: 0.0}
    heap = [(0.0, start)]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) == goal:
            return d
        if d > dist[(x, y)]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if (dx, dy) == (0, 0) or not free(x + dx, y + dy):
                    continue
                if dx and dy and not (free(x + dx, y) and free(x, y + dy)):
                    continue  # no corner cutting
                nd = d + (SQRT2 if dx and dy else 1.0)
                if nd < dist.get((x + dx, y + dy), math.inf):
                    dist[(x + dx, y + dy)] = nd
                    heapq.heappush(heap, (nd, (x + dx, y + dy)))
    return None


# a hand-drawn map: walls (@), trees (T), water (W), out of bounds (O), swamp-free ground (. G S)
HAND = [
    "..........",
    ".@@@@@@.T.",
    ".@....@.T.",
    ".@.WW.@...",
    ".@.WW.@@@.",
    ".@....G..O",
    "...@@.S..O",
]


def random_map(seed: int, w: int, h: int, density: float) -> list[str]:
    rng = np.random.default_rng(seed)
    letters = np.array(list("@TOW"))
    return [
        "".join(letters[rng.integers(4)] if rng.random() < density else "." for _ in range(w))
        for _ in range(h)
    ]


def write_benchmark(folder, name: str, rows: list[str], problems: int, seed: int, wrong=False):
    """The .map and a .scen of `problems` reachable pairs with their Dijkstra optimum."""
    h, w = len(rows), len(rows[0])
    (folder / f"{name}.map").write_text(
        f"type octile\nheight {h}\nwidth {w}\nmap\n" + "\n".join(rows) + "\n"
    )
    rng = np.random.default_rng(seed)
    free = [(x, y) for y in range(h) for x in range(w) if rows[y][x] in ".GS"]
    lines, expected = ["version 1"], []
    while len(expected) < problems:
        s, g = (free[k] for k in rng.choice(len(free), 2, replace=False))
        best = octile_dijkstra(rows, s, g)
        if best is None:
            continue
        shown = best + (1.0 if wrong and not expected else 0.0)
        fields = [len(expected) // 10, f"{name}.map", w, h, *s, *g, f"{shown:.8f}"]
        lines.append("\t".join(map(str, fields)))
        expected.append((s, g, best))
    (folder / f"{name}.scen").write_text("\n".join(lines) + "\n")
    return folder / f"{name}.map", folder / f"{name}.scen", expected


@pytest.mark.parametrize(
    ("name", "rows"),
    [
        ("hand", HAND),
        ("random1", random_map(1, 23, 17, 0.3)),
        ("random2", random_map(2, 31, 9, 0.2)),
    ],
)
def test_astar_reproduces_every_optimal_length(tmp_path, name, rows):
    m, s, expected = write_benchmark(tmp_path, name, rows, 12, seed=len(name))
    out = cli("movingai", m, s, "--json", tmp_path / "r.json")
    assert out.returncode == 0, out.stdout + out.stderr
    report = json.loads((tmp_path / "r.json").read_text())
    assert report["mismatches"] == 0 and report["map"] == str(m)
    assert len(report["problems"]) == len(expected)
    for p, (start, goal, best) in zip(report["problems"], expected, strict=True):
        assert (p["start"], p["goal"]) == ([*start], [*goal])
        assert abs(p["length"] - best) < 1e-4, (start, goal, p["length"], best)
        # the time is the machine's: only that each problem reports one as a number
        assert abs(p["optimal"] - best) < 1e-7 and math.isfinite(p["time_ms"])
    assert "12 problems, 0 mismatches (astar)" in out.stdout


def test_optimal_with_8_headings_and_no_turn_limit_reproduces_them_too(tmp_path):
    m, s, expected = write_benchmark(tmp_path, "r", random_map(5, 19, 14, 0.3), 10, seed=3)
    report = run_benchmark(str(m), str(s), "optimal")
    assert report["mismatches"] == 0
    for p, (_, _, best) in zip(report["problems"], expected, strict=True):
        assert abs(p["length"] - best) < 1e-4


def test_the_colony_reports_its_lengths_and_their_mismatches(tmp_path):
    m, s, expected = write_benchmark(tmp_path, "c", HAND, 4, seed=9)
    report = run_benchmark(str(m), str(s), "aco", ants=10, iterations=20)
    for p, (_, _, best) in zip(report["problems"], expected, strict=True):
        assert p["length"] is None or p["length"] >= best - 1e-9
    assert report["mismatches"] == sum(
        p["length"] is None or abs(p["length"] - p["optimal"]) > 1e-4 for p in report["problems"]
    )


def test_a_wrong_optimal_length_is_a_mismatch_with_exit_code_1(tmp_path):
    m, s, _ = write_benchmark(tmp_path, "w", HAND, 3, seed=4, wrong=True)
    out = cli("movingai", m, s)
    assert out.returncode == 1
    assert out.stdout.count("MISMATCH") == 1 and "3 problems, 1 mismatches" in out.stdout


def test_a_tiny_map_by_hand(tmp_path):
    # (1, 1) is blocked; from (0, 1) to (2, 1) every diagonal would touch its corner, so the
    # route goes north, east twice and south: 4
    (tmp_path / "t.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n")
    (tmp_path / "t.scen").write_text("version 1\n0\tt.map\t3\t2\t0\t1\t2\t1\t4\n")
    for planner in ("astar", "optimal"):
        report = run_benchmark(str(tmp_path / "t.map"), str(tmp_path / "t.scen"), planner)
        assert report["problems"][0]["length"] == pytest.approx(4.0, abs=1e-12)
        assert report["mismatches"] == 0


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "type octile\nheight 2\nwidth 3\nmap\n...\n.X.\n",
            "t.map:6: letter 'X' at x = 1 is neither blocked",
        ),
        (
            "type octile\nheight 3\nwidth 3\nmap\n...\n.@.\n",
            "t.map:7: a row of 3 letters expected, got 0",
        ),
        ("P1\n3 2\n", "t.map: not a MovingAI map"),
        ("type octile\nheight 5000\nwidth 3\nmap\n", "t.map: 3 x 5000 pixels; at most 4096 x 4096"),
    ],
)
def test_a_bad_map_is_one_line_naming_the_file_and_exit_2(tmp_path, text, message):
    (tmp_path / "t.map").write_text(text)
    (tmp_path / "t.scen").write_text("version 1\n0\tt.map\t3\t2\t0\t0\t2\t0\t2\n")
    out = cli("movingai", "t.map", "t.scen", cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr.count("\n") == 1 and message in out.stderr, out.stderr


def test_a_bad_scen_line_is_named(tmp_path):
    (tmp_path / "t.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n")
    (tmp_path / "t.scen").write_text("version 1\n0\tt.map\t3\t2\t1\t1\t2\t0\t2\n")
    out = cli("movingai", "t.map", "t.scen", cwd=tmp_path)
    assert out.returncode == 2
    assert out.stderr == "antroute: error: t.scen: problem 1: start (1, 1) is a blocked cell\n"
    (tmp_path / "t.scen").write_text("version 1\n0\tt.map\t3\t2\t1\n")
    out = cli("movingai", "t.map", "t.scen", cwd=tmp_path)
    assert "t.scen: line 2: a problem has 9 fields" in out.stderr and out.returncode == 2
