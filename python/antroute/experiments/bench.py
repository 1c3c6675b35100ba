"""`antroute bench`: time per plan, ant steps per second, peak memory and threads for each planner
and map size, and how the colony's cost grows with map side, ants and iterations. Each
measurement runs in a fresh process, so that its peak memory is its own."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from typing import Any

_CHILD = r"""
import json, resource, sys, time
from antroute import api
from antroute.api import engine
# planners that promise a feasible route with their defaults, as the core's registry says
FEASIBLE = {name for name, _, _, guarantee in engine.CORE_PLANNER_INFO if guarantee == "feasible"}
cfg = json.loads(sys.argv[1])
if cfg["scenario"].startswith("generated:"):
    _, size, radars = cfg["scenario"].split(":")
    s = api.generate_scenario(int(size), (int(radars), int(radars)), seed=1)
else:
    s = api.load_scenario(cfg["scenario"])
best = None
for seed in range(cfg["repeat"]):
    r = api.plan(s, cfg["planner"], seed=seed, **cfg["params"])
    if not r.feasible and cfg["planner"] in FEASIBLE:
        raise SystemExit(f"infeasible route in a benchmark: {r}")
    if best is None or r.elapsed_ms < best.elapsed_ms:
        best = r
out = {"elapsed_ms": best.elapsed_ms, "steps": best.steps_total, "length": best.length_cells,
       "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}
print(json.dumps(out))
"""


def _measure(scenario: str, planner: str, params: dict, repeat: int) -> dict[str, Any]:
    cfg = {"scenario": scenario, "planner": planner, "params": params, "repeat": repeat}
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, json.dumps(cfg)], capture_output=True, text=True
    )
    if out.returncode != 0:
        raise RuntimeError(f"benchmark {cfg} failed: {out.stderr.strip()}")
    return json.loads(out.stdout)


def _threads(planner: str, side: int) -> int:
    if planner != "aco":
        return 1
    return (os.cpu_count() or 1) if side * side >= 128 * 128 else 1


def run(quick: bool = False) -> dict[str, Any]:
    """Measure; returns the rows of the two tables."""
    sizes = [(64, 4), (256, 40)] + ([] if quick else [(1024, 400)])
    repeat = 2 if quick else 5
    rows = []
    m = _measure("paper-four-threats", "aco", {"ants": 50, "iterations": 200}, repeat * 4)
    rows.append(("aco (paper budget)", "paper-four-threats 32 x 32", 1, m))
    for side, radars in sizes:
        scenario = f"generated:{side}:{radars}"
        for planner, params in [
            ("aco", {"ants": 100, "iterations": 100}),
            ("optimal", {}),
            ("astar", {}),
        ]:
            reps = 1 if side >= 1024 else repeat
            m = _measure(scenario, planner, params, reps)
            label = f"{side} x {side}, {radars} radars"
            rows.append((planner + (" 100 x 100" if planner == "aco" else ""), label,
                         _threads(planner, side), m))  # fmt: skip
    growth = []
    base_side = 128 if quick else 256
    for name, values, make in [
        ("ants", [25, 50, 100], lambda v: (f"generated:{base_side}:20", {"ants": v})),
        ("iterations", [50, 100, 200], lambda v: (f"generated:{base_side}:20", {"iterations": v})),
        ("map side", [64, 128, 256], lambda v: (f"generated:{v}:10", {})),
    ]:  # fmt: skip
        times = []
        for v in values:
            scenario, params = make(v)
            params = {"ants": 25, "iterations": 50, **params, "refine": False}
            times.append((v, _measure(scenario, "aco", params, repeat)))
        growth.append((name, times))
    return {"rows": rows, "growth": growth, "quick": quick}


def format_markdown(result: dict[str, Any]) -> str:
    lines = [
        "| planner | map | time per plan (ms) | ant steps/s (M) | peak RSS (MiB) | threads |",
        "|---|---|---|---|---|---|",
    ]
    for planner, label, threads, m in result["rows"]:
        rate = "-" if not m["steps"] else f"{m['steps'] / m['elapsed_ms'] / 1e3:.1f}"
        lines.append(
            f"| {planner} | {label} | {m['elapsed_ms']:.2f} | {rate} | {m['rss_mb']:.0f} "
            f"| {threads} |"
        )
    lines += [
        "",
        "Growth of the colony's cost (no local improvement, fastest of the repeats): time per "
        "plan, ant steps, and the ratio per doubling of the varied quantity.",
        "",
        "| varied | value | time (ms) | ant steps | time ratio per doubling | steps ratio |",
        "|---|---|---|---|---|---|",
    ]
    for name, times in result["growth"]:
        prev = None
        for v, m in times:
            ratio = "-" if prev is None else f"{m['elapsed_ms'] / prev['elapsed_ms']:.2f}"
            sratio = "-" if prev is None else f"{m['steps'] / prev['steps']:.2f}"
            lines.append(f"| {name} | {v} | {m['elapsed_ms']:.2f} | {m['steps']:,} | {ratio} | "
                         f"{sratio} |")  # fmt: skip
            prev = m
    fits = [(name, _fit(times)) for name, times in result["growth"] if name != "map side"]
    lines += [
        "",
        "Time per plan fitted as a fixed part plus a cost per ant step (least squares over the "
        "rows above): the fixed part is the plan's set-up and finish, the rest grows linearly "
        "with the steps, that is with ants x iterations x route length.",
        "",
    ]
    lines += [
        f"- {name}: {a:.2f} ms + {b:.2f} ms per million steps, largest residual {r:.2f} ms"
        for name, (a, b, r) in fits
    ]
    return "\n".join(lines) + "\n"


def _fit(times: list[tuple[int, dict[str, Any]]]) -> tuple[float, float, float]:
    """Least-squares time = a + b x steps (ms, ms per million steps) and the largest residual."""
    import numpy as np

    xs = np.array([m["steps"] / 1e6 for _, m in times])
    ys = np.array([m["elapsed_ms"] for _, m in times])
    if np.ptp(xs) == 0:
        # every row made the same steps: no slope to fit
        a, b = float(ys.mean()), 0.0
    else:
        b, a = (float(c) for c in np.polyfit(xs, ys, 1))
    residual = float(np.max(np.abs(ys - (a + b * xs))))
    return a, b, residual


def machine() -> str:
    """One line on the machine the figures come from."""
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(line.split(":", 1)[1].strip() for line in f if "model name" in line)
    except (OSError, StopIteration):
        pass
    system = f"{platform.system()} {platform.release()}"
    return f"{cpu}, {os.cpu_count()} cores, {system}, Python {platform.python_version()}"
