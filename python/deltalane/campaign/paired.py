"""Comparing two ways of driving on the same sampled episodes: an exact paired test.

Episode k of a seed is the same traffic whoever drives (``run_episode(…, seed, k)``), so two runs
of one seed are paired. For an outcome (a collision, the goal) the pairs that disagree decide: of
the ``n`` discordant pairs, ``b`` have the outcome under ``B`` only and ``c = n − b`` under ``A``
only. If ``B`` were no more likely than ``A`` to have it, ``b`` would be at most
Binomial(n, ½) in distribution (McNemar's exact test, one-sided), so

    p = P(Binomial(n, ½) ≥ b)

is the significance of "``B`` has the outcome more often than ``A``". It needs no assumption on
the episodes beyond their independence, and the pairing removes the traffic's own variance.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

__all__ = ["Paired", "binomial_upper_tail", "paired"]


def binomial_upper_tail(n: int, b: int) -> float:
    """``P(X ≥ b)`` for ``X ~ Binomial(n, ½)``, exactly (``n`` up to a few thousand)."""
    if b <= 0:
        return 1.0
    if b > n:
        return 0.0
    return math.fsum(math.comb(n, i) for i in range(b, n + 1)) / 2.0**n


@dataclass(frozen=True)
class Paired:
    """An outcome over paired episodes: counts under ``A`` and ``B``, the discordant pairs, and the
    one-sided p-values of "``B`` has it more often" (``p_more``) and "less often" (``p_less``)."""

    episodes: int
    a: int
    b: int
    only_a: int
    only_b: int

    @property
    def p_more(self) -> float:
        return binomial_upper_tail(self.only_a + self.only_b, self.only_b)

    @property
    def p_less(self) -> float:
        return binomial_upper_tail(self.only_a + self.only_b, self.only_a)


def paired(a: Iterable[bool], b: Iterable[bool]) -> Paired:
    """The paired counts of an outcome, episode by episode (``a[k]`` and ``b[k]`` of episode k)."""
    a, b = [bool(x) for x in a], [bool(x) for x in b]
    if len(a) != len(b):
        raise ValueError(f"paired outcomes need as many episodes: {len(a)} and {len(b)}")
    return Paired(
        episodes=len(a),
        a=sum(a),
        b=sum(b),
        only_a=sum(x and not y for x, y in zip(a, b, strict=True)),
        only_b=sum(y and not x for x, y in zip(a, b, strict=True)),
    )
