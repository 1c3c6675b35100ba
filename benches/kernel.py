"""The 2D colony's cold plan against the plain C ant-step kernel (issue 33), A/B in one run.

Compiles `benches/kernel/kernel.c` (the reference: one roulette over at most three successors
with static weight x pheromone, visit stamps and a PCG-32 draw per step, 50 ants x 200
iterations on a 32 x 32 map of 16 headings like `paper-four-threats`) with `cc -O2` and with
`cc -O3 -march=native`, then runs, in turns for `--rounds` rounds, the kernel and the
`paper_budget` example of the base tree and of the new tree (default configuration, its cold
plans: `World::new` and the first plan on it). Each figure is the best of its rounds (the
machine's noise only ever adds time); the ratio is the cold plan's ant steps per second over the
kernel's (walks alone). The new tree's set-up is then taken apart (`cold_plan` example).

    python benches/kernel.py --base BASE_TREE [--new .] [--rounds 5] [--plans 20]
                             [--callgrind]

`--callgrind` also counts instructions (valgrind) per step: the kernel's walk and the new
tree's whole cold plan and walk. Both trees' release examples are built if missing (`cargo
build --release -p antroute-core --example paper_budget --example cold_plan`; the base needs
only `paper_budget`).
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
LINE = re.compile(
    r"cold\s+(?P<cold>[\d.]+)\)\s+(?P<steps>\d+) steps/plan.*digest (?P<digest>[0-9a-f]+)"
)


def build(tree: Path, examples: list[str]) -> None:
    missing = [e for e in examples if not (tree / "target/release/examples" / e).exists()]
    if missing:
        args = ["cargo", "build", "--release", "-p", "antroute-core"]
        for e in missing:
            args += ["--example", e]
        subprocess.run(args, cwd=tree, check=True)


def compile_kernel(out: Path) -> dict[str, Path]:
    flags = {"cc -O2": ["-O2"], "cc -O3 -march=native": ["-O3", "-march=native"]}
    binaries = {}
    for label, f in flags.items():
        exe = out / ("kernel" + "".join(f).replace("-", "_").replace("=", "_"))
        subprocess.run(["cc", *f, "-o", str(exe), str(HERE / "kernel/kernel.c"), "-lm"], check=True)
        binaries[label] = exe
    return binaries


def run_kernel(exe: Path, plans: int) -> dict:
    out = subprocess.run([str(exe), str(plans), "3"], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def run_budget(tree: Path, plans: int) -> dict:
    exe = tree / "target/release/examples/paper_budget"
    out = subprocess.run(
        [str(exe), str(plans), "0"], capture_output=True, text=True, check=True
    ).stdout
    m = LINE.search(out)
    if m is None:
        sys.exit(f"{exe}: unexpected output {out!r}")
    cold_ms, steps = float(m["cold"]), int(m["steps"])
    return {
        "cold_ms": cold_ms,
        "steps": steps,
        "msteps": steps / cold_ms / 1e3,
        "digest": m["digest"],
    }


def callgrind(args: list[str], cwd: Path) -> Path:
    out = cwd / ("callgrind." + Path(args[0]).name)
    subprocess.run(
        ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", *args],
        capture_output=True,
        check=True,
    )
    return out


def inclusive(profile: Path, pattern: str) -> int:
    """The inclusive instruction count of the first function matching `pattern`."""
    text = subprocess.run(
        ["callgrind_annotate", "--inclusive=yes", str(profile)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    for line in text.splitlines():
        if re.search(pattern, line):
            return int(line.split()[0].replace(",", ""))
    return 0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--base", type=Path, required=True, help="the tree to compare with (a checkout of main)"
    )
    parser.add_argument("--new", type=Path, default=HERE.parent)
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--plans", type=int, default=20)
    parser.add_argument("--callgrind", action="store_true")
    args = parser.parse_args()
    build(args.base, ["paper_budget"])
    build(args.new, ["paper_budget", "cold_plan"])
    with tempfile.TemporaryDirectory() as tmp:
        kernels = compile_kernel(Path(tmp))
        best: dict[str, dict] = {}
        trees = {"base": args.base, "new": args.new}
        for r in range(args.rounds):
            # the kernel between the trees, whose order alternates
            order = ["base", "new"] if r % 2 == 0 else ["new", "base"]
            runs = [(order[0], None), *((k, None) for k in kernels), (order[1], None)]
            for name, _ in runs:
                if name in kernels:
                    res = run_kernel(kernels[name], args.plans)
                    key = "kernel_msteps_s"
                else:
                    res = run_budget(trees[name], args.plans)
                    key = "msteps"
                    if name in best and res["digest"] != best[name]["digest"]:
                        sys.exit(f"{name}: the digest changed between rounds")
                better = name not in best or res[key] > best[name][key]
                if better:
                    best[name] = res
            print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)
        print(f"best of {args.rounds} rounds, {args.plans} plans a round; M ant steps/s")
        for label in kernels:
            k = best[label]
            print(
                f"  kernel {label:22} {k['kernel_msteps_s']:6.1f} (walks alone; "
                f"{k['whole_loop_msteps_s']:.1f} with its pheromone update), "
                f"{k['steps_per_ant']:.2f} steps per ant"
            )
        for name in ("base", "new"):
            b = best[name]
            ratios = ", ".join(
                f"{b['msteps'] / best[label]['kernel_msteps_s']:.2f}x {label}" for label in kernels
            )
            print(
                f"  {name:4} cold plan {b['cold_ms']:6.3f} ms, {b['steps']} steps/plan, "
                f"{b['msteps']:6.1f} M steps/s = {ratios}  digest {b['digest']}"
            )
        same = best["base"]["digest"] == best["new"]["digest"]
        print(f"  digests {'identical' if same else 'DIFFER'}")
        print("the new tree's cold plan taken apart (cold_plan example):")
        cold = args.new / "target/release/examples/cold_plan"
        print(subprocess.run([str(cold), "50", "5"], capture_output=True, text=True).stdout)
        if args.callgrind:
            tmpdir = Path(tmp)
            noinline = tmpdir / "kernel_noinline"
            subprocess.run(
                [
                    "cc",
                    "-O2",
                    "-DWALK_NOINLINE",
                    "-o",
                    str(noinline),
                    str(HERE / "kernel/kernel.c"),
                    "-lm",
                ],
                check=True,
            )
            steps = run_kernel(noinline, 2)["steps_per_plan"] * 2
            walk = inclusive(callgrind([str(noinline), "2", "1"], tmpdir), r"\bwalk\b")
            print(
                f"callgrind: kernel (cc -O2) {walk / steps:.1f} instructions per step (its walks)"
            )
            profile = callgrind([str(cold), "4", "1"], tmpdir)
            plan_steps = 4 * 165_504
            whole = inclusive(profile, r"setup_times::timed_plan")
            walk = inclusive(profile, r"Colony<S,_>>::walk_block \[")
            world = inclusive(profile, r"World::try_new")
            print(
                f"callgrind: new cold plan {(whole + world) / plan_steps:.1f} instructions per "
                f"step (World::new and the plan), {walk / plan_steps:.1f} in the walks "
                f"(steps/plan taken as 165,504)"
            )


if __name__ == "__main__":
    main()
