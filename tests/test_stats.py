"""Clopper-Pearson limits and success-within-n rates against values worked independently, and
against the values the hand-rolled bisection (before scipy) printed and wrote to the results."""

from __future__ import annotations

from fractions import Fraction
from math import comb

import pytest

from vtm_bt.experiments.stats import (
    binomial_cdf,
    clopper_pearson,
    random_within_rates,
    rate_with_limits,
    within_rates,
)


def exact_tail_at_least(k: int, n: int, p: Fraction) -> Fraction:
    """P(X >= k) in exact rational arithmetic (independent of the lgamma implementation)."""
    return sum((comb(n, i) * p ** i * (1 - p) ** (n - i) for i in range(k, n + 1)), Fraction(0))


def test_binomial_cdf_small_case_by_hand():
    # n = 3, p = 0.5: P(X <= 1) = (1 + 3) / 8
    assert binomial_cdf(1, 3, 0.5) == pytest.approx(0.5)
    assert binomial_cdf(-1, 3, 0.5) == 0.0 and binomial_cdf(3, 3, 0.2) == 1.0


def test_16_of_20_at_alpha_001_puts_half_alpha_in_each_tail():
    low, high = clopper_pearson(16, 20, 0.01)
    # Defining equations, checked with exact fractions at the returned limits.
    assert float(exact_tail_at_least(16, 20, Fraction(low))) == pytest.approx(0.005, rel=1e-6)
    assert float(1 - exact_tail_at_least(17, 20, Fraction(high))) == pytest.approx(0.005,
                                                                                    rel=1e-6)
    assert (round(low, 4), round(high, 4)) == (0.4934, 0.9642)


def test_16_of_20_at_95_percent_matches_published_tables():
    # R: binom.test(16, 20)$conf.int -> 0.5633860 0.9426660
    low, high = clopper_pearson(16, 20, 0.05)
    assert low == pytest.approx(0.5633860, abs=1e-6)
    assert high == pytest.approx(0.9426660, abs=1e-6)


def test_all_or_none_have_closed_forms():
    # k = n: lower = (alpha / 2) ** (1 / n); k = 0: upper = 1 - (alpha / 2) ** (1 / n)
    assert clopper_pearson(20, 20, 0.01) == pytest.approx((0.005 ** (1 / 20), 1.0))
    assert clopper_pearson(0, 5, 0.01) == pytest.approx((0.0, 1 - 0.005 ** (1 / 5)))


# k, n, alpha, then the limits the bisection on the lgamma-summed distribution function returned
# (the code before scipy, the values in benchmarks/results/*.json) and the table's print of them.
BISECTION = [
    (100, 100, 0.01, 0.9483959703758473, 1.0, "[0.948, 1.000]"),
    (99, 100, 0.01, 0.9280423175982979, 0.9999498758380221, "[0.928, 1.000]"),
    (20, 20, 0.01, 0.7672704990109236, 1.0, "[0.767, 1.000]"),
    (19, 20, 0.01, 0.6828582652429085, 0.9997494043131687, "[0.683, 1.000]"),
    (15, 20, 0.01, 0.44023909224157665, 0.9416660639410481, "[0.440, 0.942]"),
    (0, 20, 0.01, 0.0, 0.23272950098907463, "[0.000, 0.233]"),
    (10, 10, 0.01, 0.5887040186524515, 1.0, "[0.589, 1.000]"),
    (6, 10, 0.01, 0.1909163313376827, 0.9232318308601797, "[0.191, 0.923]"),
    (1, 1, 0.01, 0.0050000000000003375, 1.0, "[0.005, 1.000]"),
    (0, 1, 0.01, 0.0, 0.9949999999999997, "[0.000, 0.995]"),
    (32, 100, 0.01, 0.2059920415395795, 0.4516590403993148, "[0.206, 0.452]"),
    (16, 20, 0.05, 0.563385997003333, 0.9426660029499669, "[0.563, 0.943]"),
    (720, 1000, 0.01, 0.6819268796069173, 0.7559458357853654, "[0.682, 0.756]"),
]


@pytest.mark.parametrize(("k", "n", "alpha", "low", "high", "printed"), BISECTION)
def test_scipy_limits_reproduce_the_bisection(k, n, alpha, low, high, printed):
    new_low, new_high = clopper_pearson(k, n, alpha)
    assert f"[{new_low:.3f}, {new_high:.3f}]" == printed
    assert (new_low, new_high) == pytest.approx((low, high), abs=1e-9)
    assert new_low <= k / n <= new_high


def test_binomial_cdf_agrees_with_exact_fractions():
    for k, n, p in [(3, 10, 0.25), (16, 20, 0.8), (0, 7, 0.1), (49, 100, 0.5)]:
        exact = 1 - exact_tail_at_least(k + 1, n, Fraction(p))
        assert binomial_cdf(k, n, p) == pytest.approx(float(exact), rel=1e-12)
    with pytest.raises(ValueError):
        binomial_cdf(1, 3, 1.5)


def test_bad_counts_are_errors():
    for k, n, a in [(3, 2, 0.01), (-1, 2, 0.01), (0, 0, 0.01), (1, 2, 0.0)]:
        with pytest.raises(ValueError):
            clopper_pearson(k, n, a)


def test_rate_with_limits_of_four_of_five():
    stats = rate_with_limits([True, True, False, True, True])
    assert (stats["runs"], stats["successes"], stats["rate"]) == (5, 4, 0.8)
    assert (stats["ci_low"], stats["ci_high"]) == clopper_pearson(4, 5, 0.01)


def test_within_rates_count_neighbours_and_missing_estimates():
    true = [0, 1, 2, 3]
    guess = [0, 2, None, 0]        # exact, one off, no estimate, three off
    assert within_rates(true, guess, [0, 1, 2, 3]) == [0.25, 0.5, 0.5, 0.75]
    with pytest.raises(ValueError):
        within_rates([0], [0, 1], [0])


def test_random_rates_for_nine_locations():
    # n = 0: 1/9; n = 1: (2 + 3 * 7 + 2) / 81 = 25/81
    rates = random_within_rates(9, [0, 1, 8])
    assert rates == pytest.approx([1 / 9, 25 / 81, 1.0])
