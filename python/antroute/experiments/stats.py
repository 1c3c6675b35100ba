"""Summary statistics for repeated runs: mean, sample standard deviation and a 95 % confidence
interval of the mean from Student's t distribution, given only from :data:`MIN_RUNS_FOR_INTERVAL`
runs on, always printed with its n, and clipped at a bound the quantity cannot pass."""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from typing import Any

# two-sided 97.5 % quantiles of Student's t for 1..30 degrees of freedom
_T975 = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
]  # fmt: skip

#: Fewer runs than this get no interval: with n = 2 the t quantile is 12.7 and the interval
#: spans the sd's own uncertainty more than the mean's; from 5 runs (t = 2.78) it says something.
MIN_RUNS_FOR_INTERVAL = 5


def t975(df: int) -> float:
    """The 97.5 % quantile of Student's t with ``df`` degrees of freedom (normal beyond 30)."""
    if df < 1:
        return math.nan
    return _T975[df - 1] if df <= 30 else 1.96 + 2.4 / df


def summarize(values: Iterable[float], *, lower: float | None = None) -> dict[str, Any]:
    """``n``, ``mean``, ``sd``, ``ci_low``, ``ci_high``, ``min``, ``median``, ``max`` of values.

    The interval is the mean's 95 % Student-t interval. Below :data:`MIN_RUNS_FOR_INTERVAL`
    values ``ci_low`` and ``ci_high`` are ``None``. ``lower`` is a bound the quantity cannot go
    below (0 for lengths, step counts and times): the interval's lower end is clipped there, so
    that it holds only possible means. Clipping keeps the interval's coverage (the true mean
    lies above the bound anyway); ``ci_clipped`` says whether it happened. Signed quantities,
    such as a gap to the lattice optimum (negative for planners that leave the lattice), take
    no bound.

    Examples
    --------
    >>> s = summarize([1.0, 2.0, 3.0, 4.0, 5.0])
    >>> s["mean"], round(s["sd"], 3), round(s["ci_low"], 3), round(s["ci_high"], 3)
    (3.0, 1.581, 1.037, 4.963)
    >>> summarize([0.0, 0.0, 0.0, 0.0, 5.0], lower=0.0)["ci_low"]
    0.0
    >>> summarize([1.0, 2.0])["ci_low"] is None
    True
    """
    v = [float(x) for x in values]
    n = len(v)
    if n == 0:
        return {"n": 0}
    mean = statistics.fmean(v)
    sd = statistics.stdev(v) if n > 1 else 0.0
    low = high = None
    clipped = False
    if n >= MIN_RUNS_FOR_INTERVAL:
        half = t975(n - 1) * sd / math.sqrt(n)
        low, high = mean - half, mean + half
        if lower is not None and low < lower:
            low, clipped = lower, True
    return {
        "n": n,
        "mean": mean,
        "sd": sd,
        "ci_low": low,
        "ci_high": high,
        "ci_clipped": clipped,
        "min": min(v),
        "median": statistics.median(v),
        "max": max(v),
    }


def fmt(
    s: dict[str, Any], digits: int = 2, scale: float = 1.0, unit: str = "", why: bool = True
) -> str:
    """The summary as text: ``mean ± sd [95 % CI low, high] UNIT, n = N``.

    Below :data:`MIN_RUNS_FOR_INTERVAL` runs the interval is left out and the text says why
    (``why=False``: only ``(n = N)``, for a table whose caption says it once). The unit follows
    the figures it belongs to, never the count.

    Examples
    --------
    >>> fmt(summarize([110.0, 112.0, 116.0, 118.0, 120.0]))
    '115.20 ± 4.15 [95 % CI 110.05, 120.35], n = 5'
    >>> fmt(summarize([103.3, 129.4]))
    '116.35 ± 18.46 (n = 2: too few runs for an interval)'
    >>> fmt(summarize([0.5]), 1)
    '0.5 (n = 1: too few runs for an interval)'
    >>> fmt(summarize([110.0, 112.0, 116.0, 118.0, 120.0]), unit=" km")
    '115.20 ± 4.15 [95 % CI 110.05, 120.35] km, n = 5'
    >>> fmt(summarize([103.3, 129.4]), unit=" km", why=False)
    '116.35 ± 18.46 km (n = 2)'
    """
    n = s.get("n")
    if not n:
        return "-"
    m = s["mean"] * scale
    few = f"(n = {n}: too few runs for an interval)" if why else f"(n = {n})"
    if n == 1:
        return f"{m:.{digits}f}{unit} {few}"
    sd = s["sd"] * scale
    if s.get("ci_low") is None or n < MIN_RUNS_FOR_INTERVAL:
        return f"{m:.{digits}f} ± {sd:.{digits}f}{unit} {few}"
    lo, hi = s["ci_low"] * scale, s["ci_high"] * scale
    return (
        f"{m:.{digits}f} ± {sd:.{digits}f} [95 % CI {lo:.{digits}f}, {hi:.{digits}f}]{unit}, "
        f"n = {n}"
    )
