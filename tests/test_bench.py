"""`antroute bench --quick`: every planner and size measured, and the colony's work grows
linearly with ants and iterations (step counts are deterministic, so this is not a timed test)."""

import subprocess
import sys


def test_bench_quick_table_and_linear_growth(tmp_path):
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "bench", "--quick", "--out", tmp_path / "b.md"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    text = (tmp_path / "b.md").read_text()
    assert text.startswith("# Benchmarks") and "cores" in text
    for planner in ("aco 100 x 100", "optimal", "astar", "aco (paper budget)"):
        assert f"| {planner} |" in text
    ratios = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 6 and cells[0] in ("ants", "iterations") and cells[5] != "-":
            ratios.setdefault(cells[0], []).append(float(cells[5]))
    assert len(ratios["ants"]) == 2 and len(ratios["iterations"]) == 2
    for values in ratios.values():
        assert all(1.6 < r < 2.4 for r in values), ratios
    # the fit of time against steps is reported for both
    for name in ("ants", "iterations"):
        assert any(line.startswith(f"- {name}: ") and "ms per million steps" in line
                   for line in text.splitlines())  # fmt: skip
