"""The leaderboard of a bench: per planner, over the suite's scenarios.

* ``verdicts``: how many scenarios got each verdict (PASS, FAIL, INCONCLUSIVE: the guarantee's
  test of :mod:`deltalane.campaign.verdict`, per scenario);
* ``certified``: scenarios whose plan is ``Certified``; ``fail_where_certified``: the ids of the
  scenarios that are both ``Certified`` and ``FAIL`` (a broken guarantee);
* ``goal_reached``, ``episode_collision``, ``sim_crash``: the episodes of all scenarios pooled,
  with two-sided Clopper–Pearson intervals. Every scenario has the same number of episodes, so the
  rate is the suite's mean rate over its scenarios, and the pooled binomial interval is
  conservative for it (a stratified sample varies less than a binomial one of the pooled rate);
* ``planning_time_s``: percentiles of the scenarios' planning times (wall clock).
"""

from __future__ import annotations

from typing import Any

from deltalane.campaign.summary import binomial, percentiles
from deltalane.campaign.verdict import Verdict

__all__ = ["format_leaderboard", "leaderboard"]


def leaderboard(rows: list[dict[str, Any]], planners: list[str], confidence: float = 0.95) -> dict[str, Any]:
    """``{planner: standing}`` from the bench's rows (see the module doc), in ``planners``' order."""
    out: dict[str, Any] = {}
    for p in planners:
        mine = [r for r in rows if r["planner"] == p]
        n = sum(r["episodes"] for r in mine)
        certified_fail = [r["scenario_id"] for r in mine if r["certified"] and r["verdict"] == "FAIL"]
        out[p] = {
            "scenarios": len(mine),
            "episodes": n,
            "verdicts": {v.value: sum(r["verdict"] == v.value for r in mine) for v in Verdict},
            "certified": sum(r["certified"] for r in mine),
            "fail_where_certified": certified_fail,
            "goal_reached": binomial(sum(r["goal_count"] for r in mine), n, confidence),
            "episode_collision": binomial(sum(r["collision_count"] for r in mine), n, confidence),
            "sim_crash": binomial(sum(r["sim_crash_count"] for r in mine), n, confidence),
            "planning_time_s": percentiles(r["planning_time"] for r in mine),
        }
    return out


def _rate(b: dict[str, Any]) -> str:
    if b["rate"] is None:
        return "-"
    lo, hi = b["ci"]
    return f"{b['rate']:.3f} [{lo:.3f}, {hi:.3f}]"


def leaderboard_table(board: dict[str, Any], confidence: float = 0.95) -> tuple[list[str], list[list[str]]]:
    """The leaderboard's header and rows (one per planner), as the printed table and the report show it."""
    pct = f"{confidence * 100:g} %"
    head = [
        "planner",
        "scenarios",
        "PASS",
        "FAIL",
        "INCONCLUSIVE",
        "certified",
        "FAIL where certified",
        f"goal reached [{pct}]",
        f"collision episodes [{pct}]",
        f"sim crashes [{pct}]",
        "planning p50/p90/p99 [ms]",
    ]
    body = []
    for name, s in board.items():
        t = s["planning_time_s"]
        times = "-" if t is None else "/".join(f"{t[k] * 1e3:.0f}" for k in ("p50", "p90", "p99"))
        v = s["verdicts"]
        body.append(
            [
                name,
                str(s["scenarios"]),
                str(v["PASS"]),
                str(v["FAIL"]),
                str(v["INCONCLUSIVE"]),
                str(s["certified"]),
                str(len(s["fail_where_certified"])),
                _rate(s["goal_reached"]),
                _rate(s["episode_collision"]),
                _rate(s["sim_crash"]),
                times,
            ]
        )
    return head, body


def format_leaderboard(board: dict[str, Any], confidence: float = 0.95) -> str:
    """The printed leaderboard."""
    head, body = leaderboard_table(board, confidence)
    widths = [max(len(row[i]) for row in (head, *body)) for i in range(len(head))]
    lines = [
        "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)).rstrip() for row in (head, *body)
    ]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)
