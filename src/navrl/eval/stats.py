"""Statistics of evaluation tables: 95 % Wilson intervals on rates and the paired sign test.

- :func:`wilson_interval`: the Wilson score interval of a binomial proportion (Wilson 1927;
  Agresti & Coull 1998 recommend it over the normal-approximation interval, which collapses at
  0 % and 100 % and undercovers at the rates navigation tables print).
- :func:`sign_test`: the two-sided exact sign test of paired outcomes. Two methods run on the
  same cases; a case one method solves and the other does not is a win or a loss, ties (both
  solve or both fail) carry no information and are dropped. Under the null hypothesis of equal
  success a discordant case is a win with probability 1/2, so the p value is the two-sided
  exact binomial tail of ``wins`` in ``wins + losses`` draws. ``scipy.stats.binomtest`` computes
  it where scipy is installed (a development dependency only); otherwise the same sum is taken
  exactly with integers here (for p = 1/2 the two-sided tail is twice the smaller one).
- :func:`paired_test`: wins, losses and the sign-test p of one method against another on the
  same cases, from their per-case success.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

Z_95 = 1.959963984540054
"""The standard normal quantile of 0.975 (two-sided 95 %)."""


def wilson_interval(successes: int, trials: int, z: float = Z_95) -> tuple[float, float]:
    """The Wilson score interval (low, high) of ``successes`` in ``trials``, as fractions in [0, 1]."""
    if not isinstance(trials, int) or trials < 1:
        raise ValueError(f"wilson_interval: trials must be an integer >= 1; got {trials!r}")
    if not isinstance(successes, int) or not 0 <= successes <= trials:
        raise ValueError(f"wilson_interval: successes must be an integer in [0, {trials}]; got {successes!r}")
    if not z > 0:
        raise ValueError(f"wilson_interval: z must be > 0; got {z!r}")
    p = successes / trials
    z2 = z * z
    centre = (p + z2 / (2 * trials)) / (1 + z2 / trials)
    half = z / (1 + z2 / trials) * math.sqrt(p * (1 - p) / trials + z2 / (4 * trials * trials))
    low, high = centre - half, centre + half
    # exact at the ends: 0 of n has low 0, n of n has high 1 (rounding would leave +-1e-17)
    return (0.0 if successes == 0 else max(0.0, low), 1.0 if successes == trials else min(1.0, high))


def sign_test(wins: int, losses: int) -> float:
    """Two-sided exact sign-test p value of ``wins`` against ``losses`` (1.0 when both are 0)."""
    for name, value in (("wins", wins), ("losses", losses)):
        if not isinstance(value, int) or value < 0:
            raise ValueError(f"sign_test: {name} must be an integer >= 0; got {value!r}")
    n = wins + losses
    if n == 0:
        return 1.0
    try:
        from scipy.stats import binomtest
    except ImportError:  # scipy is a development dependency; the exact sum needs only integers
        k = min(wins, losses)
        tail = sum(math.comb(n, i) for i in range(k + 1))
        return min(1.0, 2 * tail / 2**n)
    return float(binomtest(wins, n, 0.5, alternative="two-sided").pvalue)


def paired_test(method: Mapping[int, bool], baseline: Mapping[int, bool]) -> dict[str, Any]:
    """Wins, losses, ties and the sign-test p of ``method`` against ``baseline`` (case -> success).

    Both must hold the same cases (the same test set, every case run once): a paired test on
    different cases would not be paired.
    """
    if set(method) != set(baseline):
        only = sorted(set(method) ^ set(baseline))[:5]
        raise ValueError(f"paired_test needs the same cases for both methods; they differ in cases {only} ...")
    if not method:
        raise ValueError("paired_test needs at least one case")
    wins = sum(1 for c, s in method.items() if s and not baseline[c])
    losses = sum(1 for c, s in method.items() if not s and baseline[c])
    return {"wins": wins, "losses": losses, "ties": len(method) - wins - losses, "p": sign_test(wins, losses)}
