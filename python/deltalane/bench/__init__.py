"""``deltalane bench SUITE``: every planner on every scenario of a suite, a leaderboard, a report.

Modules: ``run`` (the bench folder, one campaign of ``deltalane run`` per scenario through the
same executors, resuming), ``rows`` (one row per scenario and planner, from the scenario's
``summary.json``), ``leaderboard`` (per planner: verdict counts, pooled rates with Clopper–Pearson
intervals, planning-time percentiles; the printed table). Every field is in ``docs/outputs.md``.
"""

from deltalane.bench.leaderboard import format_leaderboard, leaderboard
from deltalane.bench.rows import WALL_CLOCK, scenario_rows
from deltalane.bench.run import Bench, BenchResult, RunOptions, run_bench

__all__ = [
    "WALL_CLOCK",
    "Bench",
    "BenchResult",
    "RunOptions",
    "format_leaderboard",
    "leaderboard",
    "run_bench",
    "scenario_rows",
]
