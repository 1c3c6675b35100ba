"""The fleet's planners against the certificate: ``cbs``'s proven optimum of the sum of lengths,
``prioritised``'s and the ``colony``'s gaps to it and the planners' times, on the fleet presets
and on generated fleets of 2 to 8 members (``antroute generate --members N``), and the memory
of a member's search on 64 x 64 x 32. Prints a markdown table; docs/benchmarks.md records it.

    python benches/fleet.py [--seeds 20] [--members 2,4,8] [--size 32] [--no-improve]

``--no-improve`` plans the colony without its exact improvement (``improve = false``): what the
coupled colonies and their repair find alone.
"""

from __future__ import annotations

import argparse
import statistics
import time

import antroute
from antroute.api import generate_scenario


def timed(scenario, planner, **parameters):
    t = time.perf_counter()
    r = antroute.plan(scenario, planner, seed=0, **parameters)
    return r, (time.perf_counter() - t) * 1e3


def row(label, scenario, improve=True):
    cbs, cbs_ms = timed(scenario, "cbs")
    pri, pri_ms = timed(scenario, "prioritised")
    col, col_ms = timed(scenario, "colony", improve=improve)
    proven = cbs.cost_km is not None and cbs.termination is None

    def gap_of(r):
        return r.cost_km / cbs.cost_km - 1.0 if proven and r.cost_km is not None else None

    gap = gap_of(pri)
    return {
        "label": label,
        "members": len(cbs.members),
        "cbs_km": cbs.cost_km,
        "cbs_status": cbs.termination or cbs.status,
        "cbs_nodes": cbs.nodes,
        "cbs_ms": cbs_ms,
        "prioritised_km": pri.cost_km,
        "prioritised_ms": pri_ms,
        "gap": gap,
        "colony_km": col.cost_km,
        "colony_ms": col_ms,
        "colony_gap": gap_of(col),
        "feasible": (cbs.feasible, pri.feasible, col.feasible),
    }


def show(rows):
    print(
        "| fleet | members | cbs km | cbs | nodes | cbs ms | prioritised km | ms | gap "
        "| colony km | ms | gap |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")

    def km(v):
        return "n/a" if v is None else f"{v:.2f}"

    def pct(v):
        return "n/a" if v is None else f"{100 * v:+.2f} %"

    for r in rows:
        print(
            f"| {r['label']} | {r['members']} | {km(r['cbs_km'])} | {r['cbs_status']} "
            f"| {r['cbs_nodes']} | {r['cbs_ms']:.0f} | {km(r['prioritised_km'])} "
            f"| {r['prioritised_ms']:.0f} | {pct(r['gap'])} | {km(r['colony_km'])} "
            f"| {r['colony_ms']:.0f} | {pct(r['colony_gap'])} |"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--members", default="2,4,8")
    ap.add_argument("--size", type=int, default=32)
    ap.add_argument("--no-improve", action="store_true", help="the colony without improvement")
    args = ap.parse_args()
    improve = not args.no_improve
    rows = [row(name, name, improve) for name in ("fleet-four-threats", "fleet-terrain-ridge")]
    show(rows)
    for n in (int(k) for k in args.members.split(",")):
        generated = [
            row(f"generated {args.size} x {args.size}, seed {seed}", s, improve)
            for seed in range(args.seeds)
            for s in [generate_scenario(args.size, (4, 8), seed, members=n)]
        ]
        gaps = [r["gap"] for r in generated if r["gap"] is not None]
        colony_gaps = [r["colony_gap"] for r in generated if r["colony_gap"] is not None]
        infeasible = sum(1 for r in generated if not r["feasible"][2])
        if colony_gaps:
            print(
                f"\n{n} members: the colony's gap to cbs median "
                f"{100 * statistics.median(colony_gaps):+.2f} %, worst "
                f"{100 * max(colony_gaps):+.2f} % ({len(colony_gaps)} proven); colony median "
                f"{statistics.median(r['colony_ms'] for r in generated):.0f} ms; "
                f"{infeasible} of {len(generated)} colony fleets not feasible"
            )
        print(
            f"\n{n} members, {len(generated)} generated fleets: prioritised's gap to cbs median "
            f"{100 * statistics.median(gaps):+.2f} %, worst {100 * max(gaps):+.2f} % "
            f"({len(gaps)} proven); cbs median "
            f"{statistics.median(r['cbs_ms'] for r in generated):.0f} ms, prioritised median "
            f"{statistics.median(r['prioritised_ms'] for r in generated):.0f} ms"
            if gaps
            else f"\n{n} members: no fleet proven by cbs"
        )


if __name__ == "__main__":
    main()
