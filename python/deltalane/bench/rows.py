"""A bench's per-scenario rows: one per (scenario, planner), from the scenario's ``summary.json``.

Each row is a pure function of the scenario's campaign summary (itself of its episode rows) and of
what the suite says of the scenario, so ``rows.jsonl`` can be recomputed from the run folders.
Only ``planning_time`` is a wall clock (:data:`WALL_CLOCK`).
"""

from __future__ import annotations

from typing import Any

from deltalane.suite import Generated

__all__ = ["WALL_CLOCK", "scenario_rows"]

WALL_CLOCK = frozenset({"planning_time"})
"""The row fields that differ between identical runs."""


def _rate(prefix: str, b: dict[str, Any]) -> dict[str, Any]:
    lo, hi = b["ci"] if b["ci"] is not None else (None, None)
    return {
        f"{prefix}_count": b["count"],
        f"{prefix}_rate": b["rate"],
        f"{prefix}_ci_low": lo,
        f"{prefix}_ci_high": hi,
    }


def scenario_rows(g: Generated, summary: dict[str, Any], run_dir: str) -> list[dict[str, Any]]:
    """The rows of scenario ``g`` from its campaign's ``summary`` (run folder ``run_dir``, relative
    to the bench folder), one per planner in the summary's order."""
    rows = []
    for planner, s in summary["planners"].items():
        g_ = s["guarantee"]
        worst = g_["max"]
        status = s["plan_status"] if isinstance(s["plan_status"], str) else "/".join(s["plan_status"])
        timing = s["timing"]["planning_time_s"]
        rows.append(
            {
                "scenario_id": g.id,
                "scenario": g.name,
                "index": g.index,
                "difficulty": g.difficulty,
                "lanes": g.lanes,
                "vehicles": g.vehicles,
                "leader": g.leader,
                "cut_in": g.cut_in,
                "planner": planner,
                "episodes": s["episodes"],
                "delta": s["delta"],
                "plan_status": status,
                "certified": status == "Certified",
                "verdict": s["verdict"],
                "max_frequency": None if worst is None else worst["frequency"],
                "max_upper": g_["max_upper"],
                "max_lower": g_["max_lower"],
                "episodes_to_decide": g_["episodes_to_decide"],
                **_rate("goal", s["goal_reached"]),
                **_rate("collision", s["episode_collision"]),
                **_rate("sim_crash", s["sim_crash"]),
                "fallbacks": s["fallbacks"],
                "planning_time": None if timing is None else timing["p50"],
                "run_dir": run_dir,
            }
        )
    return rows
