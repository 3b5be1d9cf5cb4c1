"""Statistics of repeated runs: exact binomial (Clopper-Pearson) limits and success-within-n rates.

No scipy: the Clopper-Pearson limits are found by bisection on the binomial distribution
function, computed term by term in log space (``math.lgamma``), which is exact to float rounding
for any number of trials.

- lower limit p_L of k successes in n trials: P(X >= k | p_L) = alpha / 2 (0 when k = 0);
- upper limit p_U: P(X <= k | p_U) = alpha / 2 (1 when k = n).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

_BISECTIONS = 200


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
    if p == 0.0:
        return 1.0
    if p == 1.0:
        return 0.0
    log_p, log_q = math.log(p), math.log1p(-p)
    base = math.lgamma(n + 1)
    total = sum(math.exp(base - math.lgamma(i + 1) - math.lgamma(n - i + 1)
                         + i * log_p + (n - i) * log_q) for i in range(k + 1))
    return min(total, 1.0)


def _bisect(f_increasing, target: float) -> float:
    """The p in [0, 1] where the increasing function f crosses target."""
    lo, hi = 0.0, 1.0
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if f_increasing(mid) < target:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-15:
            break
    return 0.5 * (lo + hi)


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
    half = alpha / 2.0
    # P(X >= k | p) = 1 - cdf(k - 1) grows with p; cdf(k | p) falls with p.
    lower = 0.0 if k == 0 else _bisect(lambda p: 1.0 - binomial_cdf(k - 1, n, p), half)
    upper = 1.0 if k == n else _bisect(lambda p: -binomial_cdf(k, n, p), -half)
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
