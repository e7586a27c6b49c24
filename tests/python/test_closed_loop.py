"""Replanning is never worse than playing the plan open-loop, on the same episodes.

Both drivers play the same samples of one seed (episode k is the same traffic), so each outcome
is compared pair by pair with McNemar's exact one-sided test (``deltalane.campaign.paired``):

* with ``scripted`` vehicles (the model's own motion), replanning sos must not collide
  significantly more often than open-loop sos (one-sided p ≥ α). On this scenario it collides
  significantly less often: open-loop plans end slower than the follower, which rear-ends the
  ego in the run-out, and the replans keep driving;
* with ``idm`` vehicles it must not collide significantly more often either, nor reach the goal
  significantly less often.

α = 0.01, decided before the runs; the episode count is small so the test stays fast, which
only makes a "worse" verdict harder to reach, never easier.

On the highway open-loop sos already has no collision with ``idm`` vehicles, so replanning cannot
do better there. ``highway_slow_truck.toml`` adds a slow truck ahead in the target lane: ``idm``
traffic brakes behind it, which the prior model (constant speeds) cannot foresee, and the
open-loop ego runs into the braking vehicle. Replanning observes the braking and must collide
significantly less often (one-sided p < α). 40 episodes: at the ≈ 40 % open-loop collision rate
measured on another seed, about 16 discordant pairs are expected and 7 suffice (0.5⁷ < α).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from deltalane.campaign import read_jsonl
from deltalane.campaign.paired import paired
from deltalane.cli import main

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
HIGHWAY = SCENARIOS / "highway_lane_change.toml"
SLOW_TRUCK = SCENARIOS / "highway_slow_truck.toml"
SEED, EPISODES, DELTA, PERIOD, ALPHA = 4, 16, 0.01, 1.0, 0.01


def rows(
    out: Path, vehicles: str, *extra: str, scenario: Path = HIGHWAY, episodes: int = EPISODES
) -> list[dict]:
    argv = ["run", str(scenario), "--seed", str(SEED), "--episodes", str(episodes), "--delta", str(DELTA)]
    argv += ["--planner", "sos", "--vehicles", vehicles, "--out", str(out), "--no-progress", "--no-logs"]
    assert main([*argv, *extra]) == 0
    return sorted(read_jsonl(out / "episodes.jsonl"), key=lambda r: r["k"])


@pytest.mark.parametrize("vehicles", ["scripted", "idm"])
def test_replanning_is_never_worse_than_open_loop(tmp_path: Path, vehicles: str) -> None:
    open_loop = rows(tmp_path / "open", vehicles)
    replan = rows(tmp_path / "replan", vehicles, "--replan-every", str(PERIOD))
    assert [r["k"] for r in open_loop] == [r["k"] for r in replan] == list(range(EPISODES))
    assert all(r["replans"] > 0 for r in replan) and not any(r["replans"] for r in open_loop)
    collisions = paired(
        [r["footprint_overlap_any"] for r in open_loop], [r["footprint_overlap_any"] for r in replan]
    )
    goal = paired([r["goal_reached"] for r in open_loop], [r["goal_reached"] for r in replan])
    assert collisions.p_more >= ALPHA, f"replanning collides more often: {collisions}"
    assert goal.p_less >= ALPHA, f"replanning reaches the goal less often: {goal}"
    if vehicles == "scripted":
        assert collisions.p_less < ALPHA, f"replanning should remove the run-out collisions: {collisions}"


def test_replanning_sees_the_braking_that_open_loop_cannot(tmp_path: Path) -> None:
    episodes = 40
    open_loop = rows(tmp_path / "open", "idm", scenario=SLOW_TRUCK, episodes=episodes)
    replan = rows(
        tmp_path / "replan", "idm", "--replan-every", str(PERIOD), scenario=SLOW_TRUCK, episodes=episodes
    )
    collisions = paired(
        [r["footprint_overlap_any"] for r in open_loop], [r["footprint_overlap_any"] for r in replan]
    )
    goal = paired([r["goal_reached"] for r in open_loop], [r["goal_reached"] for r in replan])
    assert collisions.p_less < ALPHA, f"replanning should collide less often: {collisions}"
    assert goal.p_less >= ALPHA, f"replanning reaches the goal less often: {goal}"
