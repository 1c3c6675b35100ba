"""Time and peak memory of `antroute plan --trajectory` on the inputs of issue 14's trajectory rows:
a 128 x 128 map with 250 / 500 / 1000 small radars, and one convex no-fly zone of 1000 vertices.
The scenarios are generated here (seeded), written to a temporary directory and planned with
`/usr/bin/time -v`, once with `--trajectory` and once without (the plan alone).

    .venv/bin/python benches/trajectory_work.py [--planner aco] [--radars 250 500 1000]
        [--vertices 1000] [--keep DIR]
"""

from __future__ import annotations

import argparse
import math
import random
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HEADER = """name = "{name}"
start = [2, 2]
target = [125, 125]

[map]
cells = [128, 128]
cell_km = 3.0
origin = [0, 0]
"""


def radars_scenario(n: int, seed: int = 0) -> str:
    """`n` radars of radius 0.5 to 2 cells, uniformly placed, none covering start or target."""
    rng = random.Random(seed)
    out = [HEADER.format(name=f"radars-{n}")]
    placed = 0
    while placed < n:
        x, y = rng.uniform(1, 126), rng.uniform(1, 126)
        r = rng.uniform(0.5, 2.0)
        if min(math.dist((x, y), (2, 2)), math.dist((x, y), (125, 125))) <= r + 1:
            continue
        out.append(f"[[radar]]\ncenter = [{x:.6f}, {y:.6f}]\nradius = {r:.6f}\n")
        placed += 1
    return "\n".join(out)


def zone_scenario(vertices: int) -> str:
    """One convex no-fly zone: a regular polygon of `vertices` vertices, radius 40, mid-map."""
    angles = [2 * math.pi * k / vertices for k in range(vertices)]
    pts = [(64 + 40 * math.cos(a), 64 + 40 * math.sin(a)) for a in angles]
    poly = ", ".join(f"[{x:.9f}, {y:.9f}]" for x, y in pts)
    return HEADER.format(name=f"zone-{vertices}") + f"\n[[no_fly]]\npolygon = [{poly}]\n"


def measure(args: list[str]) -> tuple[float, float, int, str]:
    """(seconds, peak GB, exit code, last stdout/stderr line) of one run under /usr/bin/time -v."""
    p = subprocess.run(["/usr/bin/time", "-v", *args], capture_output=True, text=True)
    wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", p.stderr)
    h, m, s = wall.groups() if wall else (None, "0", "nan")
    seconds = int(h or 0) * 3600 + int(m) * 60 + float(s)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
    gb = int(rss.group(1)) / 1e6 if rss else float("nan")
    lines = [ln for ln in (p.stdout + p.stderr).splitlines() if ln and not ln.startswith("\t")]
    return seconds, gb, p.returncode, lines[-1] if lines else ""


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--planner", default="aco")
    ap.add_argument("--radars", type=int, nargs="*", default=[250, 500, 1000])
    ap.add_argument("--vertices", type=int, nargs="*", default=[1000])
    ap.add_argument("--keep", help="write the scenarios here instead of a temporary directory")
    a = ap.parse_args()
    antroute = str(Path(sys.executable).with_name("antroute"))
    with tempfile.TemporaryDirectory() as tmp:
        where = Path(a.keep or tmp)
        where.mkdir(parents=True, exist_ok=True)
        cases = [(f"{n} radars", radars_scenario(n)) for n in a.radars]
        cases += [(f"convex zone of {v} vertices", zone_scenario(v)) for v in a.vertices]
        print("| input | plan alone s | --trajectory s | peak GB | exit | last line |")
        print("|---|---|---|---|---|---|")
        for label, text in cases:
            path = where / (label.replace(" ", "-") + ".toml")
            path.write_text(text)
            base = [antroute, "plan", str(path), "--planner", a.planner, "--quiet"]
            alone = measure(base)
            t, gb, rc, last = measure([*base, "--trajectory"])
            print(f"| {label} | {alone[0]:.2f} | {t:.2f} | {gb:.2f} | {rc} | {last[:80]} |")


if __name__ == "__main__":
    main()
