"""The reproduction's section on risk (issue 34): the paper forbids the radar areas and stops
there; on each of its scenarios, the exact front of (length, detection) routes with the
radar areas open (:func:`antroute.api.front.pareto`), and where the paper's forbid-mode route
lies against it: how much less detected the front's route of the same length is, and how much
longer the least-risk route is."""

from __future__ import annotations

from typing import Any

from antroute.api.front import budget_point, pareto
from antroute.experiments.reproduce_report import THREAT_PRESETS

#: Two lengths within this share of each other are the same length (the front search rounds
#: its move lengths to 2^-32 cells; the checker measures both routes again).
SAME_LENGTH_REL = 1e-9


def _p(x: float) -> str:
    """A probability as the section shows it (-0.0 as 0)."""
    return f"{x + 0.0:.4f}"


def front_row(name: str, table: str) -> dict[str, Any]:
    """The figures of one scenario's front: its report (:func:`pareto`), the paper's route
    (``forbid_route``), and the front's point of that route's length (``same_length``: the
    least-detected front route at most as long, :func:`budget_point`)."""
    report = pareto(name)
    forbid = report["forbid_route"]
    same = None
    if forbid is not None:
        same = budget_point(report, max_length_km=forbid["length_km"] * (1 + SAME_LENGTH_REL))
    return {"scenario": name, "table": table, "report": report, "forbid": forbid,
            "same_length": same}  # fmt: skip


#: The paper's scenarios and the section or table each is: the threat-free map (no radar: its
#: front is its shortest route, never detected) and the five threat presets.
FRONT_PRESETS = [("paper-threat-free", "Section 4.1 / Figure 2"), *THREAT_PRESETS]


def front_rows() -> list[dict[str, Any]]:
    """:func:`front_row` of every scenario of :data:`FRONT_PRESETS`."""
    return [front_row(name, table) for name, table in FRONT_PRESETS]


def where_the_paper_route_lies(row: dict[str, Any]) -> str:
    """The sentence that says where the paper's route lies against the scenario's front."""
    name, report, forbid, same = row["scenario"], row["report"], row["forbid"], row["same_length"]
    front = report["front"]
    head = f"`{name}` ({row['table']}): "
    if forbid is None:
        return head + "no route keeps out of every radar area, so the paper has none to compare."
    least = front[-1]
    text = (f"the paper's route is {forbid['length_km']:.2f} km long and detected with "
            f"probability {_p(forbid['detection'])}; ")  # fmt: skip
    if same is None or same["detection"] >= forbid["detection"]:
        text += "it lies on the front: no route of at most its length is detected less"
    else:
        saved = 1 - same["detection"] / forbid["detection"]
        text += (f"the front's least-detected route of at most that length "
                 f"({same['length_km']:.2f} km) is detected with {_p(same['detection'])}, "
                 f"{100 * saved:.1f} % less at no extra length")  # fmt: skip
    if same is least:
        return head + text + "; it is also the front's least-risk route."
    added = least["length_km"] - forbid["length_km"]
    text += (f". The least-risk route ({_p(least['detection'])}) is {least['length_km']:.2f} km "
             f"long: {added:+.2f} km ({100 * added / forbid['length_km']:+.1f} %) on the paper's "
             "route.")  # fmt: skip
    return head + text


def draw_fronts(ax: Any, rows: list[dict[str, Any]]) -> None:
    """Every scenario's front (length against detection, as steps), its knee (a circle) and the
    paper's route (a square), one colour per scenario."""
    import matplotlib.pyplot as plt

    colours = plt.colormaps["tab10"]
    for k, row in enumerate(rows):
        colour = colours(k)
        front = row["report"]["front"]
        xs = [p["length_km"] for p in front]
        ys = [p["detection"] + 0.0 for p in front]
        ax.step(xs, ys, where="post", color=colour, linewidth=1.2,
                label=f"{row['scenario']} ({len(front)} routes)")  # fmt: skip
        knee = row["report"]["knee"]
        if knee is not None:
            ax.plot(xs[knee], ys[knee], "o", color=colour, markersize=7)
        if row["forbid"] is not None:
            ax.plot(row["forbid"]["length_km"], row["forbid"]["detection"], "s", color=colour,
                    markersize=8, markeredgecolor="black")  # fmt: skip
    ax.plot([], [], "o", color="0.4", label="knee")
    ax.plot([], [], "s", color="0.4", markeredgecolor="black",
            label="the paper's route (radar areas forbidden)")  # fmt: skip
    ax.set_xlabel("route length (km)")
    ax.set_ylabel("detection probability")
    ax.set_title("the exact fronts of the paper's scenarios", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)


def front_section(report: Any) -> list[dict[str, Any]]:
    """Section 13 of the reproduction: the exact fronts of the paper's scenarios, and where the
    paper's forbid-mode route lies on them. Returns the rows it reports."""
    rows = front_rows()
    report.add("## 13. Beyond the paper: the exact front of length against detection", "")
    report.add(
        "**Paper:** the radar areas (P > 10 %) are forbidden; inside the rest, the route is the "
        "shortest. How much longer a UAV must fly to be detected less is not asked.",
        "",
        "Each scenario of the paper's tables, with its radar areas open "
        '(`[threat] mode = "risk"`, docs/guide/risk.md): its exact front '
        "(`antroute.api.front.pareto`, every non-dominated (length, detection) route of "
        "`optimal`'s 16-heading lattice, turn limit included), each route's detection "
        "probability measured by the independent checker (each radar scanning every 10 s, "
        "P = C / d^4 per scan). **Knee**: the front's point farthest above the chord between "
        "its ends. **Paper's route**: the shortest route outside every radar area (forbid "
        "mode), measured the same way; **same length**: the front's least-detected route at "
        "most as long as the paper's. Times are the front search's, one run (the front is "
        "exact: it does not vary with a seed).",
        "",
    )
    table = []
    for row in rows:
        r, forbid, same = row["report"], row["forbid"], row["same_length"]
        front = r["front"]
        knee = front[r["knee"]] if r["knee"] is not None else None

        def point(p: dict[str, Any] | None) -> str:
            return "-" if p is None else f"{p['length_km']:.2f} km, {_p(p['detection'])}"

        table.append([
            f"`{row['scenario']}`", row["table"], len(front), r["labels"],
            f"{r['elapsed_ms']:.0f}", point(front[0] if front else None), point(knee),
            point(front[-1] if front else None), point(forbid),
            "-" if same is None else _p(same["detection"]),
        ])  # fmt: skip
    report.table(["scenario", "paper", "front routes", "labels", "time ms", "shortest",
                  "knee", "least risk", "paper's route", "same length: detection"],
                 table)  # fmt: skip
    report.figure("fig-fronts.png", lambda ax: draw_fronts(ax, rows), size=(8, 5.5))
    report.add("**Where the paper's route lies:** "
               + " ".join(where_the_paper_route_lies(row) for row in rows), "")  # fmt: skip
    report.add(verdict(rows), "")
    return rows


def verdict(rows: list[dict[str, Any]]) -> str:
    """The section's verdict: on how many of the maps with radars the paper's route is off the
    front, by how much a route of its length is detected less, and how much longer the
    least-risk route is."""
    threat = [r for r in rows if r["forbid"] is not None and r["report"]["front"][0]["detection"]]
    off = [r for r in threat if r["same_length"]["detection"] < r["forbid"]["detection"]]
    saved = [1 - r["same_length"]["detection"] / r["forbid"]["detection"] for r in off]
    longer = [r["report"]["front"][-1]["length_km"] / r["forbid"]["length_km"] - 1 for r in threat]
    text = (f"**Verdict:** beyond the paper (it makes no claim here): on {len(off)} of the "
            f"{len(threat)} maps with radars the paper's route is off the front")  # fmt: skip
    if saved:
        text += (f", a front route of at most its length being detected "
                 f"{100 * min(saved):.1f} to {100 * max(saved):.1f} % less")  # fmt: skip
    if longer:
        text += (f"; the least-risk routes are {100 * min(longer):.0f} to "
                 f"{100 * max(longer):.0f} % longer than the paper's")  # fmt: skip
    return text + "."
