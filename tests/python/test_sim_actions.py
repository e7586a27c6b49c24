"""highway-env's standard actions and observations in ``deltalane/LaneChange-v0``, with the real
highway-env: the default scenario, meta-actions, every observation type, off-road episodes."""

from __future__ import annotations

import sys
from pathlib import Path

import deltalane
import gymnasium as gym
import numpy as np
import pytest
from deltalane.sim import ENV_ID
from deltalane.sim.tracking import PlannedEgo
from highway_env.vehicle.controller import MDPVehicle
from highway_env.vehicle.kinematics import Vehicle

ROOT = Path(__file__).resolve().parents[2]
OBSERVATIONS = ("Scene", "Kinematics", "OccupancyGrid", "TimeToCollision")


def test_make_without_a_scenario_plays_the_default_highway(scenario: deltalane.Scenario) -> None:
    env = gym.make(ENV_ID)
    try:
        sc = env.unwrapped.scenario
        assert sc.name == scenario.name and sc.hash == scenario.hash  # the shipped file, built in
        assert env.unwrapped.config["tracking"] == "controller"  # no plan: the actions drive
        obs, info = env.reset(seed=1, options={"sample": 4})
        assert info["eta"] == scenario.sample(1, 4)["eta"] and obs in env.observation_space
    finally:
        env.close()


def test_meta_actions_drive_an_mdp_ego_into_the_goal_lane(scenario: deltalane.Scenario) -> None:
    env = gym.make(
        ENV_ID, scenario=scenario, tracking="controller", config={"action": {"type": "DiscreteMetaAction"}}
    )
    try:
        env.reset(seed=0, options={"sample": 0})
        ego = env.unwrapped.vehicle
        assert isinstance(ego, MDPVehicle) and ego.crashed is False
        lane_right = env.unwrapped.action_type.actions_indexes["LANE_RIGHT"]
        _, _, _, _, info = env.step(lane_right)
        assert ego.target_lane_index[2] == 1  # the meta-action was taken
        for _ in range(30):
            _, _, terminated, truncated, info = env.step(env.unwrapped.action_type.actions_indexes["IDLE"])
        assert scenario.lane_of(info["ego"]["y"]) == 1 and not info["off_road"]
        with pytest.raises(
            deltalane.DeltalaneError, match="the plan controller drives with ContinuousAction"
        ):
            env.step(None)
    finally:
        env.close()


@pytest.mark.parametrize("tracking", ["ideal", "controller"])
@pytest.mark.parametrize("observation", OBSERVATIONS)
def test_every_observation_type_observes_every_ego(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan, tracking: str, observation: str
) -> None:
    env = gym.make(
        ENV_ID,
        scenario=scenario,
        plan=sos_plan,
        tracking=tracking,
        config={"observation": {"type": observation}},
    )
    try:
        obs, _ = env.reset(seed=0)
        assert obs in env.observation_space
        ego = env.unwrapped.vehicle
        assert isinstance(ego, PlannedEgo if tracking == "ideal" else Vehicle)
        for _ in range(5):
            obs, *_ = env.step(None)
            assert obs in env.observation_space and np.all(np.isfinite(obs))
    finally:
        env.close()


def test_time_to_collision_offers_the_plan_driven_egos_own_speed(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan
) -> None:
    env = gym.make(
        ENV_ID, scenario=scenario, plan=sos_plan, config={"observation": {"type": "TimeToCollision"}}
    )
    try:
        env.reset(seed=0)
        ego = env.unwrapped.vehicle
        assert (
            ego.index_to_speed(ego.speed_index)
            == ego.speed
            == pytest.approx(np.hypot(*sos_plan.velocity(0.0)))
        )
    finally:
        env.close()


def test_an_action_under_ideal_tracking_is_refused(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan
) -> None:
    env = gym.make(ENV_ID, scenario=scenario, plan=sos_plan)
    try:
        assert env.unwrapped.config["tracking"] == "ideal"
        env.reset(seed=0)
        with pytest.raises(deltalane.DeltalaneError, match="takes no action"):
            env.step(np.zeros(2, dtype=np.float32))
        env.step(None)
    finally:
        env.close()


def test_driving_off_the_road_ends_the_episode_and_says_so(scenario: deltalane.Scenario) -> None:
    road = scenario.road()
    edge = road.lane_centre(road.lanes - 1) + road.lane_width / 2
    env = gym.make(ENV_ID, scenario=scenario)
    try:
        env.reset(seed=0)
        steps, infos, done = 0, [], False
        while not done:  # full throttle, full right steering
            _, _, terminated, truncated, info = env.step(np.ones(2, dtype=np.float32))
            infos.append(info)
            steps, done = steps + 1, terminated or truncated
        assert terminated and not truncated and steps < 60
        assert info["off_road"] and info["ego"]["y"] > edge
        first = next(i for i in infos if i["off_road"])
        assert first["off_road_time"] == first["t"] and first["ego"]["y"] > edge
        assert all(not i["off_road"] and i["ego"]["y"] <= edge for i in infos[: infos.index(first)])
    finally:
        env.close()
    env = gym.make(ENV_ID, scenario=scenario, config={"terminate_off_road": False})
    try:
        env.reset(seed=0)
        for _ in range(60):
            _, _, terminated, truncated, info = env.step(np.ones(2, dtype=np.float32))
        assert truncated and not terminated and info["off_road"]  # flagged, not ended
    finally:
        env.close()


def test_a_policy_episode_is_summarised_as_any_other(scenario: deltalane.Scenario) -> None:
    from deltalane.sim.policy import run_policy_episode

    sys.path.insert(0, str(ROOT))
    try:
        from tests.plugins import GapPolicy
    finally:
        sys.path.remove(str(ROOT))
    episode = run_policy_episode(scenario, GapPolicy(), seed=0, k=2)
    assert (episode["planner"], episode["plan_status"], episode["tracking"]) == (
        "GapPolicy",
        "Online",
        "policy",
    )
    assert not episode["fallback"] and episode["steps"] == 60 and len(episode["trace"]) == 61
    assert scenario.lane_of(episode["trace"][-1]["ego"]["y"]) == scenario.goal_lane()
    assert all(row["ego"]["tracking_error"] == 0.0 for row in episode["trace"])  # no reference to track


@pytest.mark.parametrize("observation", OBSERVATIONS)
def test_every_observation_type_observes_the_mobil_ego(
    scenario: deltalane.Scenario, observation: str
) -> None:
    from deltalane.sim.mobil import MobilLaneChangeEnv

    env = MobilLaneChangeEnv(scenario, config={"observation": {"type": observation}})
    try:
        obs, _ = env.reset(seed=0)
        for _ in range(5):
            obs, *_ = env.step(None)
            assert obs in env.observation_space
        with pytest.raises(deltalane.DeltalaneError, match="the mobil ego drives itself"):
            env.step(1)
    finally:
        env.close()
