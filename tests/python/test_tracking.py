"""The plan controller keeps the ego inside the tube its certificate covers.

``scenarios/highway_lane_change_tracked.toml`` states ``[ego] tracking_margin``
m = 0.3 m; its certified sos plan is driven by the controller in highway-env
(the real simulator, IDM and scripted vehicles), and the distance from the
ego's centre to the plan at the same instant stays within m over [t0, tf]
until a crash (a crashed ego brakes whatever it is told).
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import deltalane
import pytest
from deltalane._core import EpisodeTrace
from deltalane.sim.env import LaneChangeEnv
from deltalane.sim.play import episode_summary, play

ROOT = Path(__file__).resolve().parents[2]
TRACKED = ROOT / "scenarios" / "highway_lane_change_tracked.toml"
SEEDS, SAMPLES = (0, 1, 2), 4


@pytest.fixture(scope="module")
def tracked() -> deltalane.Scenario:
    return deltalane.load_scenario(TRACKED)


@pytest.mark.parametrize("delta", [0.01, 0.05])
@pytest.mark.parametrize("vehicles", ["idm", "scripted"])
def test_controller_keeps_a_certified_plan_within_the_stated_margin(
    tracked: deltalane.Scenario, vehicles: str, delta: float
) -> None:
    margin = tracked.ego()["tracking_margin"]
    plan = deltalane.plan(tracked, delta=delta, planner="sos")
    assert plan.status == "Certified", plan.message
    env = LaneChangeEnv(tracked, plan=plan, vehicles=vehicles, tracking="controller")
    try:
        for seed in SEEDS:
            for k in range(SAMPLES):
                trace, info = play(env, seed, k)
                row = episode_summary(env, trace, info, seed, k)
                horizon = trace.rows()[: env.n_steps + 1]
                for r in horizon:
                    if r["ego"]["crashed"]:
                        break
                    x1, x2 = plan.position(r["t"])  # the plan at the same instant, not the blend
                    error = math.hypot(r["ego"]["x"] - x1, r["ego"]["y"] - x2)
                    assert r["ego"]["tracking_error"] == pytest.approx(error, abs=1e-9)
                    assert error <= margin, (seed, k, r["t"], error)
                    assert abs(r["ego"]["heading"]) <= tracked.ego()["heading_max"] + 1e-9
                assert row["tracking_margin"] == margin
                assert row["tube_exceeded"] == (row["tube_exceeded_steps"] > 0)
                if row["sim_collision_time"] is None or row["sim_collision_time"] > tracked.tf:
                    assert not row["tube_exceeded"], (seed, k)
                    assert row["horizon_tracking_error"] == max(r["ego"]["tracking_error"] for r in horizon)
                    assert row["horizon_tracking_error"] <= margin
    finally:
        env.close()


def test_a_tube_exceeded_is_flagged_in_the_row(tracked: deltalane.Scenario) -> None:
    """The same episode, judged against a tube too thin for it, is flagged at every instant over it."""
    plan = deltalane.plan(tracked, planner="sos")
    env = LaneChangeEnv(tracked, plan=plan, vehicles="idm", tracking="controller")
    try:
        trace, info = play(env, 0, 0)
        errors = [r["ego"]["tracking_error"] for r in trace.rows()[: env.n_steps + 1]]
        row = episode_summary(env, trace, info, 0, 0)
    finally:
        env.close()
    assert row["tube_exceeded_steps"] == 0
    thin = min(e for e in errors if e > 0.0)  # a margin below every non-zero error
    over = sum(e > thin / 2 for e in errors)
    text = TRACKED.read_text().replace("tracking_margin = 0.3", f"tracking_margin = {thin / 2!r}")
    thin_scenario = deltalane.scenario_from_str(text, "thin.toml")
    env = LaneChangeEnv(thin_scenario, plan=plan, vehicles="idm", tracking="controller")
    try:
        trace, info = play(env, 0, 0)
        row = episode_summary(env, trace, info, 0, 0)
    finally:
        env.close()
    assert row["tube_exceeded"] and row["tube_exceeded_steps"] == over > 0


def test_ideal_tracking_never_leaves_the_tube(tracked: deltalane.Scenario) -> None:
    plan = deltalane.plan(tracked, planner="sos")
    env = LaneChangeEnv(tracked, plan=plan, vehicles="scripted", tracking="ideal")
    try:
        trace, info = play(env, 0, 0)
        row = episode_summary(env, trace, info, 0, 0)
    finally:
        env.close()
    assert row["max_tracking_error"] == 0.0 and not row["tube_exceeded"]


def test_within_the_tube_every_overlap_has_the_planned_point_in_the_model_set(
    tracked: deltalane.Scenario,
) -> None:
    """Containment with a margin: at every instant where the ego's footprint overlaps a vehicle
    while the ego is within the tube, its reference (the plan, then the run-out's lane keeping)
    is inside that vehicle's model set for the episode's η. The mean plan, driven on its own
    acceptance, and the run-out's scripted follower give overlaps to check."""
    margin = tracked.ego()["tracking_margin"]
    plan = deltalane.plan(tracked, planner="mean")
    env = LaneChangeEnv(tracked, plan=plan, vehicles="scripted", tracking="controller")
    checked = 0
    try:
        for k in range(20):
            trace, _ = play(env, 0, k)
            eta = [env.eta[name] for name in env.param_names]
            at_plan = EpisodeTrace(
                tracked,
                eta,
                (env.vehicle.LENGTH, env.vehicle.WIDTH),
                [(v.LENGTH, v.WIDTH) for v in env.others],
            )
            for r in trace.rows():
                within = r["ego"]["tracking_error"] <= margin
                if not within or not any(v["overlap"] for v in r["vehicles"]):
                    continue
                ref = r["ego"]["reference"]
                states = [(v["x"], v["y"], v["heading"], v["speed"], v["crashed"]) for v in r["vehicles"]]
                at_plan.record(r["t"], (ref[0], ref[1], 0.0, 0.0, False), ref, states)
                for v, planned in zip(r["vehicles"], at_plan.row(-1)["vehicles"], strict=True):
                    if v["overlap"]:
                        checked += 1
                        assert planned["model_inside"], (k, r["t"], v["name"])
    finally:
        env.close()
    assert checked > 0, "the test must see overlaps"


@pytest.mark.parametrize("margin", ["-0.1", "nan", "inf"])
def test_a_bad_margin_is_a_named_error_with_exit_code_2(tmp_path: Path, margin: str) -> None:
    bad = tmp_path / "bad_margin.toml"
    bad.write_text(TRACKED.read_text().replace("tracking_margin = 0.3", f"tracking_margin = {margin}"))
    with pytest.raises(deltalane.DeltalaneError, match="ego.tracking_margin"):
        deltalane.load_scenario(bad)
    done = subprocess.run(
        [sys.executable, "-m", "deltalane.cli", "scenario", "check", str(bad)], capture_output=True, text=True
    )
    assert done.returncode == 2
    assert "bad_margin.toml" in done.stderr and "ego.tracking_margin" in done.stderr
    assert "Traceback" not in done.stderr


def test_scenario_check_prints_the_tube() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "deltalane.cli", "scenario", "check", str(TRACKED)],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr
    assert "tracking margin 0.3 m (vehicle ego extents + 0.6 m per axis" in done.stdout
    assert "shrunk to [-0.7, 4.7]" in done.stdout
