"""Summary statistics as the tables print them: n beside every interval, no interval below
five runs, and intervals of non-negative quantities that stay at or above 0."""

import math

import pytest

from antroute.experiments.stats import MIN_RUNS_FOR_INTERVAL, fmt, summarize


def test_two_runs_get_no_interval_and_say_why():
    # the sweep of the issue: 2 seeds printed `116.35 +- 18.46 [-49.50, 282.19]`
    s = summarize([103.3, 129.4], lower=0.0)
    assert s["ci_low"] is None and s["ci_high"] is None
    assert fmt(s) == "116.35 ± 18.46 (n = 2: too few runs for an interval)"
    assert fmt(summarize([103.3, 129.4])) == "116.35 ± 18.46 (n = 2: too few runs for an interval)"


def test_one_run_and_none():
    assert fmt(summarize([0.5])) == "0.50 (n = 1: too few runs for an interval)"
    assert fmt(summarize([])) == "-"


def test_interval_from_five_runs_on_with_n_beside_it():
    assert MIN_RUNS_FOR_INTERVAL == 5
    assert (
        fmt(summarize([1.0, 2.0, 3.0, 4.0])) == "2.50 ± 1.29 (n = 4: too few runs for an interval)"
    )
    assert fmt(summarize([110.0, 112.0, 116.0, 118.0, 120.0])) == (
        "115.20 ± 4.15 [95 % CI 110.05, 120.35], n = 5"
    )


def test_twenty_runs_use_t_with_19_degrees_of_freedom():
    values = [100.0 + k for k in range(20)]
    s = summarize(values)
    half = 2.093 * s["sd"] / math.sqrt(20)
    assert s["ci_low"] == pytest.approx(109.5 - half)
    assert fmt(s, 1) == "109.5 ± 5.9 [95 % CI 106.7, 112.3], n = 20"


def test_non_negative_quantity_is_clipped_at_zero():
    gaps = [0.0, 0.0, 0.0, 0.0, 0.05]
    unbounded = summarize(gaps)
    assert unbounded["ci_low"] < 0 and not unbounded["ci_clipped"]
    s = summarize(gaps, lower=0.0)
    assert s["ci_low"] == 0.0 and s["ci_clipped"]
    assert s["ci_high"] == unbounded["ci_high"]
    assert fmt(s, 2, 100.0) == "1.00 ± 2.24 [95 % CI 0.00, 3.78], n = 5"
    assert fmt(unbounded, 2, 100.0) == "1.00 ± 2.24 [95 % CI -1.78, 3.78], n = 5"


def test_bound_above_the_interval_changes_nothing():
    s = summarize([110.0, 112.0, 116.0, 118.0, 120.0], lower=0.0)
    assert not s["ci_clipped"]
    assert fmt(s) == "115.20 ± 4.15 [95 % CI 110.05, 120.35], n = 5"


def test_steps_with_no_decimals():
    s = summarize([525135, 498000, 510500, 530020, 515000], lower=0.0)
    assert fmt(s, 0) == "515731 ± 12599 [95 % CI 500090, 531372], n = 5"
