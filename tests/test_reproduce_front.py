"""The reproduction report's section on risk: each threat scenario of the paper's tables with
its exact front, drawn with the paper's forbid-mode route on it, and a sentence on where that
route lies; every figure the same as a direct `antroute.pareto` call gives."""

import re

import pytest

import antroute
from antroute.experiments.reproduce_front import FRONT_PRESETS, front_section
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


@pytest.mark.parametrize(("name", "table"), FRONT_PRESETS)
def test_each_scenarios_row_and_sentence_are_a_direct_pareto_calls(section, name, table):
    _, text = section
    direct = antroute.pareto(name)
    front, forbid, knee = direct["front"], direct["forbid_route"], direct["knee"]
    row = next(line for line in text.splitlines() if line.startswith(f"| `{name}` |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    same = antroute.budget_point(direct, max_length_km=forbid["length_km"] * (1 + 1e-9))
    assert cells[1] == table
    assert int(cells[2]) == len(front) and int(cells[3]) == direct["labels"]
    assert cells[5] == shown(front[0]) and cells[7] == shown(front[-1])
    assert cells[6] == ("-" if knee is None else shown(front[knee]))
    assert cells[8] == shown(forbid) and cells[9] == f"{same['detection'] + 0.0:.4f}"
    # the sentence: the paper's route, the front's route of its length, the least-risk route
    sentence = re.search(rf"`{name}` \({re.escape(table)}\): (.+?route\.)", text)
    assert sentence is not None
    said = sentence.group(1)
    assert f"{forbid['length_km']:.2f} km long and detected with probability " \
           f"{forbid['detection'] + 0.0:.4f}" in said  # fmt: skip
    if same is front[-1]:
        assert said.endswith("; it is also the front's least-risk route.")
    else:
        added = front[-1]["length_km"] - forbid["length_km"]
        assert f"is {front[-1]['length_km']:.2f} km long: {added:+.2f} km" in said
    if same["detection"] >= forbid["detection"]:
        assert "it lies on the front: no route of at most its length is detected less" in said
    else:
        saved = 1 - same["detection"] / forbid["detection"]
        assert f"detected with {same['detection']:.4f}, {100 * saved:.1f} % less" in said


def test_the_papers_route_is_dominated_with_radars_and_on_the_front_without(section):
    for name, _ in THREAT_PRESETS:
        direct = antroute.pareto(name)
        forbid = direct["forbid_route"]
        same = antroute.budget_point(direct, max_length_km=forbid["length_km"] * (1 + 1e-9))
        assert same["detection"] < forbid["detection"], name
    assert "it lies on the front" in section[1]  # the threat-free map's: nothing to detect
