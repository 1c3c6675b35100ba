"""World updates from Python: Scenario.with_radar / without_radar / with_no_fly / without_no_fly
give a new scenario that plans exactly as the same scenario loaded afresh, share the old one's
world (the first plan skips the set-up), and refuse a change the loader would refuse."""

import pytest

import antroute


def comparable(r):
    d = r.to_dict()
    for key in ("elapsed_ms", "threads", "seed"):
        d.pop(key, None)
    return d


def plans(scenario):
    return [
        comparable(antroute.plan(scenario, "aco", seed=3, ants=10, iterations=10)),
        comparable(antroute.plan(scenario, "optimal", seed=0)),
    ]


def fresh(scenario):
    return antroute.Scenario.from_json(scenario.to_json(), scenario.source)


def test_an_updated_scenario_plans_as_a_fresh_one_and_shares_the_world():
    base = antroute.load_scenario("paper-four-threats")
    assert not base.world_ready
    first = plans(base)
    assert base.world_ready
    added = base.with_radar((1.0, 3.0), 2.0, name="new")
    assert added.world_ready  # derived from the old world by the update
    assert "radars=5" in repr(added) and "radars=4" in repr(base)
    assert plans(added) == plans(fresh(added))
    assert plans(added) != first
    zoned = added.with_no_fly([(6.5, 9.5), (8.5, 9.5), (8.5, 11.5), (6.5, 11.5)])
    assert zoned.world_ready
    assert plans(zoned) == plans(fresh(zoned))
    assert plans(zoned) != plans(added)
    back = zoned.without_no_fly(0).without_radar(4)
    assert back == base
    assert plans(back) == first
    # the old scenario is untouched
    assert plans(base) == first


def test_an_update_before_any_plan_changes_the_scenario_alone():
    base = antroute.load_scenario("paper-four-threats")
    added = base.with_radar((1.0, 3.0), 2.0)
    assert not added.world_ready
    assert plans(added) == plans(fresh(added))


@pytest.mark.parametrize("planned", [False, True])
def test_a_change_the_loader_refuses_is_refused_with_its_message(planned):
    base = antroute.load_scenario("paper-four-threats")
    if planned:
        antroute.plan(base, "optimal", seed=0)
    with pytest.raises(antroute.ScenarioError, match=r"radar\[4\]\.radius.*positive finite"):
        base.with_radar((1.0, 3.0), -1.0)
    with pytest.raises(
        antroute.ScenarioError,
        match=r"radar\[7\]: there is no radar 7: the scenario has 4, numbered 0 to 3",
    ):
        base.without_radar(7)
    with pytest.raises(
        antroute.ScenarioError,
        match=r"no_fly\[0\]: there is no no-fly zone 0: the scenario has none",
    ):
        base.without_no_fly(0)
    with pytest.raises(antroute.ScenarioError, match=r"no_fly\[0\]"):
        base.with_no_fly([(0.0, 0.0), (1.0, 1.0)])
    with pytest.raises(
        antroute.ScenarioError,
        match=r"radar\[-1\]: there is no radar -1: the scenario has 4, numbered 0 to 3",
    ):
        base.without_radar(-1)


def test_places_may_be_lists_or_tuples():
    s = antroute.load_scenario("paper-four-threats")
    a = s.with_radar([2, 3], 3.0).with_no_fly([[0, -8], [2, -8], [2, -6]])
    b = s.with_radar((2, 3), 3.0).with_no_fly([(0, -8), (2, -8), (2, -6)])
    assert a == b
    r = antroute.plan(a, "optimal")
    assert r.feasible and r.no_fly_violations == 0
