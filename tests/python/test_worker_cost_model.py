"""Without ``--workers`` the local executor times its first episodes and asks the cost model.

The model's rule is ``wall(1) = n·c`` against ``wall(W) = s + n·c/(W·e)``; these tests check
the rule from its own constants (not from numbers copied out of it), and that a run without
``--workers`` records the measured cost and the same rows as a run with a fixed count.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from deltalane.campaign import read_jsonl
from deltalane.campaign.cost_model import (
    PARALLEL_EFFICIENCY,
    WORKER_START_S,
    choose_workers,
    predicted_wall,
)
from deltalane.cli import main

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"


def crossover(episode_s: float, workers: int) -> float:
    """The episode count from which ``workers`` beat one, solved from the model's formula."""
    return WORKER_START_S / (episode_s * (1.0 - 1.0 / (workers * PARALLEL_EFFICIENCY)))


@pytest.mark.parametrize("episode_s", [0.003, 0.008, 0.05, 0.5])
def test_two_workers_from_the_crossover_on(episode_s: float) -> None:
    n_star = crossover(episode_s, 2)
    below, above = max(1, int(n_star * 0.9)), int(n_star * 1.1) + 1
    assert choose_workers(below, episode_s, cpus=2) == 1
    assert choose_workers(above, episode_s, cpus=2) == 2
    assert predicted_wall(2, above, episode_s) < predicted_wall(1, above, episode_s)


def test_one_cpu_or_one_episode_means_one_worker() -> None:
    assert choose_workers(10**6, 0.01, cpus=1) == 1
    short = WORKER_START_S / 2  # one episode shorter than the start-up is never worth a pool
    assert choose_workers(1, short, cpus=4) == 1


def test_a_run_without_workers_records_its_measured_choice(tmp_path: Path) -> None:
    common = ["run", str(HIGHWAY), "--seed", "3", "--episodes", "40", "--planner", "sos", "mean"]
    assert main([*common, "--out", str(tmp_path / "auto"), "--no-progress", "--no-logs"]) == 0
    assert (
        main([*common, "--out", str(tmp_path / "two"), "--no-progress", "--no-logs", "--workers", "2"]) == 0
    )
    summary = json.loads((tmp_path / "auto" / "summary.json").read_text())
    model = summary["worker_model"]
    assert model["episode_s"] > 0 and model["start_s"] == WORKER_START_S
    # the recorded choice is the model's for the episodes left after the timed ones
    assert summary["workers"] in (1, 2)
    assert json.loads((tmp_path / "auto" / "run.json").read_text())["workers"] is None
    timing = {"wall_time", "planning_time"}
    auto, two = (read_jsonl(tmp_path / d / "episodes.jsonl") for d in ("auto", "two"))
    assert [{f: v for f, v in r.items() if f not in timing} for r in auto] == [
        {f: v for f, v in r.items() if f not in timing} for r in two
    ]
