"""Summary statistics for repeated runs: mean, sample standard deviation and a 95 % confidence
interval of the mean from Student's t distribution."""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable

# two-sided 97.5 % quantiles of Student's t for 1..30 degrees of freedom
_T975 = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
]  # fmt: skip


def t975(df: int) -> float:
    """The 97.5 % quantile of Student's t with ``df`` degrees of freedom (normal beyond 30)."""
    if df < 1:
        return math.nan
    return _T975[df - 1] if df <= 30 else 1.96 + 2.4 / df


def summarize(values: Iterable[float]) -> dict[str, float]:
    """``n``, ``mean``, ``sd``, ``ci_low``, ``ci_high``, ``min``, ``median``, ``max`` of values.

    Examples
    --------
    >>> s = summarize([1.0, 2.0, 3.0])
    >>> s["mean"], s["sd"], round(s["ci_high"], 3)
    (2.0, 1.0, 4.484)
    """
    v = [float(x) for x in values]
    n = len(v)
    if n == 0:
        return {"n": 0}
    mean = statistics.fmean(v)
    sd = statistics.stdev(v) if n > 1 else 0.0
    half = t975(n - 1) * sd / math.sqrt(n) if n > 1 else math.nan
    return {
        "n": n,
        "mean": mean,
        "sd": sd,
        "ci_low": mean - half,
        "ci_high": mean + half,
        "min": min(v),
        "median": statistics.median(v),
        "max": max(v),
    }


def fmt(s: dict[str, float], digits: int = 2, scale: float = 1.0) -> str:
    """``mean ± sd [ci_low, ci_high]`` as text."""
    if not s.get("n"):
        return "-"
    m, sd = s["mean"] * scale, s["sd"] * scale
    if s["n"] == 1:
        return f"{m:.{digits}f}"
    lo, hi = s["ci_low"] * scale, s["ci_high"] * scale
    return f"{m:.{digits}f} ± {sd:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"
