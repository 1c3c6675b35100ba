"""The report machinery of `antroute reproduce`: grouping and summarising runs over seeds, the
verdicts read off them, the Markdown report with its figures, and the figures' drawing helpers.

Split out of :mod:`antroute.experiments.reproduce` (which holds the experiments and the
sections) so that each module stays readable; the sections of
:mod:`antroute.experiments.reproduce_flight` and
:mod:`antroute.experiments.reproduce_terrain` use the same helpers.
"""

from __future__ import annotations

import statistics
from collections.abc import Callable
from pathlib import Path
from typing import Any

from antroute.experiments.stats import summarize

#: The paper's five threat presets and the table and figure each reproduces.
THREAT_PRESETS = [
    ("paper-two-transverse", "Table 2 / Figure 5"),
    ("paper-two-longitudinal", "Table 3 / Figure 6"),
    ("paper-two-adjusted", "Table 4 / Figure 7"),
    ("paper-three-threats", "Table 5 / Figure 8"),
    ("paper-four-threats", "Table 6 / Figure 9"),
]


#: The paper's six flat presets, whose optimal routes a threat pops up on (section 4.8.3).
FLAT_PRESETS = ["paper-threat-free", *(name for name, _ in THREAT_PRESETS)]


#: Where along the route planned before take-off the threat pops up.
POP_UP_AT = (0.25, 0.5, 0.75)


def per_iteration(per: list[list[float]]) -> tuple[range, list[float], list[float]]:
    """Iteration numbers, mean and standard deviation over seeds of per-iteration figures."""
    cols = list(zip(*per, strict=True))
    mean = [statistics.fmean(c) for c in cols]
    sd = [statistics.stdev(c) if len(c) > 1 else 0.0 for c in cols]
    return range(1, len(mean) + 1), mean, sd


def group_by(rows: list[dict], key: Callable[[dict], Any]) -> dict[Any, list[dict]]:
    out: dict[Any, list[dict]] = {}
    for r in rows:
        out.setdefault(key(r), []).append(r)
    return out


def is_straight(r: dict) -> bool:
    h = r["result"]["headings_deg"]
    return bool(h) and all(abs(x - h[0]) < 1e-9 for x in h)


def nonneg(values: Any) -> dict:
    """The summary of a quantity that cannot be negative (a length, a count of steps or turns):
    its confidence interval is clipped at 0."""
    return summarize(values, lower=0.0)


def gap_stats(rs: list[dict], lower: float | None = 0.0) -> dict:
    """Gaps to the lattice optimum: no lattice route is shorter, so 0 bounds a colony's gaps;
    planners that leave the lattice (Theta*, RRT*) may be shorter, so theirs take ``None``."""
    return summarize(
        (r["optimality_gap"] for r in rs if r["optimality_gap"] is not None), lower=lower
    )


def median_gap(rs: list[dict]) -> float:
    gaps = [r["optimality_gap"] for r in rs if r["optimality_gap"] is not None]
    return statistics.median(gaps) if gaps else float("inf")


def walk_of(r: dict) -> str:
    return r["parameters"].get("walk", "tabu")


def holds_on(tabu: bool, wander: bool) -> str:
    """Where a claim of the paper holds, from its verdict on each walk.

    Examples
    --------
    >>> holds_on(False, True), holds_on(True, True), holds_on(False, False)
    ("holds on the paper's model (wander) only", 'holds on both walks', 'holds on neither walk')
    """
    if tabu and wander:
        return "holds on both walks"
    if wander:
        return "holds on the paper's model (wander) only"
    if tabu:
        return "holds on ours (tabu) only"
    return "holds on neither walk"


def arrived_share(r: dict) -> float:
    """The share of a run's ant walks that reached the target."""
    its = r["result"]["per_iteration"]
    return sum(it["arrived"] for it in its) / (r["parameters"]["ants"] * len(its))


def table7_verdict(g: list[dict]) -> str:
    """A Table 7 row's verdict from its runs (see ``VERDICTS``)."""
    n = len(g)
    breaks = sum((r["threat_violations"] or 0) > 0 for r in g)
    none = sum(r["status"] != "found" for r in g)
    feas = sum(bool(r["feasible"]) for r in g)
    med = median_gap([r for r in g if r["feasible"]])
    if breaks >= n / 4:
        return "Break constraints"
    if none >= n / 4:
        return "No optimal solution"
    if feas == n and med <= 0.02:
        return "Excellent"
    if feas >= 0.9 * n and med <= 0.05:
        return "Good"
    if feas >= 0.75 * n and med <= 0.10:
        return "Common"
    return "Bad"


def variant_label(params: dict) -> str:
    return "paper variant" if params.get("variant") == "paper" else "antroute default (mmas)"


class Report:
    def __init__(self, out: Path):
        self.out = out
        self.lines: list[str] = []

    def add(self, *lines: str) -> None:
        self.lines.extend(lines)

    def table(self, header: list[str], rows: list[list[Any]]) -> None:
        self.add("| " + " | ".join(header) + " |", "|" + "---|" * len(header))
        self.add(*("| " + " | ".join(str(c) for c in row) + " |" for row in rows), "")

    def figure(self, name: str, draw: Callable[[Any], None], size=(7, 5.5)) -> None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from antroute.viz.common import place_legend

        fig, ax = plt.subplots(figsize=size)
        draw(ax)
        if ax.get_legend() is None:  # a map's legend goes beside it, off the radars
            place_legend(ax)
        else:
            fig.tight_layout()
        from antroute.io import atomic

        try:
            atomic.save_figure(fig, self.out / name, dpi=100, bbox_inches="tight")
        finally:
            plt.close(fig)
        self.add(f"![{name}]({name})", "")


def draw_bars(ax: Any, labels: list[str], groups: list[list[float]], ylabel: str) -> None:
    """Mean with its 95 % confidence interval per group (clipped at 0; none from fewer than
    5 runs, and the figure says so), and every run as a dot: the spread."""
    from antroute.experiments.stats import MIN_RUNS_FOR_INTERVAL

    without = False
    for i, values in enumerate(groups):
        st = nonneg(values)
        if not st.get("n"):
            continue
        if st["ci_low"] is None:
            without, err = True, None
        else:
            err = [[st["mean"] - st["ci_low"]], [st["ci_high"] - st["mean"]]]
        ax.bar(i, st["mean"], yerr=err, capsize=4, color="tab:blue", alpha=0.6)
        ax.plot([i] * len(values), values, ".", color="black", markersize=3)
    if without:
        ax.text(0.01, 0.99, f"no interval where fewer than {MIN_RUNS_FOR_INTERVAL} runs",
                transform=ax.transAxes, va="top", fontsize=8)  # fmt: skip
    ax.set_xticks(range(len(labels)), labels, rotation=45, ha="right", fontsize=8)
    ax.set_ylabel(ylabel)


def routes_figure(ax: Any, scenario: Any, groups: dict[str, list[dict]], title: str) -> None:
    from antroute.viz.map import draw_map

    draw_map(ax, scenario.to_dict())
    colours = {"paper variant": "tab:orange", "antroute default (mmas)": "tab:blue"}
    for label, rs in groups.items():
        colour = colours.get(label, "tab:purple")
        found = sorted((r for r in rs if r["status"] == "found"), key=lambda r: r["length_km"])
        for r in found:  # every seed faintly: the spread
            w = r["result"]["waypoints_km"]
            ax.plot([p[0] for p in w], [p[1] for p in w], color=colour, alpha=0.15, lw=1)
        if found:
            r = found[(len(found) - 1) // 2]
            w = r["result"]["waypoints_km"]
            ax.plot([p[0] for p in w], [p[1] for p in w], color=colour, lw=2.2,
                    label=f"{label}: median {r['length_km']:.1f} km")  # fmt: skip
    ax.set_title(title, fontsize=10)


def hausdorff(a: list, b: list) -> float:
    """Hausdorff distance between two polylines (vertices of one to segments of the other)."""

    def to_segment(p: list, u: list, v: list) -> float:
        dx, dy = v[0] - u[0], v[1] - u[1]
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else ((p[0] - u[0]) * dx + (p[1] - u[1]) * dy) / length2
        t = min(1.0, max(0.0, t))
        return ((p[0] - u[0] - t * dx) ** 2 + (p[1] - u[1] - t * dy) ** 2) ** 0.5

    def one_way(p: list, q: list) -> float:
        return max(min(to_segment(x, q[i], q[i + 1]) for i in range(len(q) - 1)) for x in p)

    return max(one_way(a, b), one_way(b, a))
