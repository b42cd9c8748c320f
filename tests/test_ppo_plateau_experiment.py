"""experiments/ppo_plateau.py's reading of a learning curve: binning and where it flattens, on
constructed curves whose answer is known."""

import numpy as np
import pytest

from experiments import ppo_plateau as pp


def test_binned_takes_the_median_of_each_bin_and_skips_empty_bins():
    steps = np.array([10, 50, 90, 150, 350, 399])
    ends, medians = pp.binned(steps, [1.0, 3.0, -1e4, 5.0, 7.0, 9.0], width=100)  # one catastrophic episode
    np.testing.assert_array_equal(ends, [100, 200, 400])
    np.testing.assert_array_equal(medians, [1.0, 5.0, 8.0])


def test_a_saturating_curve_reaches_95_percent_where_the_exponential_does():
    ends = np.arange(1, 21) * 100_000.0
    tau = 200_000.0
    means = -100.0 + 100.0 * (1 - np.exp(-ends / tau))  # rises from about -39 to about 0
    p = pp.plateau(ends, means)
    assert p["final"] == pytest.approx(means[-2:].mean())
    rise = p["final"] - p["start"]
    # the first bin end from which the curve stays above start + 95 % of the rise
    for share in (0.95, 0.99):
        expected = ends[np.flatnonzero((means - p["start"]) / rise >= share)[0]]
        assert p["reached_at"][share] == expected
    assert 400_000 < p["reached_at"][0.95] < p["reached_at"][0.99] < 1_200_000
    at_half = -100.0 * np.exp(-1_000_000 / tau)  # the curve at 1M (a bin end)
    assert p["late_gain"] == pytest.approx((p["final"] - at_half) / rise, rel=1e-9)
    assert 0 < p["late_gain"] < 0.02  # about flat after 1M


def test_a_linear_curve_has_not_flattened():
    ends = np.arange(1, 21) * 100_000.0
    p = pp.plateau(ends, ends / 1e6)  # still rising at the same rate
    assert p["reached_at"][0.95] >= 1_900_000
    assert p["late_gain"] == pytest.approx(0.47, abs=0.05)


def test_a_curve_that_dips_back_below_95_percent_is_reached_only_after_the_dip():
    ends = np.arange(1, 11) * 100.0
    means = np.array([0.0, 1.0, 1.0, 0.5, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    assert pp.plateau(ends, means)["reached_at"][0.95] == 500.0


def test_a_falling_curve_is_read_the_same_way_and_a_flat_one_is_reached_at_once():
    ends = np.arange(1, 11) * 100.0
    falling = pp.plateau(ends, 10.0 - np.minimum(ends, 300.0) / 100.0)  # 9, 8, 7, 7, ...
    assert falling["reached_at"] == {0.95: 300.0, 0.99: 300.0} and falling["late_gain"] == 0.0
    flat = pp.plateau(ends, np.ones(10))
    assert flat == {"start": 1.0, "final": 1.0, "reached_at": {0.95: 100.0, 0.99: 100.0}, "late_gain": 0.0}
