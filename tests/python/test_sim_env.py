"""LaneChangeEnv on real highway-env 1.12: registration, placement, collisions, tracking."""

from __future__ import annotations

import math
import random
from pathlib import Path

import deltalane
import gymnasium as gym
import numpy as np
import pytest
from deltalane.sim import ENV_ID, LaneChangeEnv, register
from deltalane.sim.footprint import Rect, clearance, overlap, overlap_and_clearance
from deltalane.sim.tracking import PlanReference
from deltalane.sim.vehicles import ScriptedVehicle, resize
from gymnasium.utils.env_checker import check_env
from highway_env import utils
from highway_env.road.road import Road, RoadNetwork
from highway_env.vehicle.behavior import IDMVehicle
from highway_env.vehicle.kinematics import Vehicle

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
HIGHWAY = SCENARIOS / "highway_lane_change.toml"


def play(env: LaneChangeEnv, seed: int, k: int, action=None) -> list[dict]:
    """The infos of one episode, reset included."""
    _, info = env.reset(seed=seed, options={"sample": k})
    infos = [info]
    done = False
    while not done:
        _, _, terminated, truncated, info = env.step(action)
        infos.append(info)
        done = terminated or truncated
    return infos


# --- registration and the gymnasium API ---------------------------------------------------------------


def test_registered_id_passes_the_gymnasium_checker(scenario: deltalane.Scenario) -> None:
    register()  # idempotent: already registered by the import
    assert ENV_ID in gym.registry
    env = gym.make(ENV_ID, scenario=HIGHWAY)
    try:
        assert isinstance(env.unwrapped, LaneChangeEnv)
        check_env(env.unwrapped, skip_render_check=True)
        obs, info = env.reset(seed=3, options={"sample": 2})
        assert obs.shape == (1 + 3, 7) and obs in env.observation_space
        assert info["eta"] == scenario.sample(3, 2)["eta"]
        assert env.unwrapped.config["tracking"] == "controller"  # no plan: actions drive the ego
        steps, done = 0, False
        while not done:  # through gymnasium's wrappers (passive checker), with random actions
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            steps += 1
            done = terminated or truncated
        # random steering may leave the road, which ends the episode
        assert (truncated and not info["off_road"]) or (terminated and info["off_road"])
        env.reset(seed=3, options={"sample": 2})
        steps, done = 0, False
        while not done:  # straight ahead: the whole horizon
            obs, reward, terminated, truncated, info = env.step(np.zeros(2, dtype=np.float32))
            steps += 1
            done = terminated or truncated
        assert truncated and not terminated and not info["off_road"]
        assert steps == round((scenario.tf - scenario.t0) * 15) == 60
        assert info["t"] == pytest.approx(scenario.tf)
    finally:
        env.close()


def test_config_follows_highway_env_conventions(scenario: deltalane.Scenario) -> None:
    config = LaneChangeEnv.default_config()
    assert config["simulation_frequency"] == config["policy_frequency"] == 15
    env = LaneChangeEnv(scenario, config={"observation": {"type": "Kinematics", "vehicles_count": 4}})
    try:
        obs, _ = env.reset(seed=0)  # highway-env's own observation also works
        assert obs.shape == (4, 5)
        assert env.road.network.get_lane(("0", "1", 1)).position(0.0, 0.0)[1] == 4.0
        assert env.road.network.get_lane(("0", "1", 1)).width == scenario.road().lane_width
    finally:
        env.close()


def test_reset_without_seed_takes_the_next_sample(scenario: deltalane.Scenario) -> None:
    env = LaneChangeEnv(scenario)
    try:
        _, info = env.reset()
        assert (info["seed"], info["sample"]) == (0, 0)
        _, info = env.reset(seed=5)
        assert (info["seed"], info["sample"]) == (5, 0)
        _, info = env.reset()
        assert (info["seed"], info["sample"]) == (5, 1)
        assert info["eta"] == scenario.sample(5, 1)["eta"]
    finally:
        env.close()


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"vehicles": "random"}, ["vehicles='random'", "'scripted'", "'idm'"]),
        ({"tracking": "perfect"}, ["tracking='perfect'", "'ideal'", "'controller'"]),
        ({"config": {"policy_frequency": 5}}, ["policy_frequency=5", "equal"]),
        ({"config": {"duration": -1.0}}, ["duration=-1.0"]),
        ({"plan": "sos"}, ["plan='sos'", "deltalane.Plan"]),
        ({"config": {"controller": {"gain": 1.0}}}, ["controller", "'gain'", "'blend_acceleration'"]),
    ],
)
def test_bad_arguments_are_named(scenario: deltalane.Scenario, kwargs: dict, words: list[str]) -> None:
    with pytest.raises(deltalane.DeltalaneError) as err:
        LaneChangeEnv(scenario, **kwargs)
    for word in words:
        assert word in str(err.value)


def test_bad_seed_and_scenario_without_road(scenario: deltalane.Scenario) -> None:
    env = LaneChangeEnv(scenario)
    with pytest.raises(deltalane.DeltalaneError, match=r"options\[\"sample\"\]=-1"):
        env.reset(seed=0, options={"sample": -1})
    with pytest.raises(deltalane.DeltalaneError, match="needs a \\[road\\]"):
        LaneChangeEnv(SCENARIOS / "example_a.toml")


# --- geometry against highway-env's own ---------------------------------------------------------------


def _sampled_distance(a: Rect, b: Rect) -> float:
    """Minimum distance [m] from 400 points of a's boundary to b's edges (an upper bound on the clearance)."""
    ca, cb = np.array(a.corners() + a.corners()[:1]), np.array(b.corners() + b.corners()[:1])
    u = np.linspace(0.0, 1.0, 101)[:, None]
    points = np.concatenate([ca[i] + u * (ca[i + 1] - ca[i]) for i in range(4)])
    best = np.inf
    for i in range(4):
        q0, d = cb[i], cb[i + 1] - cb[i]
        w = np.clip((points - q0) @ d / (d @ d), 0.0, 1.0)[:, None]
        best = min(best, float(np.min(np.linalg.norm(points - (q0 + w * d), axis=1))))
    return best


def test_footprint_geometry_agrees_with_highway_env() -> None:
    rng = random.Random(11)
    road = Road(RoadNetwork.straight_road_network(2, length=200.0))
    hits = 0
    for _ in range(400):
        rects = [
            Rect(
                rng.uniform(-4, 4),
                rng.uniform(-3, 3),
                rng.uniform(-0.6, 0.6),
                rng.uniform(3, 7),
                rng.uniform(1.5, 2.5),
            )
            for _ in range(2)
        ]
        a, b = rects
        vehicles = [resize(Vehicle(road, [r.x, r.y], r.heading, 0.0), r.length, r.width) for r in rects]
        polygons = [v.polygon() for v in vehicles]
        theirs = utils.are_polygons_intersecting(polygons[0], polygons[1], np.zeros(2), np.zeros(2))[0]
        assert overlap(a, b) == theirs
        ours, hers = np.array(a.corners()), polygons[0][:4]  # the same corners (theirs run clockwise)
        assert np.allclose(ours[np.lexsort(ours.T)], hers[np.lexsort(hers.T)])
        hits += theirs
        # Clearance: densely sampled boundary points to the other rectangle's edges, both ways.
        brute = min(_sampled_distance(a, b), _sampled_distance(b, a))
        assert overlap_and_clearance(a, b) == (overlap(a, b), clearance(a, b))
        if theirs:
            assert clearance(a, b) == 0.0
        else:
            assert clearance(a, b) > 0.0
            assert brute - 0.01 <= clearance(a, b) <= brute + 1e-9
    assert 50 < hits < 350  # both outcomes are exercised


# --- the diagonal pitfall -----------------------------------------------------------------------------


@pytest.mark.parametrize("speed", [0.0, 25.0])
def test_resized_vehicles_collide_only_with_their_diagonal_updated(speed: float) -> None:
    """Two 10 m vehicles 9 m apart overlap by 1 m; with the default 5 m size they would not."""
    outcomes = {}
    for update in (False, True):
        road = Road(RoadNetwork.straight_road_network(2, length=1000.0))
        a = Vehicle(road, [100.0, 0.0], 0.0, speed)
        b = Vehicle(road, [109.0, 0.0], 0.0, speed)
        assert not overlap(Rect(100.0, 0.0, 0.0, 5.0, 2.0), Rect(109.0, 0.0, 0.0, 5.0, 2.0))
        for v in (a, b):
            if update:
                resize(v, 10.0, 2.0)
            else:
                v.LENGTH, v.WIDTH = 10.0, 2.0
        road.vehicles = [a, b]
        touching = utils.are_polygons_intersecting(a.polygon(), b.polygon(), np.zeros(2), np.zeros(2))[0]
        assert touching and overlap(Rect(100.0, 0.0, 0.0, 10.0, 2.0), Rect(109.0, 0.0, 0.0, 10.0, 2.0))
        road.step(1 / 15)
        outcomes[update] = (a.crashed, b.crashed)
    assert outcomes[True] == (True, True)
    # highway-env 1.12: the circle pre-check with the stale diagonal (5.39 m) skips the rectangle test.
    assert outcomes[False] == (False, False)


def test_sampled_vehicles_are_resized_with_their_diagonal(scenario: deltalane.Scenario) -> None:
    for vehicles in ("scripted", "idm"):
        env = LaneChangeEnv(scenario, vehicles=vehicles)
        try:
            env.reset(seed=2, options={"sample": 9})
            sample = scenario.sample(2, 9)["vehicles"]
            assert [v.name for v in env.others] == [s["name"] for s in sample]
            for v, s in zip(env.others, sample, strict=True):
                assert isinstance(v, ScriptedVehicle if vehicles == "scripted" else IDMVehicle)
                assert (v.LENGTH, v.WIDTH, v.speed) == (s["length"], s["width"], s["speed"])
                assert v.diagonal == pytest.approx(math.hypot(s["length"], s["width"]), abs=1e-12)
                assert list(v.position) == [s["x1"], s["x2"]]
            ego = scenario.ego()
            assert (env.vehicle.LENGTH, env.vehicle.WIDTH) == (ego["length"], ego["width"])
            assert env.vehicle.diagonal == pytest.approx(math.hypot(ego["length"], ego["width"]))
        finally:
            env.close()


# --- collisions ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("k", [0, 1, 2])
def test_ego_that_ignores_obstacles_crashes_into_the_leader(scenario: deltalane.Scenario, k: int) -> None:
    """No plan: straight on in lane 0 at 25 m/s into the 18 m/s leader (8 s so every sample reaches it)."""
    env = LaneChangeEnv(scenario, plan=None, config={"duration": 8.0})
    try:
        infos = play(env, seed=4, k=k)
    finally:
        env.close()
    assert infos[0]["fallback"] and infos[0]["fallback_reason"] == "no plan"
    assert all(i["ego"]["y"] == 0.0 for i in infos)
    leader = next(v for v in scenario.sample(4, k)["vehicles"] if v["name"] == "leader")
    ego = scenario.ego()
    contact = (leader["x1"] - (ego["length"] + leader["length"]) / 2) / (ego["speed"] - leader["speed"])
    last = infos[-1]
    assert last["crashed"] and last["collision_vehicle"] == "leader"
    dt = 1 / 15
    assert contact - 1e-9 <= last["collision_time"] < contact + dt + 1e-9  # first step at or after contact
    at = next(i for i in infos if i["t"] == last["collision_time"])
    row = next(v for v in at["vehicles"] if v["name"] == "leader")
    assert row["overlap"] and row["clearance"] == 0.0 and row["model_inside"]
    before = next(i for i in infos if abs(i["t"] - (last["collision_time"] - dt)) < 1e-9)
    assert (
        not before["crashed"] and not next(v for v in before["vehicles"] if v["name"] == "leader")["overlap"]
    )


# --- placement and tracking ---------------------------------------------------------------------------


@pytest.mark.parametrize(("seed", "k"), [(0, 0), (1, 17), (9, 3)])
def test_scripted_vehicles_are_where_the_model_says(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan, seed: int, k: int
) -> None:
    sample = scenario.sample(seed, k)
    eta = [sample["eta"][p["name"]] for p in scenario.params()]
    vehicle_obstacles = [j for j, o in enumerate(scenario.obstacles()) if o["kind"] == "vehicle"]
    lane_width = scenario.road().lane_width
    env = LaneChangeEnv(scenario, plan=sos_plan, vehicles="scripted")
    try:
        _, info = env.reset(seed=seed, options={"sample": k})
        assert info["eta"] == sample["eta"]
        for n in range(env.n_steps + 1):
            t = scenario.t0 + n / 15
            assert env.t == pytest.approx(t, abs=1e-12)
            for v, s, j in zip(env.others, sample["vehicles"], vehicle_obstacles, strict=True):
                assert v.position[0] == pytest.approx(s["x1"] + s["speed"] * (t - scenario.t0), abs=1e-9)
                assert v.position[1] == s["x2"] == s["lane"] * lane_width
                assert v.heading == 0.0 and v.speed == s["speed"]
                # highway-env's closest-lane search (skipped when it moves) still finds its lane
                assert v.lane_index == env.road.network.get_closest_lane_index(v.position, v.heading)
                assert v.lane_index == ("0", "1", s["lane"])
                centre = [float(v.position[0]), float(v.position[1])]
                assert scenario.contains(j, centre, t, eta)  # the model's obstacle is there …
                reach = (s["length"] + scenario.ego()["length"]) / 2
                rear_contact = [centre[0] - reach + 0.01, centre[1]]
                assert scenario.contains(j, rear_contact, t, eta)  # … covers a touching ego …
                assert not scenario.contains(j, [centre[0] - 3 * reach, centre[1]], t, eta)  # … and no more
            if n < env.n_steps:
                env.step(None)
    finally:
        env.close()


def test_ideal_tracking_puts_the_ego_on_the_plan(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan
) -> None:
    reference = PlanReference(sos_plan)
    env = LaneChangeEnv(scenario, plan=sos_plan, tracking="ideal")
    try:
        infos = play(env, seed=0, k=0)
        with pytest.raises(
            deltalane.DeltalaneError, match="under tracking='ideal' the ego is set on its plan"
        ):
            env.step(np.array([1.0, 1.0], dtype=np.float32))  # an action is refused, not ignored
    finally:
        env.close()
    assert not infos[0]["fallback"]
    heading_max = scenario.ego()["heading_max"]
    for info in infos:
        t, ego = info["t"], info["ego"]
        x1, x2 = sos_plan.position(t)
        assert (ego["x"], ego["y"]) == (x1, x2)
        v1, v2 = reference.velocity(t)
        assert ego["heading"] == math.atan2(v2, v1) and ego["speed"] == math.hypot(v1, v2)
        assert abs(ego["heading"]) <= heading_max + 1e-9
        assert ego["tracking_error"] == 0.0
    assert len(infos) == 61 and infos[-1]["t"] == pytest.approx(scenario.tf)
    assert infos[-1]["ego"]["y"] == pytest.approx(scenario.goal_spec().point[1], abs=1e-6)


def test_controller_tracking_drives_the_bicycle_model(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan
) -> None:
    env = LaneChangeEnv(scenario, plan=sos_plan, tracking="controller")
    try:
        _, info = env.reset(seed=0, options={"sample": 0})
        assert type(env.vehicle).__name__ == "EgoVehicle"
        assert (info["ego"]["x"], info["ego"]["y"], info["ego"]["speed"]) == (
            0.0,
            0.0,
            scenario.ego()["speed"],
        )
        cross, errors = [], []
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(None)
            done = terminated or truncated
            cross.append(abs(env.controller.errors(env.vehicle, env.t)[1]))
            errors.append(info["ego"]["tracking_error"])
            assert isinstance(env.action_type.last_action, np.ndarray)  # through ContinuousAction
    finally:
        env.close()
    assert max(cross) < 0.05  # the course is set by the steering within a step: lateral tracking is tight …
    # … and along the track the plan's first piece starts at 26.8 m/s, the ego at 25 m/s: with
    # |a| ≤ 5 m/s² at 15 Hz no motion stays closer than 0.379 m (Σ of the speed deficits · dt)
    v1, v2 = sos_plan.velocity(scenario.t0)
    deficit = math.hypot(v1, v2) - scenario.ego()["speed"]
    steps = math.ceil(deficit / (5.0 / 15.0))
    least = sum(deficit - 5.0 / 15.0 * k for k in range(steps)) / 15.0
    assert least <= max(errors) < least + 0.05
    assert info["ego"]["y"] == pytest.approx(scenario.goal_spec().point[1], abs=0.5)


@pytest.mark.parametrize("tracking", ["ideal", "controller"])
def test_recent_states_are_kept_and_drawn_with_show_trajectories(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan, tracking: str
) -> None:
    """highway-env copies a vehicle into its history with Vehicle's constructor arguments; the
    planned ego and the scripted vehicles have others, and are copied as plain Vehicles."""
    env = LaneChangeEnv(
        scenario,
        plan=sos_plan,
        tracking=tracking,
        config={"show_trajectories": True},
        render_mode="rgb_array",
    )
    try:
        env.reset(seed=0)
        for _ in range(10):
            env.step(None)
        for v in (env.vehicle, *env.others):
            assert len(v.history) == 10
            assert v.history[0].position.tolist() == v.position.tolist()  # the newest first
        frame = env.render()
        assert frame.shape == (200, 1200, 3) and frame.std() > 0
    finally:
        env.close()
