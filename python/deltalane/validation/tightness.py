"""How tight a certified bound is: the bound against the Monte Carlo truth."""

from __future__ import annotations

__all__ = ["tightness", "tightness_text"]


def tightness(bound: float | None, hits: int | None, truth_hi: float | None) -> float | None:
    """How many times the certified bound exceeds the truth, at least: the bound over the upper
    end of the truth's confidence interval. None without a bound, or when no sample hit (the
    truth may then be 0 and the ratio unbounded)."""
    if bound is None or not hits or truth_hi is None or truth_hi <= 0.0:
        return None
    return bound / truth_hi


def tightness_text(bound: float | None, hits: int | None, truth_hi: float | None) -> str:
    """``≥ 9.64``, or ``-`` when there is no ratio."""
    r = tightness(bound, hits, truth_hi)
    return "-" if r is None else f"≥ {r:.3g}"
