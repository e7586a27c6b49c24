"""The report of a bench folder (``deltalane bench``): the leaderboard and the per-scenario table.

Read from the folder's ``bench.json``, ``leaderboard.json`` and ``rows.jsonl``; each scenario's own
run folder (``runs/<scenario>/``) has its own report (``deltalane report runs/<scenario>``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from deltalane._core import DeltalaneError
from deltalane.bench.leaderboard import leaderboard_table
from deltalane.campaign.output import read_jsonl

__all__ = ["bench_blocks", "scenario_table"]

INTRO = (
    "One campaign per scenario: each planner planned once, then the same sampled episodes for every "
    "planner. The verdicts are each scenario's guarantee test (per-instant frequency against Δ_j, "
    "simultaneous Clopper–Pearson bounds); the rates pool the episodes of all scenarios, with "
    "Clopper–Pearson intervals. A FAIL where the plan is Certified would be a broken guarantee."
)


def _read(path: Path, what: str) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DeltalaneError(f"{path}: not found; expected {what}") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DeltalaneError(f"{path}: cannot be read ({e}); expected {what}") from None


def _rate(r: dict[str, Any], prefix: str) -> str:
    if r[f"{prefix}_rate"] is None:
        return "-"
    return f"{r[f'{prefix}_count']}/{r['episodes']}"


def scenario_table(rows: list[dict[str, Any]], planners: list[str]) -> tuple[list[str], list[list[str]]]:
    """One line per scenario: what it holds, then per planner its plan status, verdict, goals and
    collision episodes (counts of its episodes)."""
    head = ["scenario", "difficulty", "lanes", "vehicles", "situation"]
    for p in planners:
        head += [f"{p} plan", f"{p} verdict", f"{p} goal", f"{p} collisions"]
    by_id: dict[str, dict[str, dict[str, Any]]] = {}
    for r in rows:
        by_id.setdefault(r["scenario_id"], {})[r["planner"]] = r
    body = []
    for sid, per in by_id.items():
        first = next(iter(per.values()))
        what = ("leader" if first["leader"] else "free lane") + (", cut-in" if first["cut_in"] else "")
        line = [sid, f"{first['difficulty']:.2f}", str(first["lanes"]), str(first["vehicles"]), what]
        for p in planners:
            r = per.get(p)
            line += (
                ["-"] * 4
                if r is None
                else [r["plan_status"], r["verdict"], _rate(r, "goal"), _rate(r, "collision")]
            )
        body.append(line)
    return head, body


def bench_blocks(folder: Path) -> tuple[str, list[Any]]:
    """The title and content of a bench's report."""
    from deltalane.report.document import Heading, Table, Text

    bench = _read(folder / "bench.json", "a bench's settings (written by `deltalane bench`)")
    board = _read(folder / "leaderboard.json", "a bench's leaderboard (written by `deltalane bench`)")
    rows = read_jsonl(folder / "rows.jsonl") if (folder / "rows.jsonl").exists() else []
    planners = list(board.get("planners", {}))
    facts = (
        f"suite {bench['suite']} ({bench['suite_path']}): {board.get('scenarios_done', 0)} of "
        f"{board.get('scenarios_total', '?')} scenarios, {bench['episodes']} episodes per scenario and "
        f"planner, seed {bench['seed']}, {bench['options']['vehicles']} vehicles, "
        f"{bench['options']['tracking']} tracking"
    )
    blocks = [
        Text(facts),
        Heading("Leaderboard"),
        Text(INTRO),
        Table(*leaderboard_table(board["planners"], board.get("confidence", 0.95)), "leaderboard"),
        Heading("Per scenario"),
        Table(*scenario_table(rows, planners), "scenarios"),
    ]
    return f"deltalane report: bench of {bench['suite']}", blocks
