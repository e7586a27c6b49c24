"""The closed-loop study: open-loop sos against replanning sos, replanning mean and MOBIL.

Usage: ``.venv/bin/python python/benchmarks/replan_study.py [--scenario FILE] [--episodes 200]
[--delta 0.01] [--seed 0] [--vehicles idm scripted] [--out DIR]``

Each configuration is one ``deltalane run`` of the scenario (default: the highway lane change)
on the same seed, so episode
k is the same traffic in every configuration and the comparisons with open-loop sos are paired
(:mod:`deltalane.campaign.paired`: McNemar's exact one-sided test on the discordant episodes).
Printed as Markdown, for BENCHMARKS.md: per configuration the episode collision rate with its
95 % Clopper–Pearson interval, the verdict, the goal rate, the replans per episode, their
certified share and planning times, and the wall time per episode; then the paired p-values.
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from deltalane.campaign import read_jsonl
from deltalane.campaign.paired import paired
from deltalane.cli import main as cli

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "highway_lane_change.toml"
CONFIGS = [
    ("sos open-loop", ["--planner", "sos"]),
    ("sos replan 1 Hz", ["--planner", "sos", "--replan-every", "1"]),
    ("sos replan 4 Hz", ["--planner", "sos", "--replan-every", "0.25"]),
    ("mean replan 4 Hz", ["--planner", "mean", "--replan-every", "0.25"]),
    ("mobil", ["--planner", "mobil"]),
]


def run(out: Path, vehicles: str, extra: list[str], a: argparse.Namespace) -> tuple[dict, list[dict], float]:
    argv = ["run", str(a.scenario), "--episodes", str(a.episodes), "--delta", str(a.delta)]
    argv += ["--seed", str(a.seed), "--vehicles", vehicles, "--out", str(out), "--no-progress"]
    argv += ["--no-logs", *extra]
    started = time.perf_counter()
    code = cli(argv)
    wall = time.perf_counter() - started
    if code != 0:
        raise SystemExit(f"deltalane {' '.join(argv)}: exit {code}")
    summary = json.loads((out / "summary.json").read_text())
    return summary, read_jsonl(out / "episodes.jsonl"), wall


def rate(r: dict) -> str:
    lo, hi = r["ci"]
    return f"{r['rate']:.3f} [{lo:.3f}, {hi:.3f}]"


def replan_columns(rows: list[dict]) -> str:
    """Replans per episode, their certified share, the adopted share, planning p50 / p95 [ms]."""
    records = [p for r in rows for p in r.get("replan_records") or []]
    if not records:
        return "– | – | – | –"
    certified = sum(p["status"] == "Certified" for p in records) / len(records)
    adopted = sum(p["action"] == "adopted" for p in records) / len(records)
    times = sorted(p["planning_time"] for p in records)
    t = f"{statistics.median(times) * 1e3:.1f} / {times[int(0.95 * (len(times) - 1))] * 1e3:.1f}"
    return f"{len(records) / len(rows):.1f} | {certified:.3f} | {adopted:.3f} | {t}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", type=Path, default=SCENARIO)
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--delta", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--vehicles", nargs="+", default=["idm", "scripted"])
    ap.add_argument("--out", type=Path)
    a = ap.parse_args()
    base = a.out or Path(tempfile.mkdtemp(prefix="replan-study-"))
    for vehicles in a.vehicles:
        print(
            f"\n### {a.scenario.stem}, {vehicles} vehicles, Δ = {a.delta}, "
            f"{a.episodes} episodes, seed {a.seed}\n"
        )
        print(
            "| configuration | episode collision [95 % CI] | verdict | goal at tf | replans/episode "
            "| certified | adopted | replan ms p50 / p95 | ms per episode |"
        )
        print("|---|---|---|---|---|---|---|---|---|")
        results = {}
        for name, extra in CONFIGS:
            out = base / vehicles / name.replace(" ", "_")
            summary, rows, wall = run(out, vehicles, extra, a)
            ((planner, s),) = summary["planners"].items()
            results[name] = rows
            goal = s["goal_reached"]["rate"]
            print(
                f"| {name} | {rate(s['episode_collision'])} | {s['verdict']} | {goal:.3f} | "
                f"{replan_columns(rows)} | {1e3 * wall / max(1, len(rows)):.1f} |"
            )
        print("\nPaired with sos open-loop (McNemar, one-sided p-values):\n")
        print(
            "| configuration | collisions only open-loop / only this | p(more collisions) | p(fewer) "
            "| goal only open-loop / only this | p(higher goal rate) |"
        )
        print("|---|---|---|---|---|---|")
        ref = sorted(results["sos open-loop"], key=lambda r: r["k"])
        for name, rows in results.items():
            if name == "sos open-loop":
                continue
            rows = sorted(rows, key=lambda r: r["k"])
            col = paired(
                [r["footprint_overlap_any"] for r in ref], [r["footprint_overlap_any"] for r in rows]
            )
            goal = paired([r["goal_reached"] for r in ref], [r["goal_reached"] for r in rows])
            print(
                f"| {name} | {col.only_a} / {col.only_b} | {col.p_more:.3g} | {col.p_less:.3g} | "
                f"{goal.only_a} / {goal.only_b} | {goal.p_more:.3g} |"
            )
    print(f"\nrun folders under {base}")


if __name__ == "__main__":
    main()
