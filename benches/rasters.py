"""Obstacle rasters at scale (issue 19): load and plan times on random-block rasters, and the
colony's gap to the optimum on maze and rooms rasters.

``blocks N``: an N x N map with random rectangles blocking about 6 % of it (a million cells at
4096^2), written as a ``.npy`` and read through ``[[obstacles]]``; prints the load time (the
scenario file and the raster onto the grid), and for each planner the first plan's engine time
(which includes the world's set-up: the move marks from every blocked cell) and the peak RSS.
``maze N`` / ``rooms N``: a perfect maze of corridors one cell wide (`generate --raster maze`,
a depth-first carving of an N/2 x N/2 grid of rooms) or rooms joined by doors (`--raster
rooms`), corner to corner; prints optimal's length and the colony's over seeds, with colony
parameters given as ``--set key=value`` (repeatable).

Run: ``.venv/bin/python benches/rasters.py blocks 1024 astar optimal aco`` or
``.venv/bin/python benches/rasters.py maze 256 --seeds 3 --set max_steps=20000``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time

import numpy as np

import antroute


def blocks(n: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    cells = np.zeros((n, n), bool)
    while cells.sum() < 0.06 * n * n:
        w, h = rng.integers(2, max(3, n // 64), 2)
        x, y = rng.integers(0, n - w), rng.integers(0, n - h)
        cells[y : y + h, x : x + w] = True
    cells[0, 0] = cells[n - 1, n - 1] = False
    return cells


def generated(kind: str):
    """The map `antroute generate --raster KIND` makes (row 0 south)."""
    from antroute.api.obstacles import cells_of

    def make(n: int, seed: int = 1) -> np.ndarray:
        made = antroute.api.generate_scenario(n, seed=seed, raster=kind)
        return cells_of(json.loads(made.to_json()))

    return make


def scenario(cells: np.ndarray, folder: str) -> str:
    n = cells.shape[0]
    goal = n - 1 if not cells[n - 1, n - 1] else n - 2
    np.save(os.path.join(folder, "r.npy"), cells)
    path = os.path.join(folder, "s.toml")
    with open(path, "w") as f:
        f.write(
            f"start = [0, 0]\ntarget = [{goal}, {goal}]\n[map]\ncells = [{n}, {n}]\n"
            "cell_km = 3.0\norigin = [0, 0]\n[uav]\nheadings = 8\nturn_limit_deg = 180\n"
            '[[obstacles]]\nraster = "r.npy"\n'
        )
    return path


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("kind", choices=["blocks", "maze", "rooms"])
    p.add_argument("size", type=int)
    p.add_argument("planners", nargs="*", default=["astar", "optimal"])
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        cells = (blocks if args.kind == "blocks" else generated(args.kind))(args.size)
        started = time.perf_counter()
        s = antroute.load_scenario(scenario(cells, folder))
        load_ms = (time.perf_counter() - started) * 1e3
        print(
            f"{args.kind} {args.size}^2: {int(cells.sum()):,} blocked cells, load {load_ms:.0f} ms"
        )
        if args.kind == "blocks":
            for planner in args.planners:
                r = antroute.plan(s, planner, seed=1)
                print(f"  {planner}: {r.length_cells:.2f} cells, {r.elapsed_ms:.0f} ms")
        else:
            best = antroute.plan(s, "optimal").length_cells
            print(f"  optimal: {best:.2f} cells")
            params = {k: json.loads(v) if v[:1] in "0123456789-[{tf" else v
                      for k, v in (kv.split("=", 1) for kv in args.set)}  # fmt: skip
            for seed in range(args.seeds):
                r = antroute.plan(s, "aco", seed=seed, **params)
                gap = (
                    "no route" if r.length_cells is None else f"gap {r.length_cells / best - 1:.2%}"
                )
                print(f"  aco seed {seed}: {gap}, {r.elapsed_ms:.0f} ms, {r.termination}")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"  peak RSS {rss:.0f} MiB")


if __name__ == "__main__":
    main()
