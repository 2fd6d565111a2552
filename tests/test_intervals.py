"""The benchmarks' 95 % intervals: Wilson's for success rates, the order-statistic one for medians."""

from __future__ import annotations

from math import comb

import numpy as np
import pytest

from tasktune.bench.intervals import mean_interval, median_interval, rate_cell, rate_interval, rate_text


def test_wilson_interval_of_a_rate_including_the_edges():
    low, high = rate_interval(19, 20)
    p, n, z = 0.95, 20, 1.959964
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)  # Wilson's score interval, written out
    half = z / (1 + z * z / n) * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    assert (low, high) == (centre - half, centre + half) or np.allclose((low, high), (centre - half, centre + half))
    assert rate_interval(20, 20)[1] == 1.0 and rate_interval(20, 20)[0] > 0.8  # never collapses to [100, 100]
    assert rate_text(0, 20).startswith("0 % [0, ")


def test_the_median_interval_is_the_order_statistics_with_95_percent_coverage():
    rng = np.random.default_rng(3)
    values = rng.integers(1, 60, size=20).astype(float)
    low, high = median_interval(values)
    ordered = np.sort(values)
    # the widest symmetric pair of order statistics (k, n+1-k) whose binomial coverage is still >= 95 %
    k = max(j for j in range(1, 11) if sum(comb(20, i) for i in range(j, 21 - j)) / 2 ** 20 >= 0.95)
    assert (low, high) == (ordered[k - 1], ordered[20 - k])
    assert median_interval([3.0, 5.0, 4.0]) == (3.0, 5.0)  # too few values for 95 %: their range


def test_a_measured_rate_carries_its_wilson_interval_only_where_its_trials_are_known():
    z = 1.959964
    assert rate_cell(1.0, 200) == f"100 % [{100 * 200 / (200 + z * z):.0f}, 100]"  # Wilson's bound at 200 of 200
    assert rate_cell(0.83, 100) == "83 % [74, 89]"
    assert rate_cell(0.948, None) == "94.8 %"  # a row measured before the trials were kept: the rate alone


def test_the_mean_interval_is_a_seeded_bootstrap_around_the_mean():
    """The same counts give the same interval (a table re-rendered from its CSV does not change); it holds
    the mean, widens with the spread, and is the value itself when every process took as long."""
    rng = np.random.default_rng(3)
    tight, wide = rng.normal(20, 1, 20), rng.normal(20, 10, 20)
    low, high = mean_interval(wide)
    assert (low, high) == mean_interval(wide) and low < wide.mean() < high
    assert high - low > 5 * np.subtract(*mean_interval(tight)[::-1])
    # a normal sample's interval is about the t interval, mean +- 2.09 s / sqrt(20)
    assert high - low == pytest.approx(2 * 2.09 * wide.std(ddof=1) / np.sqrt(20), rel=0.25)
    assert mean_interval([200.0] * 20) == (200.0, 200.0)
