"""A campaign's statistics from its episode rows: rates with Clopper–Pearson intervals, percentiles.

Everything here is a pure function of the rows of ``episodes.jsonl``, so
``summary.json`` can be recomputed from that file (:func:`summarise`).

Rates and what they estimate, per planner:

* ``collision``: episodes where highway-env crashed the ego (``sim_collision``),
  over episodes — the probability of a collision at *some* time of the
  manoeuvre. The planner only bounds the risk at each instant, so this may
  exceed Δ without contradicting the guarantee.
* ``per_instant``: episode-instants (trace rows, t0 included) with footprint
  overlap, over all episode-instants — the time-averaged per-instant collision
  probability, to compare with Δ. Its interval treats the instants as
  independent trials; instants of one episode are correlated, so it is
  narrower than the truth.
* ``overlap_episodes``: episodes with footprint overlap at some instant. The
  time-averaged per-instant rate is at most this probability, so the upper
  end of *its* interval is a valid upper bound of the per-instant rate
  without any independence assumption between instants.
* ``model_collision``: episodes where the ego's centre entered some
  obstacle's model set for the sampled η.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from deltalane._core import DeltalaneError, clopper_pearson_interval
from deltalane.campaign.output import type_problem

__all__ = [
    "PERCENTILES",
    "ROW_INPUT",
    "binomial",
    "format_table",
    "percentiles",
    "planner_summary",
    "row_problem",
    "summarise",
]

PERCENTILES = (50, 90, 99)
"""Timing percentiles reported."""

_COUNT, _FLAG, _NUMBER, _TEXT = (int,), (bool,), (int, float), (str,)
ROW_INPUT: dict[str, tuple[type, ...]] = {
    "instants": _COUNT,
    "overlap_steps": _COUNT,
    "containment_violations": _COUNT,
    "sim_collision": _FLAG,
    "footprint_overlap_any": _FLAG,
    "model_collision": _FLAG,
    "fallback": _FLAG,
    "goal_reached": _FLAG,
    "sim_without_model": _FLAG,
    "plan_status": _TEXT,
    "planning_time": (*_NUMBER, type(None)),
    "wall_time": _NUMBER,
    "min_clearance": (dict,),
}
"""The fields of an ``episodes.jsonl`` row that :func:`planner_summary` reads, and their JSON types."""


def row_problem(row: dict[str, Any]) -> str | None:
    """What keeps :func:`planner_summary` from reading ``row`` (a missing field, a wrong type), or None."""
    for field, types in ROW_INPUT.items():
        if field not in row:
            return f"no {field!r} field"
        problem = type_problem(field, row[field], types)
        if problem is not None:
            return problem
    for vehicle, clearance in row["min_clearance"].items():
        problem = type_problem(f"min_clearance.{vehicle}", clearance, (*_NUMBER, type(None)))
        if problem is not None:
            return problem
    return None


def binomial(count: int, n: int, confidence: float = 0.95, delta: float | None = None) -> dict[str, Any]:
    """``{count, n, rate, ci}`` with the two-sided Clopper–Pearson interval at ``confidence``.

    With ``delta``, also ``upper_le_delta``: whether the interval's upper end is ≤ Δ.
    ``n == 0`` gives a rate and interval of None.
    """
    if not 0 <= count <= n:
        raise DeltalaneError(f"count={count}, n={n}: expected 0 ≤ count ≤ n")
    out: dict[str, Any] = {"count": int(count), "n": int(n), "rate": None, "ci": None}
    if n > 0:
        lo, hi = clopper_pearson_interval(int(count), int(n), confidence)
        out.update(rate=count / n, ci=[float(lo), float(hi)])
    if delta is not None:
        out["upper_le_delta"] = None if n == 0 else bool(out["ci"][1] <= delta)
    return out


def percentiles(values: Iterable[float | None], qs: Sequence[int] = PERCENTILES) -> dict[str, float] | None:
    """``{"p50": …, "p90": …, "p99": …}`` of the values that are not None (linear interpolation), or None."""
    v = np.asarray([x for x in values if x is not None], dtype=np.float64)
    if v.size == 0:
        return None
    return {f"p{q}": float(np.percentile(v, q)) for q in qs}


def _min_clearance(rows: list[dict[str, Any]]) -> dict[str, float | None]:
    """Per vehicle, the smallest clearance [m] over all episodes (None: never measured)."""
    out: dict[str, float | None] = {}
    for r in rows:
        for name, c in r["min_clearance"].items():
            best = out.get(name)
            out[name] = c if best is None else (best if c is None else min(best, c))
    return out


def planner_summary(rows: list[dict[str, Any]], delta: float, confidence: float = 0.95) -> dict[str, Any]:
    """The statistics of one planner's rows (see the module docstring); ``delta`` is the target Δ."""
    n = len(rows)
    instants = sum(r["instants"] for r in rows)
    statuses = sorted({str(r["plan_status"]) for r in rows})
    return {
        "episodes": n,
        "delta": delta,
        "plan_status": statuses[0] if len(statuses) == 1 else statuses,
        "collision": binomial(sum(r["sim_collision"] for r in rows), n, confidence, delta),
        "per_instant": binomial(sum(r["overlap_steps"] for r in rows), instants, confidence, delta),
        "overlap_episodes": binomial(sum(r["footprint_overlap_any"] for r in rows), n, confidence, delta),
        "model_collision": binomial(sum(r["model_collision"] for r in rows), n, confidence, delta),
        "plan_success": binomial(sum(not r["fallback"] for r in rows), n, confidence),
        "goal_reached": binomial(sum(bool(r["goal_reached"]) for r in rows), n, confidence),
        "certified_episodes": sum(r["plan_status"] == "Certified" for r in rows),
        "fallbacks": sum(bool(r["fallback"]) for r in rows),
        "containment_violations": sum(r["containment_violations"] for r in rows),
        "sim_without_model": sum(bool(r["sim_without_model"]) for r in rows),
        "min_clearance": _min_clearance(rows),
        "timing": {
            "planning_time_s": percentiles(r["planning_time"] for r in rows),
            "episode_wall_time_s": percentiles(r["wall_time"] for r in rows),
        },
    }


def summarise(
    rows: list[dict[str, Any]], planners: Sequence[str], delta: float, confidence: float = 0.95
) -> dict[str, dict[str, Any]]:
    """``{planner: planner_summary}`` in the order of ``planners`` (rows of other planners are ignored)."""
    return {p: planner_summary([r for r in rows if r["planner"] == p], delta, confidence) for p in planners}


def _interval(b: dict[str, Any], digits: int) -> str:
    if b["rate"] is None:
        return "-"
    lo, hi = b["ci"]
    return f"{b['rate']:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def format_table(per_planner: dict[str, dict[str, Any]], confidence: float = 0.95) -> str:
    """The printed comparison: planner, episodes, collisions, rates with intervals, Δ, plan status."""
    pct = f"{confidence * 100:g} %"
    head = (
        "planner",
        "episodes",
        "collisions",
        f"collision rate [{pct} CI]",
        f"per-instant rate [{pct} CI]",
        "Δ",
        "plan status",
    )
    body = []
    for name, s in per_planner.items():
        status = s["plan_status"] if isinstance(s["plan_status"], str) else "/".join(s["plan_status"])
        if s["fallbacks"]:
            status += f" ({s['fallbacks']} fallbacks)"
        body.append(
            (
                name,
                str(s["episodes"]),
                str(s["collision"]["count"]),
                _interval(s["collision"], 3),
                _interval(s["per_instant"], 4),
                f"{s['delta']:g}",
                status,
            )
        )
    widths = [max(len(row[i]) for row in (head, *body)) for i in range(len(head))]
    lines = [
        "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in (head, *body)
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
