"""McNemar's exact one-sided test on paired episodes (deltalane.campaign.paired)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from deltalane.campaign.paired import binomial_upper_tail, paired


@pytest.mark.parametrize("n", [1, 7, 40, 301])
def test_the_tail_is_the_binomial_sum_and_symmetric(n: int) -> None:
    for b in range(0, n + 2):
        direct = sum(math.comb(n, i) for i in range(max(b, 0), n + 1)) / 2**n
        assert binomial_upper_tail(n, b) == pytest.approx(direct, rel=1e-12, abs=1e-300)
        if 1 <= b <= n:  # P(X ≥ b) + P(X ≥ n − b + 1) = 1 by symmetry
            assert binomial_upper_tail(n, b) + binomial_upper_tail(n, n - b + 1) == pytest.approx(1.0)


def test_the_tail_agrees_with_sampling() -> None:
    rng = np.random.default_rng(11)
    n, b, draws = 30, 19, 400_000
    hits = int((rng.binomial(n, 0.5, size=draws) >= b).sum())
    p = binomial_upper_tail(n, b)
    # 5 standard errors: the sampled frequency misses it with probability below 1e-6
    assert abs(hits / draws - p) <= 5 * math.sqrt(p * (1 - p) / draws)


def test_only_discordant_pairs_count() -> None:
    a = [True, True, False, False, True]
    b = [True, False, True, True, False]
    r = paired(a, b)
    assert (r.episodes, r.a, r.b, r.only_a, r.only_b) == (5, 3, 3, 2, 2)
    assert r.p_more == r.p_less == binomial_upper_tail(4, 2)
    with pytest.raises(ValueError, match="as many episodes"):
        paired([True], [True, False])


def test_a_clearly_worse_b_is_significant_and_an_equal_one_is_not() -> None:
    worse = paired([False] * 30, [True] * 12 + [False] * 18)
    assert worse.p_more == 2.0**-12 and worse.p_less == 1.0
    same = paired([True, False] * 20, [False, True] * 20)
    assert same.p_more > 0.5 and same.p_less > 0.5
