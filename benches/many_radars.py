"""Issue 33's "many radars": ``antroute generate --size 1024 --threats 10000 --seed 1`` planned with
``--planner aco`` and ``--planner optimal``, each plan in a fresh process of the CLI, the trees
given on the command line taking turns (base, new, base, new, ...), so that a busy machine weighs
on both alike. Prints, per tree and planner, the median and best over the rounds of the plan's
``elapsed_ms`` (``antroute plan --json``), the process's wall time and its CPU time (user +
system, which on a loaded machine leaves out the waits for a core), its peak memory, exit code
and status.

    .venv/bin/python benches/many_radars.py BASE_TREE NEW_TREE [--rounds 3]
        [--size 1024] [--threats 10000] [--seed 1] [--planners aco optimal] [--threads N]

Each tree is read through ``PYTHONPATH=TREE/python`` (its built extension); the scenario is
generated once by the first tree (the generator is the same in both).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path


def _cli(tree: str) -> tuple[list[str], dict[str, str]]:
    env = dict(os.environ, PYTHONPATH=str(Path(tree) / "python"))
    return [sys.executable, "-m", "antroute"], env


def _plan(tree: str, scenario: Path, planner: str, threads: int | None, out: Path) -> dict:
    cmd, env = _cli(tree)
    args = [*cmd, "plan", str(scenario), "--planner", planner, "--json", str(out), "--quiet"]
    if threads is not None:
        args += ["--threads", str(threads)]
    times = out.with_suffix(".time")
    timed = ["/usr/bin/time", "-f", "%e %U %S %M", "-o", str(times), *args]
    done = subprocess.run(timed, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    rc = done.returncode
    wall, user, system, peak_kb = times.read_text().split()[-4:]
    row = {
        "rc": rc,
        "wall_s": float(wall),
        "cpu_s": float(user) + float(system),
        "peak_mb": int(peak_kb) / 1024,
    }
    if out.exists():
        d = json.loads(out.read_text())
        row.update(elapsed_ms=d.get("elapsed_ms"), status=d.get("status"))
        row["length_km"] = d.get("length_km")
        out.unlink()
    return row


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("trees", nargs="+", help="worktrees to compare (each with a built extension)")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--threats", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--planners", nargs="+", default=["aco", "optimal"])
    ap.add_argument("--threads", type=int, default=None, help="--threads of each plan")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        scenario = Path(tmp) / "many_radars.toml"
        cmd, env = _cli(args.trees[0])
        gen = [*cmd, "generate", "--size", str(args.size), "--threats", str(args.threats)]
        gen += ["--seed", str(args.seed), "--out", str(scenario), "--quiet"]
        subprocess.run(gen, env=env, check=True)
        rows: dict[tuple[str, str], list[dict]] = {}
        for r in range(args.rounds):
            for planner in args.planners:
                for tree in args.trees:
                    row = _plan(tree, scenario, planner, args.threads, Path(tmp) / "plan.json")
                    rows.setdefault((tree, planner), []).append(row)
                    print(f"round {r}: {tree} {planner}: {row}", file=sys.stderr, flush=True)
    print(
        f"generate --size {args.size} --threats {args.threats} --seed {args.seed}, "
        f"{args.rounds} rounds (median / best)"
    )
    print("| tree | planner | elapsed_ms | wall s | CPU s | peak MB | exit | status |")
    print("|---|---|---|---|---|---|---|---|")
    for (tree, planner), rs in rows.items():

        def fig(key: str, scale: float = 1.0, rs=rs) -> str:
            v = [x[key] * scale for x in rs if x.get(key) is not None]
            return f"{statistics.median(v):.0f} / {min(v):.0f}" if v else "-"

        def fig_s(key: str, rs=rs) -> str:
            v = [x[key] for x in rs if x.get(key) is not None]
            return f"{statistics.median(v):.2f} / {min(v):.2f}" if v else "-"

        codes = sorted({str(x["rc"]) for x in rs})
        status = sorted({str(x.get("status")) for x in rs})
        print(
            f"| {tree} | {planner} | {fig('elapsed_ms')} | {fig_s('wall_s')} | {fig_s('cpu_s')} "
            f"| {fig('peak_mb')} | {','.join(codes)} | {','.join(status)} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
