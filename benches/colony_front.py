"""The colonies' front against the exact front by hypervolume (issue 34): the paper's maps and
generated 32 x 32 ones (4 to 8 radars), the colony at its default parameters (seed 1). Prints a
markdown table and the median; `--generated N` sets how many generated maps (default 20).

    PYTHONPATH=python python benches/colony_front.py
"""

from __future__ import annotations

import argparse
import statistics

from antroute.api.front import pareto
from antroute.api.scenario import generate_scenario
from antroute.experiments.reproduce_report import FLAT_PRESETS

#: The paper's six flat maps, as the reproduction report lists them.
PAPER = FLAT_PRESETS


def row(name: str, scenario) -> tuple[float, float]:
    exact = pareto(scenario)
    colony = pareto(scenario, planner="aco", seed=1, exact=False)
    reference = exact["hypervolume_reference"]
    # the colony's front against the exact front's reference point, as `exact=True` measures it
    again = pareto(scenario, planner="aco", seed=1)
    assert again["hypervolume_reference"] == reference
    ratio = again["hypervolume_ratio"]
    raw = again["unrefined_hypervolume"] / exact["hypervolume"] if exact["hypervolume"] else 1.0
    print(
        f"| {name} | {len(exact['front'])} | {exact['elapsed_ms']:.0f} | "
        f"{again['unrefined_points']} | {100 * raw:.2f} | {len(again['front'])} | "
        f"{100 * ratio:.2f} | {colony['elapsed_ms']:.0f} |"
    )
    return ratio, raw


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--generated", type=int, default=20)
    args = ap.parse_args()
    print("| map | exact points | exact ms | colony points | colony HV % | improved points "
          "| improved HV % | colony ms |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    paper = [row(n, n) for n in PAPER]
    generated = [
        row(f"generated seed {seed}", generate_scenario(32, (4, 8), seed=seed))
        for seed in range(1, args.generated + 1)
    ]
    for label, rows in (("paper", paper), ("generated", generated)):
        if rows:
            print(
                f"\n{label}: median {100 * statistics.median(r for r, _ in rows):.2f} % "
                f"(min {100 * min(r for r, _ in rows):.2f} %); the colonies' own routes "
                f"{100 * statistics.median(w for _, w in rows):.2f} % "
                f"(min {100 * min(w for _, w in rows):.2f} %)"
            )


if __name__ == "__main__":
    main()
