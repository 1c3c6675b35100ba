"""`antroute.experiments.compare.compare`'s hooks for callers that run its plans their own way
(`antroute serve`): `check` sees each planner's resolved parameters before any run, `runner`
plans the runs in their order, and `keep_results` keeps the whole results."""

import pytest

import antroute
from antroute import api
from antroute.experiments.compare import PlannedRun, compare, plan_in_turn


def test_the_runner_is_given_every_run_in_order_and_their_number():
    asked = []

    def runner(scenario, runs, total):
        runs = list(runs)
        asked.append((scenario.name, runs, total))
        return plan_in_turn(scenario, iter(runs), total)

    params = {"aco": {"ants": 4, "iterations": 2}}
    c = compare("paper-four-threats", ["aco", "optimal"], seeds=2, parameters=params, runner=runner)
    assert asked == [
        (
            "paper-four-threats",
            [
                PlannedRun("aco", 0, {"ants": 4, "iterations": 2}),
                PlannedRun("aco", 1, {"ants": 4, "iterations": 2}),
                PlannedRun("optimal", 0, {}),
            ],
            3,
        )
    ]
    assert [(s.planner, [r.seed for r in s.runs]) for s in c.summaries] == [
        ("aco", [0, 1]),
        ("optimal", [0]),
    ]


def test_a_check_that_refuses_stops_the_comparison_before_any_run():
    seen = []

    def check(planner, resolved):
        seen.append((planner, resolved.get("ants")))
        if planner == "aco":
            raise antroute.ParameterError("aco: too many ants for this caller")

    def runner(scenario, runs, total):
        raise AssertionError("no run may start")

    with pytest.raises(antroute.ParameterError, match="too many ants for this caller"):
        compare("paper-four-threats", ["optimal", "aco"], seeds=1, check=check, runner=runner)
    assert seen == [("optimal", None), ("aco", api.resolve_parameters("aco")["ants"])]


def test_keep_results_keeps_the_runners_results_and_their_representative():
    made = []

    def runner(scenario, runs, total):
        for r in runs:
            made.append(antroute.plan(scenario, r.planner, seed=r.seed, certify=True))
            yield made[-1]

    c = compare("paper-four-threats", ["aco"], seeds=3, runner=runner, keep_results=True)
    aco = c.summaries[0]
    assert aco.runs.results == made
    assert aco.representative() is made[aco.runs.median_found()]
    assert c.optimal_length_km == made[-1].optimal_length_km
