"""The one planner registry: the bindings, the CLI's help and `compare` read it, and every
iterative planner reports to the progress callback."""

import subprocess
import sys

import pytest

import antroute
from antroute import _core
from antroute.experiments import compare


def test_the_bindings_list_every_planner_once_with_what_it_promises():
    names = [name for name, _, _, _ in _core.PLANNER_INFO]
    assert names == _core.PLANNERS == antroute.PLANNERS
    seeded = {name for name, _, is_seeded, _ in _core.PLANNER_INFO if is_seeded}
    assert seeded == {"aco", "rrt", "rrt-star"}
    # compare seeds OMPL's baselines too (the Python package's registry adds them)
    assert seeded | set(antroute.api.OMPL_PLANNERS) == compare.STOCHASTIC
    guarantees = {name: guarantee for name, _, _, guarantee in _core.PLANNER_INFO}
    assert guarantees == {
        "aco": "feasible",
        "optimal": "feasible",
        "astar": "clear_of_threats",
        "theta-star": "clear_of_threats",
        "hybrid-astar": "feasible",
        "rrt": "clear_of_threats",
        "rrt-star": "clear_of_threats",
    }


def test_plan_help_lists_every_planner_with_its_summary():
    out = subprocess.run(
        [sys.executable, "-m", "antroute.cli", "plan", "--help"], capture_output=True, text=True
    )
    assert out.returncode == 0
    # argparse wraps lines (also after hyphens): compared without whitespace
    text = "".join(out.stdout.split())
    for name, summary, _, _ in _core.PLANNER_INFO:
        assert "".join(f"{name}: {summary}".split()) in text


@pytest.mark.parametrize(
    ("planner", "params", "total"),
    [("rrt-star", {"iterations": 40_000}, 40), ("aco", {"iterations": 20_000}, 20_000)],
)
def test_an_iterative_planner_reports_progress_and_stops_when_the_callback_raises(
    planner, params, total
):
    seen = []

    def progress(iteration, of, best):
        seen.append((iteration, of))
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        antroute.plan("paper-four-threats", planner, seed=1, progress=progress, **params)
    # stopped at its first report, long before its last round
    assert len(seen) == 1
    assert seen[0][1] == total and seen[0][0] < total
