"""The statistics every verdict rests on (``src.measures.stats``), against hand computations:
the t-interval with its table quantiles, the paired differences and the two sides of 0."""
import math

import pytest

from src.measures import stats as S

# Student's t, 0.975 quantile, from a printed table: 1 and 2 degrees of freedom.
T_1, T_2 = 12.7062, 4.3027


def test_the_t_interval_of_three_values_by_hand():
    """[1, 2, 3]: mean 2, sample sd 1, half-width t_{0.975, 2} / sqrt(3) = 4.3027 / 1.7321 = 2.484
    (1.96 instead of the t quantile would give 1.132)."""
    m, lo, hi, k = S.interval([1.0, 2.0, 3.0])
    assert (m, k) == (2.0, 3)
    assert hi - m == pytest.approx(T_2 / math.sqrt(3), abs=1e-4) == pytest.approx(2.484, abs=1e-3)
    assert m - lo == pytest.approx(2.484, abs=1e-3)
    assert S.fmt([1.0, 2.0, 3.0]) == "2.000 [-0.484, 4.484]"


def test_the_t_interval_of_two_values_by_hand():
    """[0, 2]: mean 1, sd sqrt(2), half-width t_{0.975, 1} * sqrt(2) / sqrt(2) = 12.706."""
    m, lo, hi, k = S.interval([0.0, 2.0])
    assert (m, k) == (1.0, 2)
    assert (lo, hi) == (pytest.approx(1 - T_1, abs=1e-3), pytest.approx(1 + T_1, abs=1e-3))


def test_interval_keeps_only_finite_values_and_says_when_it_has_none():
    assert S.interval([1.0, None, 2.0, float("nan"), 3.0, float("inf")])[1:] == S.interval([1.0, 2.0, 3.0])[1:]
    m, lo, hi, k = S.interval([5.0])
    assert (m, k) == (5.0, 1) and math.isnan(lo) and math.isnan(hi)
    assert S.interval([])[3] == 0 and math.isnan(S.interval([])[0])
    assert S.fmt([]) == "n/a" and S.fmt([0.25]) == "0.250"


def test_the_sides_of_zero():
    """Below 0 only when the whole interval is: [-3, -2, -1] (hi = -2 + 2.484 > 0) straddles 0;
    [-3.1, -3, -2.9] does not."""
    assert S.below_zero([-3.1, -3.0, -2.9]) is True and S.above_zero([-3.1, -3.0, -2.9]) is False
    assert S.below_zero([-3.0, -2.0, -1.0]) is False and S.above_zero([-3.0, -2.0, -1.0]) is False
    assert S.above_zero([1.0, 1.1, 1.2]) is True and S.below_zero([1.0, 1.1, 1.2]) is False
    assert S.below_zero([-1.0]) is None and S.above_zero([]) is None


def test_paired_differences_follow_the_seed():
    rows = [dict(g="a", seed=2, x=5.0), dict(g="a", seed=0, x=1.0), dict(g="a", seed=1, x=float("nan")),
            dict(g="b", seed=0, x=0.5), dict(g="b", seed=1, x=0.0), dict(g="b", seed=2, x=1.0), dict(g="b", seed=3, x=9.0)]
    assert S.paired(rows, "x", dict(g="a"), dict(g="b")) == {0: 0.5, 2: 4.0}
    assert S.select(rows, g="a", seed=2) == [rows[0]]
