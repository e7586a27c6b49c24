"""The guarantee's own test: the per-instant collision frequency, its maximum over t, one verdict.

A certified plan keeps the probability that the ego collides with vehicle j
*at instant t* at most Δ_j, for every t of the horizon [t0, tf] (eq. (5b)/(5c):
per obstacle, per instant). What a campaign measures for that claim, per
planner:

* for each simulation instant i (trace row i, t = t0 + i·dt) and each vehicle
  j, the frequency ``hits[i, j] / n[i]`` of episodes whose footprints overlap
  vehicle j's at instant i (``n[i]``: episodes that reached instant i; an
  episode that terminated early, as ``terminate_on_crash`` makes it, leaves
  the later instants' denominators);
* its maximum over the instants of the horizon and the vehicles, with a
  **simultaneous** confidence bound: a two-sided Clopper–Pearson interval for
  every (instant, vehicle) at level ``1 − α/m`` (Bonferroni over the m =
  instants × vehicles intervals, α = 1 − confidence), so that with probability
  at least the confidence every true frequency is inside its interval at once.
  The largest upper end is then an upper bound of max_t p_j(t) (against Δ_j),
  the largest lower end a lower bound.

The verdict (:class:`Verdict`): ``PASS`` when every upper end is ≤ its Δ_j,
``FAIL`` when some lower end is > its Δ_j, ``INCONCLUSIVE`` otherwise, with
the number of episodes that would decide it if the observed frequencies held
(:func:`episodes_to_decide`). Bonferroni is conservative (the instants of an
episode are strongly correlated), never anti-conservative.

The instants after tf (the run-out) are outside the guarantee; they are
reported with the same statistic (:func:`instant_statistic`) but no verdict.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from deltalane._core import clopper_pearson_interval

__all__ = [
    "METHOD",
    "InstantCounts",
    "Verdict",
    "episodes_to_decide",
    "guarantee_check",
    "instant_counts",
    "instant_statistic",
]

METHOD = "Clopper–Pearson per (instant, vehicle), Bonferroni over instants × vehicles"
"""How the simultaneous bound is made (written into ``summary.json``)."""

MAX_EPISODES_TO_DECIDE = 10**9
"""Beyond this many episodes per planner, :func:`episodes_to_decide` gives None."""


class Verdict(enum.Enum):
    """The outcome of the guarantee's test for one planner."""

    PASS = "PASS"
    """Every simultaneous upper bound is ≤ its Δ_j: max_t p_j(t) ≤ Δ_j at the confidence level."""
    FAIL = "FAIL"
    """Some simultaneous lower bound is > its Δ_j: the guarantee is violated at the confidence level."""
    INCONCLUSIVE = "INCONCLUSIVE"
    """Neither: more episodes are needed."""


@dataclass(frozen=True)
class InstantCounts:
    """Footprint-overlap counts per instant and vehicle over one planner's episodes.

    ``hits[i, j]``: episodes overlapping vehicle ``vehicles[j]`` at instant ``first + i``;
    ``n[i]``: episodes that reached that instant.
    """

    first: int
    vehicles: tuple[str, ...]
    hits: np.ndarray
    n: np.ndarray


def instant_counts(rows: Sequence[Mapping[str, Any]], first: int, stop: int | None) -> InstantCounts:
    """The counts of instants ``first … stop − 1`` (None: to each row's end) over ``rows``.

    Reads each row's ``instants`` (trace rows) and ``overlap_instants``
    ({vehicle: step indices with overlap}). The vehicles are those of the first
    row (every row of a run has the same).
    """
    vehicles = tuple(rows[0]["overlap_instants"]) if rows else ()
    lengths = np.array([int(r["instants"]) for r in rows], dtype=np.int64)
    end = int(lengths.max(initial=first)) if stop is None else stop
    size = max(0, end - first)
    n = np.zeros(size, dtype=np.int64)
    for length in lengths:
        n[: max(0, min(length, end) - first)] += 1
    hits = np.zeros((size, len(vehicles)), dtype=np.int64)
    for r in rows:
        for j, name in enumerate(vehicles):
            for i in r["overlap_instants"].get(name, ()):
                if first <= i < end:
                    hits[i - first, j] += 1
    return InstantCounts(first, vehicles, hits, n)


def _intervals(c: InstantCounts, level: float) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.zeros(c.hits.shape), np.ones(c.hits.shape)
    for i, j in np.ndindex(*c.hits.shape):
        if c.n[i] > 0:
            lo[i, j], hi[i, j] = clopper_pearson_interval(int(c.hits[i, j]), int(c.n[i]), level)
    return lo, hi


def instant_statistic(
    c: InstantCounts, deltas: Sequence[float], confidence: float, dt: float, t0: float
) -> dict[str, Any]:
    """The per-instant frequencies of ``c`` and their maximum with simultaneous bounds.

    ``deltas``: Δ_j per vehicle of ``c``; ``dt`` [s] the simulation step and
    ``t0`` [s] the time of instant 0. The keys are those of
    ``summary.json``'s ``guarantee`` (see ``docs/outputs.md``).
    """
    m = int(c.hits.size)
    level = 1.0 - (1.0 - confidence) / max(m, 1)
    freq = np.divide(c.hits, c.n[:, None], out=np.zeros(c.hits.shape), where=c.n[:, None] > 0)
    out: dict[str, Any] = {
        "method": METHOD,
        "confidence": confidence,
        "intervals": m,
        "interval_confidence": level,
        "instants": int(c.n.size),
        "t": [t0 + (c.first + i) * dt for i in range(c.n.size)],
        "episodes": [int(x) for x in c.n],
        "frequency": {name: [float(x) for x in freq[:, j]] for j, name in enumerate(c.vehicles)},
        "delta": dict(zip(c.vehicles, (float(d) for d in deltas), strict=True)),
        "max": None,
        "max_upper": None,
        "max_lower": None,
        "upper_le_delta": None,
        "lower_gt_delta": None,
    }
    if m == 0 or not np.any(c.n > 0):
        return out
    lo, hi = _intervals(c, level)
    d = np.asarray(deltas, dtype=np.float64)[None, :]
    i, j = np.unravel_index(int(np.argmax(freq - d)), freq.shape)  # the largest excess over Δ_j
    out["max"] = {
        "frequency": float(freq[i, j]),
        "t": t0 + (c.first + int(i)) * dt,
        "vehicle": c.vehicles[j],
        "count": int(c.hits[i, j]),
        "n": int(c.n[i]),
        "ci": [float(lo[i, j]), float(hi[i, j])],
        "delta": float(d[0, j]),
    }
    out["max_upper"] = float(hi.max())
    out["max_lower"] = float(lo.max())
    out["upper_le_delta"] = bool(np.all(hi <= d))
    out["lower_gt_delta"] = bool(np.any(lo > d))
    return out


def guarantee_check(
    c: InstantCounts, deltas: Sequence[float], confidence: float, dt: float, t0: float
) -> dict[str, Any]:
    """:func:`instant_statistic` of the horizon's instants with the ``verdict`` and, when
    ``INCONCLUSIVE``, ``episodes_to_decide``."""
    out = instant_statistic(c, deltas, confidence, dt, t0)
    if out["max"] is None:
        verdict = Verdict.INCONCLUSIVE
    elif out["lower_gt_delta"]:
        verdict = Verdict.FAIL
    elif out["upper_le_delta"]:
        verdict = Verdict.PASS
    else:
        verdict = Verdict.INCONCLUSIVE
    out["verdict"] = verdict.value
    out["episodes_to_decide"] = None
    if verdict is Verdict.INCONCLUSIVE and out["max"] is not None:
        worst = out["max"]
        out["episodes_to_decide"] = episodes_to_decide(
            worst["count"] / worst["n"], worst["delta"], out["interval_confidence"]
        )
    return out


def _decided(p: float, delta: float, n: int, level: float) -> bool:
    lo, hi = clopper_pearson_interval(round(p * n), n, level)
    return hi <= delta if p < delta else lo > delta


def episodes_to_decide(p: float, delta: float, level: float) -> int | None:
    """The fewest episodes per planner with which a frequency ``p`` (held as observed) at the
    decisive instant gives an interval at ``level`` entirely on one side of ``delta``: below it
    (a PASS, when ``p < Δ``; the other instants, with lower frequencies, then pass too) or above
    it (a FAIL, when ``p > Δ``). None when ``p == Δ`` or beyond :data:`MAX_EPISODES_TO_DECIDE`."""
    if p == delta:
        return None
    if not _decided(p, delta, MAX_EPISODES_TO_DECIDE, level):
        return None
    lo, hi = 1, MAX_EPISODES_TO_DECIDE  # _decided is monotone in n up to rounding: bisect
    while lo < hi:
        mid = (lo + hi) // 2
        if _decided(p, delta, mid, level):
            hi = mid
        else:
            lo = mid + 1
    return lo
