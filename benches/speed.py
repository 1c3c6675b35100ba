"""Issue 33's figures A/B: two (or more) trees of antroute measured in one run, taking turns.

Each tree is a checkout whose ``python/`` holds a built extension (``maturin develop`` there,
or the release build of ``crates/antroute-py`` copied into ``python/antroute``); every plan runs
in a fresh process with ``PYTHONPATH=TREE/python``, so a cold plan is what
``antroute plan --json`` reports to a user (``elapsed_ms``, ``steps_total``):

- ``cold``: the issue's table, a cold plan on one thread of the 2D paper map and the 3D presets
  (48 x 48) and generated terrain (48 x 48 and the 64 x 64 x 32 paper budget);
- ``radars``: 10,000 radars on 1024 x 1024 (`aco` and `optimal`);
- ``threads``: 128 x 128 and 256 x 256 maps planned on the default thread count and on one
  thread, quiet, with a CPU-bound process started before the planning process (so that the
  process's calibration sees it), and with one started after its first plan (load that comes
  after the calibration).

Every plan's route is digested (SHA-256 of its waypoints), and the table says whether the trees
agree. Usage (the base first)::

    python benches/speed.py --tree base=BASE_TREE --tree new=. [--rounds 5]
        [--only cold,radars,threads] [--out speed.jsonl]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

COLD = [
    ("paper-four-threats", None),
    ("terrain-ridge", None),
    ("terrain-valley-radar", None),
    ("terrain-jacksboro", None),
    ("generated terrain 48, seed 3", ["--terrain", "--size", "48", "--seed", "3"]),
    ("generated terrain 64, seed 3", ["--terrain", "--size", "64", "--seed", "3"]),
]
RADARS = ["--size", "1024", "--threats", "10000", "--seed", "1"]
THREAD_MAPS = {
    "128 x 128": ["--size", "128", "--threats", "20", "--seed", "1"],
    "256 x 256": ["--size", "256", "--threats", "40", "--seed", "1"],
}
BUSY = ["sh", "-c", "while :; do :; done"]

# Times a tree's plans in one process: one plan first (the engine calibrates its threads then),
# "ready" on stdout, then on "go" `n` plans on the default thread count and on one thread, taking
# turns; prints one JSON line of their times (ms) and route digests.
THREADS_WORKER = r"""
import hashlib, json, sys, time
import antroute
sc = antroute.load_scenario(sys.argv[1])
n = int(sys.argv[2])
def one(threads):
    t = time.perf_counter()
    r = antroute.plan(sc, threads=threads, seed=1)
    ms = (time.perf_counter() - t) * 1e3
    return ms, hashlib.sha256(json.dumps(r.waypoints).encode()).hexdigest()[:16], r.threads
one(0)
print("ready", flush=True)
sys.stdin.readline()
out = {"default": [], "one": [], "digests": set(), "threads_used": set()}
for _ in range(n):
    for key, threads in (("default", 0), ("one", 1)):
        ms, digest, used = one(threads)
        out[key].append(ms)
        out["digests"].add(digest)
        out["threads_used"].add(used)
out["digests"] = sorted(out["digests"])
out["threads_used"] = sorted(out["threads_used"])
print(json.dumps(out), flush=True)
"""


def env_for(tree: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(tree / "python"), "PYTHONHASHSEED": "0"}


def antroute(tree: Path, *args: str) -> None:
    cmd = [sys.executable, "-m", "antroute", *args]
    subprocess.run(cmd, env=env_for(tree), check=True, capture_output=True)


def plan_json(tree: Path, scenario: str, *args: str) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "r.json"
        antroute(tree, "plan", scenario, "--json", str(out), "--quiet", *args)
        return json.loads(out.read_text())


def digest(result: dict) -> str:
    return hashlib.sha256(json.dumps(result["waypoints"]).encode()).hexdigest()[:16]


def generated(tree: Path, workdir: Path, name: str, args: list[str]) -> str:
    path = workdir / (name.replace(" ", "_").replace(",", "") + ".toml")
    if not path.exists():
        antroute(tree, "generate", *args, "--out", str(path), "--quiet")
    return str(path)


def summary(times: list[float]) -> str:
    return f"{min(times):.1f} / {statistics.median(times):.1f}"


def cold(trees: dict[str, Path], rounds: int, workdir: Path, log) -> None:
    first = next(iter(trees.values()))
    print("\n### Cold plans, one thread (`antroute plan --threads 1 --json`), min / median ms\n")
    names = list(trees)
    print("| plan | " + " | ".join(f"{n} ms | {n} M steps/s" for n in names) + " | routes |")
    print("|---|" + "---|---|" * len(names) + "---|")
    for name, gen in COLD:
        scenario = generated(first, workdir, name, gen) if gen else name
        times = {n: [] for n in names}
        steps, digests = {}, {n: set() for n in names}
        for _ in range(rounds):
            for n, tree in trees.items():
                r = plan_json(tree, scenario, "--threads", "1")
                times[n].append(r["elapsed_ms"])
                steps[n] = r["steps_total"]
                digests[n].add(digest(r))
        for n in names:
            log(
                {
                    "part": "cold",
                    "plan": name,
                    "tree": n,
                    "ms": times[n],
                    "steps": steps[n],
                    "digests": sorted(digests[n]),
                }
            )
        same = "same" if len({frozenset(d) for d in digests.values()}) == 1 else "DIFFER"
        cells = [
            f"{summary(times[n])} | {steps[n] / statistics.median(times[n]) / 1e3:.1f}"
            for n in names
        ]
        print(f"| {name} | " + " | ".join(cells) + f" | {same} |", flush=True)


def radars(trees: dict[str, Path], rounds: int, workdir: Path, log) -> None:
    first = next(iter(trees.values()))
    scenario = generated(first, workdir, "radars 1024 10000", RADARS)
    print("\n### 10,000 radars on 1024 x 1024 (engine ms; wall s of the whole command)\n")
    print("| planner | tree | engine ms | wall s | status | length km | route |")
    print("|---|---|---|---|---|---|---|")
    for planner in ("aco", "optimal"):
        for _ in range(rounds):
            for n, tree in trees.items():
                t = time.perf_counter()
                r = plan_json(tree, scenario, "--planner", planner)
                wall = time.perf_counter() - t
                log(
                    {
                        "part": "radars",
                        "planner": planner,
                        "tree": n,
                        "ms": r["elapsed_ms"],
                        "wall_s": wall,
                        "status": r["status"],
                        "digest": digest(r),
                    }
                )
                length = r.get("length_km")
                print(
                    f"| {planner} | {n} | {r['elapsed_ms']:.0f} | {wall:.1f} | {r['status']} | "
                    f"{length if length is None else round(length, 3)} | {digest(r)} |",
                    flush=True,
                )


def thread_run(tree: Path, scenario: str, plans: int, busy: str) -> dict:
    hog = subprocess.Popen(BUSY) if busy == "before" else None
    try:
        time.sleep(0.2 if hog else 0)
        worker = subprocess.Popen(
            [sys.executable, "-c", THREADS_WORKER, scenario, str(plans)],
            env=env_for(tree),
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )
        assert worker.stdout.readline().strip() == "ready"
        if busy == "during":
            hog = subprocess.Popen(BUSY)
            time.sleep(0.2)
        out, _ = worker.communicate("go\n", timeout=600)
        return json.loads(out)
    finally:
        if hog:
            hog.kill()
            hog.wait()


def threads(trees: dict[str, Path], rounds: int, workdir: Path, log) -> None:
    first = next(iter(trees.values()))
    print(
        "\n### Default threads against one thread (warm plans, ms: min / median; "
        "ratio of medians)\n"
    )
    print("| map | load | tree | default | one thread | default / one | threads used | routes |")
    print("|---|---|---|---|---|---|---|---|")
    for name, gen in THREAD_MAPS.items():
        scenario = generated(first, workdir, "threads " + name.replace(" x ", "x"), gen)
        for busy in ("quiet", "before", "during"):
            runs = {n: {"default": [], "one": [], "digests": set(), "used": set()} for n in trees}
            for _ in range(rounds):
                for n, tree in trees.items():
                    r = thread_run(tree, scenario, 5, busy)
                    runs[n]["default"] += r["default"]
                    runs[n]["one"] += r["one"]
                    runs[n]["digests"] |= set(r["digests"])
                    runs[n]["used"] |= set(r["threads_used"])
            for n, r in runs.items():
                ratio = statistics.median(r["default"]) / statistics.median(r["one"])
                log(
                    {
                        "part": "threads",
                        "map": name,
                        "load": busy,
                        "tree": n,
                        "default": r["default"],
                        "one": r["one"],
                        "digests": sorted(r["digests"]),
                    }
                )
                same = "same" if len(r["digests"]) == 1 else "DIFFER"
                print(
                    f"| {name} | {busy} | {n} | {summary(r['default'])} | {summary(r['one'])} "
                    f"| {ratio:.2f} | {sorted(r['used'])} | {same} |",
                    flush=True,
                )


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument(
        "--tree",
        action="append",
        required=True,
        metavar="NAME=PATH",
        help="a tree to measure (repeat; the first also generates the scenarios)",
    )
    p.add_argument("--rounds", type=int, default=5, help="rounds of turns (default 5)")
    p.add_argument("--only", default="cold,radars,threads", help="parts, comma-separated")
    p.add_argument("--out", help="append one JSON line per measurement here")
    args = p.parse_args()
    trees = {}
    for spec in args.tree:
        name, _, path = spec.partition("=")
        trees[name] = Path(path).resolve()
    sink = open(args.out, "a") if args.out else None  # noqa: SIM115

    def log(record: dict) -> None:
        if sink:
            sink.write(json.dumps(record) + "\n")
            sink.flush()

    parts = {"cold": cold, "radars": radars, "threads": threads}
    with tempfile.TemporaryDirectory() as tmp:
        for part in args.only.split(","):
            parts[part](trees, args.rounds if part != "radars" else 1, Path(tmp), log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
