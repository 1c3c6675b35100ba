"""The ant colony's gap to the proven lattice optimum at the paper's budget (50 ants x 200
iterations), for the default variant and the paper's, on every preset and on generated scenarios.

    .venv/bin/python benches/aco_gaps.py [--seeds 20] [--generated 30] [--out docs/aco-gaps.md]
"""

from __future__ import annotations

import argparse
import statistics

import antroute


def gaps(scenario, variant: str, seeds: int) -> dict:
    optimum = antroute.plan(scenario, "optimal").length_cells
    rows = []
    for seed in range(seeds):
        r = antroute.plan(scenario, seed=seed, variant=variant, ants=50, iterations=200)
        if r.status != "found":  # counted as infeasible, with an infinite gap
            rows.append((False, float("inf"), float("inf"), r.elapsed_ms))
            continue
        colony = r.colony_length_cells
        rows.append((r.feasible, r.length_cells / optimum - 1, colony / optimum - 1, r.elapsed_ms))
    return {
        "feasible": sum(f for f, *_ in rows),
        "runs": len(rows),
        "median": statistics.median(g for _, g, _, _ in rows),
        "worst": max(g for _, g, _, _ in rows),
        "colony_median": statistics.median(c for *_, c, _ in rows),
        "colony_worst": max(c for *_, c, _ in rows),
        "ms": statistics.median(t for *_, t in rows),
    }


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--seeds", type=int, default=20)
    p.add_argument("--generated", type=int, default=30)
    p.add_argument("--out")
    args = p.parse_args()
    scenarios = [(name, antroute.load_scenario(name)) for name, _ in antroute.list_presets()]
    scenarios += [
        (f"generated seed {s}", antroute.generate_scenario(32, (4, 8), seed=s))
        for s in range(args.generated)
    ]
    lines = [
        "| scenario | variant | feasible | median gap % | worst gap % | colony median % "
        "| colony worst % | ms |",
        "|---|---|---|---|---|---|---|---|",
    ]
    pooled: dict[str, dict[str, list]] = {}
    for label, scenario in scenarios:
        for variant in ("mmas", "paper"):
            g = gaps(scenario, variant, args.seeds)
            group = "presets" if not label.startswith("generated") else "generated"
            acc = pooled.setdefault(f"{group} {variant}", {"med": [], "worst": [], "feas": [0, 0]})
            acc["med"].append(g["median"])
            acc["worst"].append(g["worst"])
            acc["feas"][0] += g["feasible"]
            acc["feas"][1] += g["runs"]
            lines.append(
                f"| {label} | {variant} | {g['feasible']}/{g['runs']} | {100 * g['median']:.2f} "
                f"| {100 * g['worst']:.2f} | {100 * g['colony_median']:.2f} "
                f"| {100 * g['colony_worst']:.2f} | {g['ms']:.2f} |"
            )
    lines += ["", "| group | feasible | largest median gap % | worst gap % |", "|---|---|---|---|"]
    for key, acc in pooled.items():
        lines.append(
            f"| {key} | {acc['feas'][0]}/{acc['feas'][1]} | {100 * max(acc['med']):.2f} "
            f"| {100 * max(acc['worst']):.2f} |"
        )
    text = "\n".join(lines) + "\n"
    if args.out:
        header = (
            "# Ant colony gap to the lattice optimum\n\n"
            f"50 ants x 200 iterations, seeds 0..{args.seeds - 1} per scenario; gap = route "
            "length / optimum - 1, where the optimum is `optimal` (A* over cell x heading). "
            '"colony" is the colony\'s own route before the local improvement. Regenerate with '
            "`.venv/bin/python benches/aco_gaps.py --out docs/aco-gaps.md`.\n\n"
        )
        with open(args.out, "w") as f:
            f.write(header + text)
    print(text)


if __name__ == "__main__":
    main()
