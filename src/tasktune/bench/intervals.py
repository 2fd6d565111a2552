"""95 % intervals for the benchmarks' figures, so that a reader sees how far 20 processes pin them:
Wilson's interval for a success rate (sound at 0 % and 100 %, where the normal one collapses), the
distribution-free order-statistic interval for a median (exact, no resampling), and a seeded percentile
bootstrap for a mean (no exact interval exists for a mean of capped, skewed counts)."""

from __future__ import annotations

from typing import Any, Sequence

LEVEL = 0.95


def rate_interval(successes: int, trials: int) -> tuple[float, float]:
    """Wilson's 95 % interval of a success rate, as fractions."""
    from scipy import stats  # here: the CLI's start-up stays light

    ci = stats.binomtest(successes, trials).proportion_ci(confidence_level=LEVEL, method="wilson")
    return float(ci.low), float(ci.high)


def median_interval(values: Sequence[float]) -> tuple[float, float]:
    """The 95 % interval of the median from the order statistics (binomial coverage); with a handful of
    values it widens to their range or beyond (then the smallest and largest are given)."""
    from scipy import stats

    ci = stats.quantile_test(values, p=0.5).confidence_interval(LEVEL)
    low = min(values) if not ci.low > float("-inf") else float(ci.low)
    high = max(values) if not ci.high < float("inf") else float(ci.high)
    return low, high


BOOTSTRAP_SEED = 0  # the same resamples every time: a table re-rendered from its CSV is the same table
BOOTSTRAP_RESAMPLES = 9999


def mean_interval(values: Sequence[float]) -> tuple[float, float]:
    """The 95 % percentile-bootstrap interval of the mean; equal values have their value for both ends."""
    import numpy as np
    from scipy import stats

    data = np.asarray(values, dtype=float)
    if np.ptp(data) == 0:
        return float(data[0]), float(data[0])
    ci = stats.bootstrap((data,), np.mean, confidence_level=LEVEL, n_resamples=BOOTSTRAP_RESAMPLES,
                         method="percentile", rng=np.random.default_rng(BOOTSTRAP_SEED)).confidence_interval
    return float(ci.low), float(ci.high)


def percent(rate: float) -> str:
    """'94.8 %', '100 %': one decimal at most, so that a rate just under a goal never reads as the goal."""
    return f"{round(100 * rate, 1):g} %"


def number(value: float | None) -> str:
    """'4', '2.5'; '-' where nothing was measured."""
    return "-" if value is None else f"{value:g}"


def rate_cell(rate: float, trials: int | None) -> str:
    """A measured success rate, with its Wilson interval where the number of trials is known ('100 % [98, 100]')."""
    if not trials:
        return percent(rate)
    low, high = rate_interval(round(rate * trials), trials)
    return f"{percent(rate)} [{100 * low:.0f}, {100 * high:.0f}]"


def rate_text(successes: int, trials: int) -> str:
    """'95 % [76, 99]'."""
    low, high = rate_interval(successes, trials)
    return f"{100 * successes / trials:.0f} % [{100 * low:.0f}, {100 * high:.0f}]"


def median_text(values: Sequence[float]) -> str:
    """'[4, 10]'."""
    low, high = median_interval(values)
    return f"[{low:g}, {high:g}]"


def spread_text(figure: dict | None, scale: float = 1.0, unit: str = "") -> str:
    """'99 % [97, 100]': a figure over seeds ({median, min, max}, as bench seeds keeps it), scaled."""
    if figure is None:
        return "-"
    median, low, high = (scale * figure[k] for k in ("median", "min", "max"))
    return f"{median:.3g}{unit} [{low:.3g}, {high:.3g}]"


def steps_text(figure: dict, budget: int) -> str:
    """'15,000 [12,500, > 30,000]': learning steps over seeds, a seed that never got there beyond its budget."""
    def text(v: float) -> str:
        return f"> {budget:,}" if v > budget else f"{v:,.0f}"
    return f"{text(figure['median'])} [{text(figure['min'])}, {text(figure['max'])}]"


def time_spread(seconds: list[float | None]) -> dict[str, Any]:
    """A time over seeds where a seed may never have got there (None): ranked after every time, so the
    median and the max say "not reached" when that seed is the median or the worst."""
    ranked = sorted(seconds, key=lambda v: (v is None, v or 0.0))
    middle = len(ranked) // 2
    if len(ranked) % 2:
        median = ranked[middle]
    else:
        pair = ranked[middle - 1:middle + 1]
        median = None if None in pair else (pair[0] + pair[1]) / 2
    return {"values": list(seconds), "median": median, "min": ranked[0], "max": ranked[-1]}


def time_text(figure: dict | None) -> str:
    """'37.2 [35, not reached]': a time over seeds in minutes (time_spread's), a seed that never got there
    'not reached'."""
    if figure is None:
        return "-"
    def text(v: float | None) -> str:
        return "not reached" if v is None else f"{v / 60:.3g}"
    return f"{text(figure['median'])} [{text(figure['min'])}, {text(figure['max'])}]"
