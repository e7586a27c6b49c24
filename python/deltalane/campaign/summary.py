"""A campaign's statistics from its episode rows: the verdict, rates with Clopper–Pearson intervals.

Everything here is a pure function of the rows of ``episodes.jsonl`` (and the
run's Δ_j), so ``summary.json`` can be recomputed from that file
(:func:`summarise`). Every field is described in ``docs/outputs.md``.

What is measured, per planner:

* ``verdict`` and ``guarantee``: the guarantee's own test — the per-instant
  footprint-overlap frequency of each vehicle at every simulation instant of
  [t0, tf], its maximum over t with a simultaneous (Bonferroni) Clopper–Pearson
  bound, against Δ_j (:mod:`deltalane.campaign.verdict`);
* ``run_out_instants``: the same statistic over the instants after tf (outside
  the guarantee: no verdict);
* ``episode_collision``: episodes with a footprint overlap at *some* instant,
  run-out included — the episode-level collision rate, which the planner does
  not bound by Δ (a per-instant guarantee allows it to exceed Δ);
* ``sim_crash``: episodes where highway-env set the ego's ``crashed`` flag, by
  kind: ``intersecting`` (its polygons overlap) or ``predicted`` (its swept
  test fired for the next step, which also happens for near misses);
* ``goal_reached`` and the progress and comfort spreads.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from deltalane._core import DeltalaneError, clopper_pearson_interval
from deltalane.campaign.output import type_problem
from deltalane.campaign.verdict import guarantee_check, instant_counts, instant_statistic

__all__ = [
    "PERCENTILES",
    "ROW_INPUT",
    "binomial",
    "format_table",
    "percentiles",
    "planner_summary",
    "row_problem",
    "spread",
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
    "overlap_instants": (dict,),
    "horizon_instants": _COUNT,
    "dt": _NUMBER,
    "sim_collision_kind": (str, type(None)),
    "x1_progress": _NUMBER,
    "goal_lane_time": (*_NUMBER, type(None)),
    "min_ttc": (*_NUMBER, type(None)),
    "max_lateral_acceleration": (*_NUMBER, type(None)),
    "max_lateral_jerk": (*_NUMBER, type(None)),
    "off_road": _FLAG,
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
    for vehicle, steps in row["overlap_instants"].items():
        if not isinstance(steps, list) or not all(type_problem("", i, _COUNT) is None for i in steps):
            return f"overlap_instants.{vehicle}={steps!r}: expected a list of step indices"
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


def spread(values: Iterable[float | None]) -> dict[str, float] | None:
    """``{"min", "p50", "p90", "max"}`` of the values that are not None, or None."""
    v = np.asarray([x for x in values if x is not None], dtype=np.float64)
    if v.size == 0:
        return None
    return {
        "min": float(v.min()),
        "p50": float(np.percentile(v, 50)),
        "p90": float(np.percentile(v, 90)),
        "max": float(v.max()),
    }


def _min_clearance(rows: list[dict[str, Any]]) -> dict[str, float | None]:
    """Per vehicle, the smallest clearance [m] over all episodes (None: never measured)."""
    out: dict[str, float | None] = {}
    for r in rows:
        for name, c in r["min_clearance"].items():
            best = out.get(name)
            out[name] = c if best is None else (best if c is None else min(best, c))
    return out


def planner_summary(
    rows: list[dict[str, Any]],
    delta: float,
    confidence: float = 0.95,
    deltas: dict[str, float] | None = None,
    t0: float = 0.0,
) -> dict[str, Any]:
    """The statistics of one planner's rows (see the module docstring); ``delta`` is the run's Δ,
    ``deltas`` each vehicle's Δ_j (default: Δ for every vehicle), ``t0`` [s] the horizon's start."""
    n = len(rows)
    statuses = sorted({str(r["plan_status"]) for r in rows})
    horizon = max((int(r["horizon_instants"]) for r in rows), default=0)
    dt = float(rows[0]["dt"]) if rows else 0.0
    inside = instant_counts(rows, 0, horizon)
    after = instant_counts(rows, horizon, None)
    vehicle_deltas = [float((deltas or {}).get(v, delta)) for v in inside.vehicles]
    guarantee = guarantee_check(inside, vehicle_deltas, confidence, dt, t0)
    kinds = [r["sim_collision_kind"] for r in rows if r["sim_collision"]]
    return {
        "episodes": n,
        "delta": delta,
        "verdict": guarantee["verdict"],
        "plan_status": statuses[0] if len(statuses) == 1 else statuses,
        "guarantee": guarantee,
        "run_out_instants": instant_statistic(after, vehicle_deltas, confidence, dt, t0),
        "episode_collision": binomial(sum(r["footprint_overlap_any"] for r in rows), n, confidence),
        "sim_crash": {
            **binomial(sum(bool(r["sim_collision"]) for r in rows), n, confidence),
            "intersecting": kinds.count("intersecting"),
            "predicted": kinds.count("predicted"),
            "predicted_without_overlap": sum(
                r["sim_collision_kind"] == "predicted" and not r["footprint_overlap_any"] for r in rows
            ),
        },
        "model_collision": binomial(sum(r["model_collision"] for r in rows), n, confidence),
        "goal_reached": binomial(sum(bool(r["goal_reached"]) for r in rows), n, confidence),
        "goal_lane_reached": binomial(sum(r["goal_lane_time"] is not None for r in rows), n, confidence),
        "plan_success": binomial(sum(not r["fallback"] for r in rows), n, confidence),
        "off_road_episodes": sum(bool(r["off_road"]) for r in rows),
        "progress": {
            "goal_lane_time_s": spread(r["goal_lane_time"] for r in rows),
            "x1_progress_m": spread(r["x1_progress"] for r in rows),
        },
        "min_ttc_s": spread(r["min_ttc"] for r in rows),
        "comfort": {
            "max_lateral_acceleration_mps2": spread(r["max_lateral_acceleration"] for r in rows),
            "max_lateral_jerk_mps3": spread(r["max_lateral_jerk"] for r in rows),
        },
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
    rows: list[dict[str, Any]],
    planners: Sequence[str],
    delta: float,
    confidence: float = 0.95,
    deltas: dict[str, float] | None = None,
    t0: float = 0.0,
    planner_deltas: dict[str, dict[str, float]] | None = None,
) -> dict[str, dict[str, Any]]:
    """``{planner: planner_summary}`` in the order of ``planners`` (rows of other planners are ignored).

    Each vehicle's guarantee is checked against its Δ_j: the planner's own in ``planner_deltas``
    (a plan that chose its Δ_j under ``allocation = "total"``), else ``deltas``, else Δ."""
    own = planner_deltas or {}
    return {
        p: planner_summary([r for r in rows if r["planner"] == p], delta, confidence, own.get(p, deltas), t0)
        for p in planners
    }


def _interval(b: dict[str, Any], digits: int) -> str:
    if b["rate"] is None:
        return "-"
    lo, hi = b["ci"]
    return f"{b['rate']:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def _max_instant(g: dict[str, Any]) -> str:
    """The largest per-instant frequency with its simultaneous interval, and where it is."""
    worst = g["max"]
    if worst is None:
        return "-"
    text = f"{worst['frequency']:.3f} [{g['max_lower']:.3f}, {g['max_upper']:.3f}]"
    if worst["count"]:
        text += f" t={worst['t']:.2f} s {worst['vehicle']}"
    return text


def format_table(per_planner: dict[str, dict[str, Any]], confidence: float = 0.95) -> str:
    """The printed comparison: the verdict, the largest per-instant frequency with its simultaneous
    upper bound against Δ, the episode-level collision rate, the goal rate, highway-env's crashes
    by kind, the plan status."""
    pct = f"{confidence * 100:g} %"
    head = (
        "planner",
        "episodes",
        "verdict",
        f"max per-instant freq [simultaneous {pct}]",
        "Δ",
        f"collision episodes [{pct} CI]",
        f"goal reached [{pct} CI]",
        "goal lane in episode",
        "sim crashes int/pred",
        "plan status",
    )
    body = []
    for name, s in per_planner.items():
        status = s["plan_status"] if isinstance(s["plan_status"], str) else "/".join(s["plan_status"])
        if s["fallbacks"]:
            status += f" ({s['fallbacks']} fallbacks)"
        verdict = s["verdict"]
        if s["guarantee"]["episodes_to_decide"] is not None:
            verdict += f" (~{s['guarantee']['episodes_to_decide']} ep.)"
        crash = s["sim_crash"]
        body.append(
            (
                name,
                str(s["episodes"]),
                verdict,
                _max_instant(s["guarantee"]),
                f"{s['delta']:g}",
                _interval(s["episode_collision"], 3),
                _interval(s["goal_reached"], 3),
                f"{s['goal_lane_reached']['rate']:.3f}",
                f"{crash['intersecting']}/{crash['predicted']}",
                status,
            )
        )
    widths = [max(len(row[i]) for row in (head, *body)) for i in range(len(head))]
    lines = [
        "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in (head, *body)
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
