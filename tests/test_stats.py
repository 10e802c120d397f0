"""eval/stats.py against published and hand-computed values."""

from __future__ import annotations

import math

import pytest

from navrl.eval import stats
from navrl.eval.stats import paired_test, sign_test, wilson_interval


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [  # Newcombe (1998), Statistics in Medicine 17, Table I, method 3 (Wilson score, no continuity correction)
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ],
)
def test_wilson_interval_matches_newcombe(k, n, low, high):
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=5e-5) and hi == pytest.approx(high, abs=5e-5)


def test_wilson_interval_ends_and_symmetry():
    assert wilson_interval(0, 100)[0] == 0.0 and wilson_interval(100, 100)[1] == 1.0
    lo, hi = wilson_interval(30, 100)
    lo2, hi2 = wilson_interval(70, 100)
    assert lo == pytest.approx(1 - hi2) and hi == pytest.approx(1 - lo2)
    # n of n: low = n / (n + z^2) exactly
    assert wilson_interval(100, 100)[0] == pytest.approx(100 / (100 + stats.Z_95**2))
    with pytest.raises(ValueError, match=r"trials must be an integer >= 1; got 0"):
        wilson_interval(0, 0)
    with pytest.raises(ValueError, match=r"successes must be an integer in \[0, 10\]; got 11"):
        wilson_interval(11, 10)


def test_wilson_interval_agrees_with_scipy():
    scipy_stats = pytest.importorskip("scipy.stats")
    for k, n in [(0, 7), (3, 7), (72, 100), (99, 100), (512, 1000)]:
        ci = scipy_stats.binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
        assert wilson_interval(k, n) == pytest.approx((ci.low, ci.high), abs=1e-12)


def test_sign_test_known_values(monkeypatch):
    # (20, 5): 2 * (1 + 25 + 300 + 2300 + 12650 + 53130) / 2^25
    for wins, losses, p in [
        (9, 1, 22 / 1024),
        (0, 5, 2 / 32),
        (3, 3, 1.0),
        (0, 0, 1.0),
        (1, 0, 1.0),
        (20, 5, 136812 / 2**25),
    ]:
        assert sign_test(wins, losses) == pytest.approx(p, rel=1e-9)
    # the hand-written exact sum (no scipy) gives the same numbers
    import builtins

    real_import = builtins.__import__

    def no_scipy(name, *args, **kwargs):
        if name.startswith("scipy"):
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_scipy)
    assert sign_test(9, 1) == 22 / 1024 and sign_test(3, 3) == 1.0 and sign_test(0, 0) == 1.0
    assert sign_test(20, 5) == pytest.approx(2 * sum(math.comb(25, i) for i in range(6)) / 2**25)
    with pytest.raises(ValueError, match=r"losses must be an integer >= 0; got -1"):
        sign_test(1, -1)


def test_paired_test_counts_discordant_cases():
    method = {0: True, 1: True, 2: False, 3: True, 4: False}
    baseline = {0: False, 1: True, 2: True, 3: False, 4: False}
    assert paired_test(method, baseline) == {"wins": 2, "losses": 1, "ties": 2, "p": 1.0}
    with pytest.raises(ValueError, match=r"same cases"):
        paired_test({0: True}, {1: True})
