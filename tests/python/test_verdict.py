"""The guarantee's test on counts: the three verdicts, the simultaneous level and the episodes to decide."""

from __future__ import annotations

import numpy as np
from deltalane._core import clopper_pearson_interval
from deltalane.campaign.verdict import InstantCounts, episodes_to_decide, guarantee_check


def counts(hits: list[list[int]], n: int) -> InstantCounts:
    return InstantCounts(0, ("a", "b"), np.array(hits, dtype=np.int64), np.full(len(hits), n))


def test_the_three_verdicts_follow_the_simultaneous_bounds() -> None:
    level = 1 - 0.05 / 6  # 3 instants × 2 vehicles
    none = guarantee_check(counts([[0, 0]] * 3, 400), [0.05, 0.05], 0.95, 0.1, 0.0)
    assert none["verdict"] == "PASS" and none["interval_confidence"] == level
    assert none["max_upper"] == clopper_pearson_interval(0, 400, level)[1] <= 0.05
    many = guarantee_check(counts([[0, 0], [0, 60], [0, 0]], 400), [0.05, 0.05], 0.95, 0.1, 0.0)
    assert many["verdict"] == "FAIL" and many["max"]["vehicle"] == "b" and many["max"]["t"] == 0.1
    assert many["max_lower"] == clopper_pearson_interval(60, 400, level)[0] > 0.05
    # 20 of 400 is Δ itself: neither side
    edge = guarantee_check(counts([[0, 20], [0, 0], [0, 0]], 400), [0.05, 0.05], 0.95, 0.1, 0.0)
    assert edge["verdict"] == "INCONCLUSIVE" and edge["episodes_to_decide"] is None
    # each vehicle against its own Δ_j: 60/400 passes a Δ_j of 0.3
    own = guarantee_check(counts([[0, 60], [0, 0], [0, 0]], 400), [0.05, 0.3], 0.95, 0.1, 0.0)
    assert own["verdict"] == "PASS"


def decided(p: float, delta: float, m: int, level: float) -> bool:
    lo, hi = clopper_pearson_interval(round(p * m), m, level)
    return hi <= delta if p < delta else lo > delta


def test_episodes_to_decide_is_the_fewest_that_decide() -> None:
    level = 1 - 0.05 / 183
    for p, delta in ((0.0, 0.05), (0.01, 0.05), (0.14, 0.05)):
        n = episodes_to_decide(p, delta, level)
        assert n is not None and n > 1

        assert decided(p, delta, n, level) and not decided(p, delta, n - 1, level), (p, n)
    c = guarantee_check(counts([[0, 0]] * 3, 60), [0.05, 0.05], 0.95, 0.1, 0.0)
    assert c["verdict"] == "INCONCLUSIVE"
    assert c["episodes_to_decide"] == episodes_to_decide(0.0, 0.05, c["interval_confidence"])


def test_the_simultaneous_bound_fails_a_true_delta_rarely() -> None:
    """Every instant's true frequency is exactly Δ: the guarantee holds, so a FAIL is a false alarm.
    Over 400 campaigns of 200 episodes (8 instants × 2 vehicles with independent draws), the
    false alarms must be consistent with a rate of at most 5 %, the simultaneous level's promise:
    the 99 % Clopper–Pearson lower bound of their observed rate is ≤ 0.05."""
    rng = np.random.default_rng(7)
    trials, n, delta = 400, 200, 0.05
    alarms = 0
    for _ in range(trials):
        hits = rng.binomial(n, delta, size=(8, 2))
        c = InstantCounts(0, ("a", "b"), hits, np.full(8, n))
        alarms += guarantee_check(c, [delta, delta], 0.95, 0.1, 0.0)["verdict"] == "FAIL"
    lo, _ = clopper_pearson_interval(alarms, trials, 0.99)
    assert lo <= 0.05, alarms  # a false-alarm rate above 5 % would be refuted here
