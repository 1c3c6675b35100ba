"""The reproduction report's section on risk: each threat scenario of the paper's tables with
its exact front, drawn with the paper's forbid-mode route on it, and a sentence on where that
route lies; every figure the same as a direct `antroute.pareto` call gives."""

import re

import pytest

import antroute
from antroute.experiments.reproduce_front import front_section
from antroute.experiments.reproduce_report import THREAT_PRESETS, Report


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    out = tmp_path_factory.mktemp("rep")
    report = Report(out)
    front_section(report)
    return out, "\n".join(report.lines)


def shown(p):
    return f"{p['length_km']:.2f} km, {p['detection'] + 0.0:.4f}"


def test_the_section_and_its_figure_are_in_the_report(section):
    out, text = section
    assert "## 13. Beyond the paper: the exact front of length against detection" in text
    assert "![fig-fronts.png](fig-fronts.png)" in text
    assert (out / "fig-fronts.png").stat().st_size > 10_000


@pytest.mark.parametrize(("name", "table"), THREAT_PRESETS)
def test_each_scenarios_row_and_sentence_are_a_direct_pareto_calls(section, name, table):
    _, text = section
    direct = antroute.pareto(name)
    front, forbid = direct["front"], direct["forbid_route"]
    row = next(line for line in text.splitlines() if line.startswith(f"| `{name}` |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    same = antroute.budget_point(direct, max_length_km=forbid["length_km"] * (1 + 1e-9))
    assert cells[1] == table
    assert int(cells[2]) == len(front) and int(cells[3]) == direct["labels"]
    assert cells[5] == shown(front[0]) and cells[6] == shown(front[direct["knee"]])
    assert cells[7] == shown(front[-1]) and cells[8] == shown(forbid)
    assert cells[9] == f"{same['detection']:.4f}"
    # the sentence: the paper's route, the front's route of its length, the least-risk route
    sentence = re.search(rf"`{name}` \({re.escape(table)}\): (.+?) on the paper's route\.", text)
    assert sentence is not None
    said = sentence.group(1)
    assert f"{forbid['length_km']:.2f} km long and detected with probability " \
           f"{forbid['detection']:.4f}" in said  # fmt: skip
    saved = 1 - same["detection"] / forbid["detection"]
    assert saved > 0  # on every paper scenario the front's route of that length is less seen
    assert f"detected with {same['detection']:.4f}, {100 * saved:.1f} % less" in said
    added = front[-1]["length_km"] - forbid["length_km"]
    assert f"is {front[-1]['length_km']:.2f} km long: {added:+.2f} km" in said
