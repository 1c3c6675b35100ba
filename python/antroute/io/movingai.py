"""The MovingAI grid benchmarks (Sturtevant, "Benchmarks for Grid-Based Pathfinding", 2012): run
every problem of a `.scen` file on its `.map` and compare our length with the file's optimal one.

A `.map` is read by :func:`antroute.api.obstacles.read_movingai_map`; a `.scen` file is an optional
`version 1` line, then one problem a line: bucket, map, map width, map height, start x, start y,
goal x, goal y, optimal length. MovingAI's y runs downward (row 0 is the file's first row); the
planning grid's runs upward, so a problem's (x, y) is cell (x, height - 1 - y). The benchmark's
convention (cardinal cost 1, diagonal sqrt 2, no corner cutting) is the engine's 8-connected grid
with the blocked cells as closed unit squares: `astar`, and `optimal` with 8 headings and a turn
limit of 180 degrees, reproduce the optimal lengths.
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from antroute.api import Scenario, inputs
from antroute.api.obstacles import read_movingai_map
from antroute.errors import ParameterError, ScenarioError

#: Largest difference between our length and the file's optimal one that still matches.
TOLERANCE = 1e-4
#: The most problems a `.scen` file may hold (MovingAI's own files hold a few thousand each).
MAX_PROBLEMS = 100_000
#: The planners the benchmark runs.
PLANNERS = ("astar", "optimal", "aco")


@dataclass
class Problem:
    """One line of a `.scen` file, in the file's own coordinates (y downward)."""

    bucket: int
    map: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal: float


def _error(path: str, message: str) -> Exception:
    err = ScenarioError(f"{path}: {message}")
    err.path = path
    return err


def read_scen(path: str) -> list[Problem]:
    """The problems of a MovingAI `.scen` file; a malformed line is refused naming the file and
    the line."""
    try:
        text = inputs.read_text(path, "a MovingAI scenario file")
    except inputs.FileRefused as e:
        raise _error(path, f"{e.reason}; {e.allowed}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise _error(
            path, f"cannot read the scenario file ({getattr(e, 'strerror', e) or e})"
        ) from None
    lines = text.count("\n") + (not text.endswith("\n"))
    if lines > MAX_PROBLEMS + 1:  # the version line
        raise _error(
            path,
            f"{lines:,} lines; a scenario file holds at most {MAX_PROBLEMS:,} problems (split it)",
        )
    problems = []
    for n, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or (n == 1 and line.split()[0] == "version"):
            continue
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) != 9:
            raise _error(
                path,
                f"line {n}: a problem has 9 fields (bucket, map, width, height, start x, y, goal "
                f"x, y, optimal length), got {len(parts)}",
            )
        try:
            b, w, h, sx, sy, gx, gy = (int(parts[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            optimal = float(parts[8])
        except ValueError:
            raise _error(path, f"line {n}: the fields but the map's name must be numbers") from None
        if not math.isfinite(optimal) or optimal < 0:
            raise _error(path, f"line {n}: the optimal length must be at least 0, got {parts[8]}")
        problems.append(Problem(b, parts[1], w, h, (sx, sy), (gx, gy), optimal))
    if not problems:
        raise _error(path, "holds no problem")
    return problems


def _base_scenario(map_path: str, blocked: np.ndarray, planner: str) -> dict[str, Any]:
    """The JSON definition of a scenario on the map's grid (cell (0, 0) the file's south-west
    pixel), the map's cells attached, start and target left to fill in."""
    rows, cols = blocked.shape
    text = (
        f'name = "movingai"\nstart = [0, 0]\ntarget = [1, 0]\n[map]\ncells = [{cols}, {rows}]\n'
        f"cell_km = 3.0\norigin = [0, 0]\n[uav]\nheadings = 8\nturn_limit_deg = 180\n"
        f"[[obstacles]]\nraster = {json.dumps(map_path)}\n"
    )
    definition = Scenario.from_toml(text, map_path).to_dict()
    # the placeholder start and target may be blocked: attach the cells through the JSON
    south_first = blocked[::-1]
    bits = np.packbits(south_first.ravel(), bitorder="little").tobytes()
    import base64

    definition["obstacles"][0]["cells"] = {
        "cols": cols,
        "rows": rows,
        "bits": base64.b64encode(bits).decode("ascii"),
    }
    return definition


def run(
    map_path: str,
    scen_path: str,
    planner: str = "astar",
    *,
    seed: int = 0,
    **parameters: Any,
) -> dict[str, Any]:
    """Every problem of `scen_path` on `map_path`, planned with `planner`.

    Returns
    -------
    dict
        ``{"map": ..., "planner": ..., "problems": [{"start": [x, y], "goal": [x, y],
        "optimal": L, "length": l, "time_ms": t}, ...], "mismatches": n}``: start and goal in
        the file's own coordinates, ``length`` None where no route was found, a mismatch a
        problem whose length differs from the optimal one by more than :data:`TOLERANCE`
        (or that has no route).

    Examples
    --------
    >>> import os, tempfile
    >>> d = tempfile.mkdtemp()
    >>> m, sc = os.path.join(d, "m.map"), os.path.join(d, "m.scen")
    >>> _ = open(m, "w").write("type octile\\nheight 2\\nwidth 3\\nmap\\n...\\n..@\\n")
    >>> _ = open(sc, "w").write("version 1\\n0\\tm.map\\t3\\t2\\t0\\t0\\t1\\t1\\t1.41421356\\n")
    >>> r = run(m, sc)
    >>> round(r["problems"][0]["length"], 6), r["mismatches"]
    (1.414214, 0)
    """
    if planner not in PLANNERS:
        raise ParameterError(
            f"parameter `planner`: must be one of {', '.join(PLANNERS)}, got {planner!r}"
        )
    from antroute.api import plan

    blocked = read_movingai_map(map_path)
    rows, cols = blocked.shape
    problems = read_scen(scen_path)
    base = _base_scenario(map_path, blocked, planner)
    out = []
    mismatches = 0
    for n, p in enumerate(problems, start=1):
        if (p.width, p.height) != (cols, rows):
            raise _error(
                scen_path,
                f"problem {n}: for a {p.width} x {p.height} map; {map_path} is {cols} x {rows}",
            )
        for what, (x, y) in (("start", p.start), ("goal", p.goal)):
            if not (0 <= x < cols and 0 <= y < rows):
                raise _error(scen_path, f"problem {n}: {what} ({x}, {y}) is off the map")
            if blocked[y, x]:
                raise _error(scen_path, f"problem {n}: {what} ({x}, {y}) is a blocked cell")
        started = time.perf_counter()
        if p.start == p.goal:
            length: float | None = 0.0
        else:
            definition = dict(base)
            definition["start"] = [p.start[0], rows - 1 - p.start[1]]
            definition["target"] = [p.goal[0], rows - 1 - p.goal[1]]
            scenario = Scenario.from_json(json.dumps(definition), map_path)
            result = plan(scenario, planner, seed=seed, **parameters)
            length = result.length_cells if result.waypoints else None
        elapsed = (time.perf_counter() - started) * 1e3
        if length is None or abs(length - p.optimal) > TOLERANCE:
            mismatches += 1
        out.append(
            {
                "start": list(p.start),
                "goal": list(p.goal),
                "optimal": p.optimal,
                "length": length,
                "time_ms": elapsed,
            }
        )
    return {
        "map": os.fspath(map_path),
        "planner": planner,
        "problems": out,
        "mismatches": mismatches,
    }


#: Problems `scen_text` writes for a map, and MovingAI's bucket width (optimal length / 4).
SCEN_PROBLEMS = 40
BUCKET_WIDTH = 4.0


def scen_text(
    map_name: str, blocked: np.ndarray, *, seed: int = 0, count: int = SCEN_PROBLEMS
) -> str:
    """A MovingAI `.scen` file for the map ``blocked`` (rows x columns, row 0 the file's first,
    True blocked) named ``map_name``: ``count`` problems between free cells drawn with ``seed``,
    each with its optimal octile length (`astar`, which reproduces MovingAI's convention), in
    buckets of optimal length / 4 in increasing order, as MovingAI's own files are.

    Examples
    --------
    >>> grid = np.array([[False, False, False], [False, False, True]])
    >>> lines = scen_text("m.map", grid, count=2).splitlines()
    >>> lines[0], len(lines), lines[1].split()[1:4]
    ('version 1', 3, ['m.map', '3', '2'])
    """
    from antroute.api import plan

    rows, cols = blocked.shape
    free = np.argwhere(~blocked)  # (y, x) in the file's coordinates
    if len(free) < 2:
        raise _error(map_name, "has fewer than two free cells: no problem to write")
    base = _base_scenario(map_name, blocked, "astar")
    rng = np.random.default_rng(seed)
    problems = []
    # a bounded number of draws: pairs that are not connected are drawn again, at most 8 times
    for _ in range(8 * count):
        if len(problems) == count:
            break
        (sy, sx), (gy, gx) = free[rng.choice(len(free), size=2, replace=False)]
        definition = {**base, "start": [int(sx), rows - 1 - int(sy)],
                      "target": [int(gx), rows - 1 - int(gy)]}  # fmt: skip
        result = plan(Scenario.from_json(json.dumps(definition), map_name), "astar")
        if result.waypoints:
            length = result.length_cells
            problems.append((int(length // BUCKET_WIDTH), sx, sy, gx, gy, length))
    problems.sort(key=lambda p: (p[0], p[5]))
    lines = ["version 1"] + [
        f"{b}\t{map_name}\t{cols}\t{rows}\t{sx}\t{sy}\t{gx}\t{gy}\t{length:.8f}"
        for b, sx, sy, gx, gy, length in problems
    ]
    return "\n".join(lines) + "\n"
