"""The colony over the 3D lattice against `optimal` (issue 16): for each terrain preset, 20 seeds
at the paper's budget (50 ants x 200 iterations, the default `mmas` with its local improvement),
the gap of each route to the 3D optimum (both lengths in 3D), and the colony's ant steps per
second in 3D against the same colony on the preset's 2D twin (its [terrain] and altitude keys
removed), both over the whole plan's time (set-up, walk and local improvement); then the same
gaps over 20 generated terrain scenarios (`antroute generate --terrain --size 48 --seed k`, one
seed each, seed k).
Run: .venv/bin/python benches/aco_gaps_3d.py [seeds] [generated]"""

import statistics
import sys
import time

import antroute
from antroute import load_scenario

PRESETS = ("terrain-valley-radar", "terrain-ridge", "terrain-jacksboro")


def flat_twin(name: str) -> antroute.Scenario:
    """The preset without [terrain] and its 3D keys: the same map, radars and UAV in 2D."""
    import json

    d = json.loads(load_scenario(name).to_json())
    d.pop("terrain", None)
    for key in ("min_clearance_m", "ceiling_m", "climb_angle_deg", "altitude_step_m"):
        d["uav"].pop(key, None)
    for r in d["radar"]:
        r.pop("height_m", None)
    return antroute.Scenario.from_json(json.dumps(d), name + "-2d")


def steps_per_s(scenario, seeds) -> float:
    steps, seconds = 0, 0.0
    for seed in seeds:
        t = time.perf_counter()
        r = antroute.plan(scenario, planner="aco", seed=seed)
        seconds += time.perf_counter() - t
        steps += r.steps_total
    return steps / seconds


def generated_gaps(count: int) -> None:
    """Median and worst gap over `count` generated 48 x 48 terrain scenarios, seed k each."""
    gaps, missed = [], 0
    for k in range(count):
        s = antroute.generate_scenario(48, seed=k, terrain=True)
        best = antroute.plan(s, planner="optimal").length_km
        r = antroute.plan(s, planner="aco", seed=k)
        if r.status == "found":
            assert r.feasible, k
            gaps.append(r.length_km / best - 1)
        else:
            missed += 1
    worst = f"{100 * max(gaps):.2f} %" + (f" ({missed} without a route)" if missed else "")
    print(
        f"\n{count} generated terrain scenarios (48 x 48, seed k, colony seed k): median gap "
        f"{100 * statistics.median(gaps):.2f} %, worst {worst}"
    )


def main() -> None:
    seeds = range(int(sys.argv[1]) if len(sys.argv) > 1 else 20)
    generated = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    columns = ["preset", "optimum km", "median gap", "worst gap", "median ms/plan"]
    columns += ["3D steps/s", "2D steps/s"]
    print("| " + " | ".join(columns) + " |")
    print("|---|---|---|---|---|---|---|")
    for name in PRESETS:
        s = load_scenario(name)
        best = antroute.plan(s, planner="optimal").length_km
        gaps, ms, steps, seconds = [], [], 0, 0.0
        for seed in seeds:
            t = time.perf_counter()
            r = antroute.plan(s, planner="aco", seed=seed)
            dt = time.perf_counter() - t
            if r.status == "found":
                assert r.feasible, (name, seed)  # plan() has checked it in 3D
                gaps.append(r.length_km / best - 1)
            ms.append(1e3 * dt)
            steps += r.steps_total
            seconds += dt
        flat = steps_per_s(flat_twin(name), seeds)
        if gaps:
            median, worst = (f"{100 * statistics.median(gaps):.2f} %", f"{100 * max(gaps):.2f} %")
        else:
            median = worst = "n/a"
        missed = len(seeds) - len(gaps)
        if missed:
            worst += f" ({missed} of {len(seeds)} seeds: no route)"
        print(
            f"| {name} | {best:.2f} | {median} | {worst} | {statistics.median(ms):.0f} | "
            f"{steps / seconds:,.0f} | {flat:,.0f} |"
        )
    if generated:
        generated_gaps(generated)


if __name__ == "__main__":
    main()
