"""The large inputs of issue 14's "work bounded before it starts" table, generated rather than
committed, and the measurement of each row: wall time, peak memory (``/usr/bin/time -v``), exit
code and the last line of the output, in a fresh process per row.

    .venv/bin/python benches/bounded_work.py [--rows NAME ...] [--timeout 150] [--out FILE]

``tests/test_bounded_work.py`` plans the same inputs (importing the generators below) and asserts
what each row now does: refused with its message, or bounded.
"""

from __future__ import annotations

import argparse
import math
import os
import random
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def _header(name: str, side: int, start: tuple[int, int], target: tuple[int, int]) -> list[str]:
    return [
        f'name = "{name}"',
        f"start = [{start[0]}, {start[1]}]",
        f"target = [{target[0]}, {target[1]}]",
        "[map]",
        f"cells = [{side}, {side}]",
        "cell_km = 3.0",
        "origin = [0, 0]",
    ]


def wall_map(side: int = 4096) -> str:
    """A square map with a no-fly wall across the middle, open at the top."""
    lines = _header("wall", side, (2, 2), (side - 3, 2))
    x, top = side // 2, side - side // 8
    lines += ["[[no_fly]]", f"polygon = [[{x}, -1], [{x + 2}, -1], [{x + 2}, {top}], [{x}, {top}]]"]
    return "\n".join(lines) + "\n"


def small_map(side: int = 32) -> str:
    """An empty map: the per-iteration table of a long run is all it produces."""
    return "\n".join(_header("small", side, (1, 1), (side - 2, side - 2))) + "\n"


def many_radars(side: int, count: int, radius: float, seed: int = 1) -> str:
    """`count` radars of `radius` cells scattered over the map, none on the start or target."""
    rng = random.Random(seed)
    start, target = (0, 0), (side - 1, side - 1)
    lines = _header(f"radars-{side}-{count}", side, start, target)
    placed = 0
    while placed < count:
        x, y = rng.uniform(0, side - 1), rng.uniform(0, side - 1)
        if min(math.dist((x, y), start), math.dist((x, y), target)) <= radius + 1:
            continue
        lines += ["[[radar]]", f"center = [{x:.3f}, {y:.3f}]", f"radius = {radius}"]
        placed += 1
    return "\n".join(lines) + "\n"


def big_zone(side: int = 1024, vertices: int = 2000) -> str:
    """One convex zone of `vertices` vertices (a circle's polygon) in the middle of the map."""
    lines = _header("zone", side, (0, 0), (side - 1, side - 1))
    c, r = side / 2, side / 4
    points = ", ".join(
        f"[{c + r * math.cos(2 * math.pi * k / vertices):.4f}, "
        f"{c + r * math.sin(2 * math.pi * k / vertices):.4f}]"
        for k in range(vertices)
    )
    lines += ["[[no_fly]]", f"polygon = [{points}]"]
    return "\n".join(lines) + "\n"


def open_map(side: int = 64) -> str:
    """An open map with one radar, for the continuous planners."""
    lines = _header("open", side, (1, 1), (side - 2, side - 2))
    lines += ["[[radar]]", f"center = [{side / 2}, {side / 2}]", f"radius = {side / 8}"]
    return "\n".join(lines) + "\n"


#: row name -> (the input's generator, the `antroute plan` arguments after the file, or a Python
#: call for the rows the CLI has no options for)
ROWS: dict[str, tuple] = {
    "certify-4096-wall": (
        wall_map,
        ["--certify", "--pheromone", "cell", "--ants", "1", "--iterations", "1"],
    ),
    "iterations-1e6-json": (
        small_map,
        ["--iterations", "1000000", "--ants", "1", "--json", os.devnull],
    ),
    "hybrid-720-bins": (
        lambda: open_map(64),
        "hybrid-astar",
        {"heading_bins": 720, "position_bin_cells": 0.05, "max_expansions": 100_000_000},
    ),
    "radars-4096-100000-r1000": (
        lambda: many_radars(4096, 100_000, 1000.0),
        [],
    ),
    "radars-1024-10000-time-limit": (
        lambda: many_radars(1024, 10_000, 2.5),
        ["--time-limit", "1"],
    ),
    "zone-2000-astar": (big_zone, ["--planner", "astar"]),
    "rrt-star-1e4": (lambda: open_map(64), "rrt-star", {"iterations": 10_000}),
    "rrt-star-1e5": (lambda: open_map(64), "rrt-star", {"iterations": 100_000}),
}

_PY_CALL = (
    "import json, sys, antroute\n"
    "s = antroute.load_scenario(sys.argv[1])\n"
    "try:\n"
    "    r = antroute.plan(s, sys.argv[2], seed=0, **json.loads(sys.argv[3]))\n"
    "    print(r.status, r.feasible, round(r.elapsed_ms))\n"
    "except antroute.LimitError as e:\n"
    "    print('LimitError:', e)\n"
    "    sys.exit(2)\n"
)


def command(name: str, path: str) -> list[str]:
    """The command that runs row `name` on the input file `path`."""
    spec = ROWS[name]
    if isinstance(spec[1], list):
        return [str(Path(sys.executable).with_name("antroute")), "plan", path, *spec[1]]
    import json

    return [sys.executable, "-c", _PY_CALL, path, spec[1], json.dumps(spec[2])]


def measure(name: str, directory: str, timeout: float) -> dict:
    """Writes row `name`'s input and runs it under `/usr/bin/time -v`, killed after `timeout` s."""
    path = os.path.join(directory, f"{name}.toml")
    Path(path).write_text(ROWS[name][0]())
    started = time.monotonic()
    try:
        out = subprocess.run(
            ["/usr/bin/time", "-v", *command(name, path)],
            capture_output=True,
            text=True,
            timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        return {"row": name, "exit": "killed", "seconds": timeout, "peak_mib": None, "said": ""}
    seconds = time.monotonic() - started
    peak = re.search(r"Maximum resident set size \(kbytes\): (\d+)", out.stderr)
    # what the program said, without /usr/bin/time's report (from "Command being timed" on)
    own = out.stdout + out.stderr.split("\tCommand being timed")[0]
    said = [line for line in own.splitlines() if line.strip() and not line.startswith("Command ")]
    return {
        "row": name,
        "exit": out.returncode,
        "seconds": round(seconds, 2),
        "peak_mib": round(int(peak.group(1)) / 1024) if peak else None,
        "said": said[-1][:160] if said else "",
    }


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--rows", nargs="+", choices=list(ROWS), default=list(ROWS))
    p.add_argument("--timeout", type=float, default=150.0)
    p.add_argument("--out", help="also write the Markdown table here")
    args = p.parse_args()
    lines = ["| input | exit | time (s) | peak RSS (MiB) | output |", "|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as directory:
        for name in args.rows:
            m = measure(name, directory, args.timeout)
            said = m["said"].replace("|", "\\|")
            line = f"| {name} | {m['exit']} | {m['seconds']} | {m['peak_mib']} | {said} |"
            print(line, flush=True)
            lines.append(line)
    if args.out:
        Path(args.out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
