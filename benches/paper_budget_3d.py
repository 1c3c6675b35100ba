"""The colony at the paper's budget on a 64 x 64 x 32-layer terrain scenario (issue 16's third
speed target: under 50 ms). The scenario is `antroute generate --terrain --size 64 --seed 1`
with 50 m layers up to a 1,700 m ceiling: 64 x 64 cells x 32 layers x 16 headings (2.1 M
states of the exact lattice, 131,072 nodes x 112 move slots for the colony). Each run is a cold
plan (a new scenario object: its world, the 3D lattice's tables, the distance field and the
move weights made, then the walk) and a warm one (the same object planned again: the walk and
the local improvement only), wall time from Python, with the engine's own time beside it.
Run: .venv/bin/python benches/paper_budget_3d.py [runs]"""

import json
import statistics
import sys
import time

import antroute


def scenario() -> antroute.Scenario:
    """The benchmark's scenario, made anew (so that its first plan is cold)."""
    base = antroute.generate_scenario(64, seed=1, terrain=True)
    d = json.loads(base.to_json())
    d["uav"]["altitude_step_m"] = 50.0
    d["uav"]["ceiling_m"] = 1700.0
    d["name"] = "generated-terrain-64-1-32-layers"
    return antroute.Scenario.from_json(json.dumps(d), d["name"])


def main(runs: int) -> None:
    cold, warm, engine_cold, engine_warm = [], [], [], []
    for seed in range(runs):
        s = scenario()
        for wall, engine in ((cold, engine_cold), (warm, engine_warm)):
            t = time.perf_counter()
            r = antroute.plan(s, planner="aco", seed=seed)
            wall.append(1e3 * (time.perf_counter() - t))
            engine.append(r.elapsed_ms)
            assert r.feasible, (seed, r.status)
    layers = len({round(a) for a in r.altitudes_m}) if r.altitudes_m else 0
    print(
        f"{s.name}: 64 x 64 cells, 32 layers; {runs} seeds, route {r.length_km:.2f} km over "
        f"{layers} distinct altitudes, {r.steps_total:,} ant steps (last seed)"
    )
    for name, wall, engine in (("cold", cold, engine_cold), ("warm", warm, engine_warm)):
        print(
            f"  {name}: median {statistics.median(wall):.1f} ms (engine "
            f"{statistics.median(engine):.1f} ms), worst {max(wall):.1f} ms; target 50 ms"
        )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 5)
