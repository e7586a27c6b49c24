"""The ``mobil`` baseline in the highway scenario, with the real highway-env: highway-env's
IDM/MOBIL ego routed to the goal lane changes lane once MOBIL's safety criterion allows it."""

from __future__ import annotations

import deltalane
from deltalane._core import clopper_pearson_interval
from deltalane.sim.mobil import MobilEgo, MobilLaneChangeEnv
from deltalane.sim.play import play

EPISODES, SEED, RUN_OUT = 40, 5, 3.0


def _lane_change_times(scenario: deltalane.Scenario, duration: float) -> list[float | None]:
    env = MobilLaneChangeEnv(scenario, vehicles="scripted", config={"duration": duration})
    goal = scenario.goal_lane()
    times = []
    try:
        for k in range(EPISODES):
            trace, info = play(env, SEED, k)
            assert info["collision_time"] is None and not info["off_road"]
            rows = trace.rows()
            times.append(next((r["t"] for r in rows if scenario.lane_of(r["ego"]["y"]) == goal), None))
    finally:
        env.close()
    return times


def test_mobil_changes_lane_once_its_safety_criterion_allows_it(scenario: deltalane.Scenario) -> None:
    # With the run-out after tf, MOBIL reaches the goal lane in most episodes (a lower
    # Clopper–Pearson bound above 1/2), without a collision: it waits for the faster follower
    # in the goal lane to pass (merging ahead of it would impose more than
    # LANE_CHANGE_MAX_BRAKING_IMPOSED on it) and then merges behind it, after tf.
    times = _lane_change_times(scenario, scenario.tf - scenario.t0 + RUN_OUT)
    changed = [t for t in times if t is not None]
    lo, _ = clopper_pearson_interval(len(changed), EPISODES, 0.95)
    assert lo > 0.5, times
    assert min(changed) > scenario.tf  # never within the horizon: the gap is not safe by MOBIL's criterion
    assert MobilEgo.LANE_CHANGE_MAX_BRAKING_IMPOSED == 2.0  # highway-env's b_safe, unchanged
