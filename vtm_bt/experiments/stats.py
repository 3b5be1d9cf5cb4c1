"""Statistics of repeated runs: exact binomial (Clopper-Pearson) limits and success-within-n rates.

The binomial distribution and the Clopper-Pearson limits come from scipy
(``scipy.stats.binom``, ``scipy.stats.binomtest(k, n).proportion_ci(method="exact")``):

- lower limit p_L of k successes in n trials: P(X >= k | p_L) = alpha / 2 (0 when k = 0);
- upper limit p_U: P(X <= k | p_U) = alpha / 2 (1 when k = n).

scipy is imported on first use, so the experiments' worker processes, which import this module
with ``navigation``, do not pay for it.
"""

from __future__ import annotations

from collections.abc import Sequence


def binomial_cdf(k: int, n: int, p: float) -> float:
    """P(X <= k) for X ~ Binomial(n, p).

    Raises:
        ValueError: n < 0 or p outside [0, 1].
    """
    if n < 0 or not 0.0 <= p <= 1.0:
        raise ValueError(f"need n >= 0 and 0 <= p <= 1, got n={n}, p={p}")
    if k < 0:
        return 0.0
    if k >= n:
        return 1.0
    from scipy.stats import binom

    return min(float(binom.cdf(k, n, p)), 1.0)


def clopper_pearson(k: int, n: int, alpha: float = 0.01) -> tuple[float, float]:
    """Exact two-sided 1 - alpha confidence limits of a success rate, k successes of n trials.

    Returns:
        (lower, upper), both in [0, 1].

    Raises:
        ValueError: n < 1, k outside 0..n, or alpha outside (0, 1).
    """
    if n < 1 or not 0 <= k <= n:
        raise ValueError(f"need 0 <= k <= n and n >= 1, got k={k}, n={n}")
    if not 0.0 < alpha < 1.0:
        raise ValueError(f"alpha must be in (0, 1), got {alpha}")
    from scipy.stats import binomtest

    limits = binomtest(int(k), int(n)).proportion_ci(confidence_level=1.0 - alpha,
                                                     method="exact")
    lower = 0.0 if k == 0 else float(limits.low)
    upper = 1.0 if k == n else float(limits.high)
    return lower, upper


def rate_with_limits(successes: Sequence[bool], alpha: float = 0.01) -> dict[str, float | int]:
    """{"runs", "successes", "rate", "ci_low", "ci_high"} of a list of run outcomes.

    With no runs the rate and limits are NaN-free zeros: rate 0, limits (0, 1).
    """
    n, k = len(successes), int(sum(bool(s) for s in successes))
    if n == 0:
        return {"runs": 0, "successes": 0, "rate": 0.0, "ci_low": 0.0, "ci_high": 1.0}
    low, high = clopper_pearson(k, n, alpha)
    return {"runs": n, "successes": k, "rate": k / n, "ci_low": low, "ci_high": high}


def within_rates(true: Sequence[int], estimated: Sequence[int | None],
                 neighbours: Sequence[int]) -> list[float]:
    """Success rate of location estimates counted as right within n locations (section 5.2).

    Args:
        true: the true location index of each observation.
        estimated: the estimated index of each observation (None: no estimate, a failure).
        neighbours: the n values, e.g. [0, 1, 2, 3, 4].

    Returns:
        One rate per n: the fraction of observations with |estimated - true| <= n.

    Raises:
        ValueError: the two sequences differ in length or are empty.
    """
    if len(true) != len(estimated) or not true:
        raise ValueError("need as many estimates as true locations, at least one")
    return [sum(e is not None and abs(e - t) <= n for t, e in zip(true, estimated, strict=True))
            / len(true) for n in neighbours]


def random_within_rates(locations: int, neighbours: Sequence[int]) -> list[float]:
    """The rate of a uniformly random guess among ``locations`` ordered locations, averaged over
    every true location: mean over t of |{j : |j - t| <= n}| / locations."""
    if locations < 1:
        raise ValueError("need at least one location")
    return [sum(min(t + n, locations - 1) - max(t - n, 0) + 1 for t in range(locations))
            / locations ** 2 for n in neighbours]
