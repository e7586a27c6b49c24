"""run_episode: one sampled highway-env episode as a plain, deterministic dict."""

from __future__ import annotations

import json
import math
from pathlib import Path

import deltalane
import pytest
from deltalane.sim import LaneChangeEnv, run_episode
from deltalane.sim.play import play, play_episode

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"


@pytest.fixture(scope="module")
def mean_plan(scenario: deltalane.Scenario) -> deltalane.Plan:
    plan = deltalane.plan(scenario, planner="mean")
    assert plan.accepted_by_planner and not plan.certified
    return plan


def test_same_inputs_give_the_same_dict(scenario: deltalane.Scenario, sos_plan: deltalane.Plan) -> None:
    first = run_episode(scenario, sos_plan, seed=12, k=3)
    run_episode(HIGHWAY, sos_plan, seed=12, k=4, tracking="controller")  # something else in between
    again = run_episode(HIGHWAY, sos_plan, seed=12, k=3)
    assert first == again
    assert json.dumps(first, allow_nan=False) == json.dumps(again, allow_nan=False)
    other = run_episode(scenario, sos_plan, seed=12, k=5)
    assert other["eta"] != first["eta"] and other["trace"] != first["trace"]


def test_summary_matches_its_trace(scenario: deltalane.Scenario, sos_plan: deltalane.Plan) -> None:
    r = run_episode(scenario, sos_plan, seed=1, k=0)
    assert (r["seed"], r["k"], r["eta"]) == (1, 0, scenario.sample(1, 0)["eta"])
    assert (r["planner"], r["plan_status"], r["fallback"]) == ("sos", "Certified", False)
    assert r["plan_length"] == sos_plan.length and r["planning_time"] == sos_plan.solve_time_s
    # the horizon's 61 rows, t0 and tf included, then the run-out's 45 (3 s at 15 Hz)
    assert r["steps"] == 60 + 45 and len(r["trace"]) == 106 and r["horizon_instants"] == 61
    assert r["trace"][0]["t"] == scenario.t0 and r["trace"][60]["t"] == pytest.approx(scenario.tf)
    assert r["trace"][-1]["t"] == pytest.approx(scenario.tf + 3.0)
    names = [v["name"] for v in scenario.sample(1, 0)["vehicles"]]
    assert list(r["min_clearance"]) == names
    for name in names:
        rows = [v for row in r["trace"] for v in row["vehicles"] if v["name"] == name]
        assert len(rows) == 106
        assert r["min_clearance"][name] == min(v["clearance"] for v in rows) >= 0.0
        assert {"x", "y", "length", "width", "clearance", "overlap", "model_inside"} <= set(rows[0])
    assert {"x", "y", "heading", "speed"} <= set(r["trace"][0]["ego"])
    # the certified plan's ego is hit, if at all, only in the run-out
    assert not r["sim_collision"] or r["sim_collision_time"] > scenario.tf
    assert not r["footprint_overlap_any"] or r["first_overlap_time"] > scenario.tf
    assert r["containment_violations"] == 0
    assert r["max_tracking_error"] == 0.0


def test_plans_that_must_not_be_followed_fall_back_to_the_lane(
    scenario: deltalane.Scenario, mean_plan: deltalane.Plan
) -> None:
    followed = run_episode(scenario, mean_plan, seed=0, k=0)
    assert not followed["fallback"] and followed["trace"][60]["ego"]["y"] == pytest.approx(4.0, abs=1e-6)
    strict = run_episode(scenario, mean_plan, seed=0, k=0, config={"baselines_need_certificate": True})
    nothing = run_episode(scenario, None, seed=0, k=0)
    for r, reason in ((strict, "mean plan not certified: NotCertified"), (nothing, "no plan")):
        assert r["fallback"] and r["fallback_reason"] == reason
        speed = scenario.ego()["speed"]
        for row in r["trace"]:
            assert row["ego"]["y"] == 0.0 and row["ego"]["heading"] == 0.0
            assert row["ego"]["x"] == pytest.approx(speed * (row["t"] - scenario.t0), abs=1e-9)
    assert nothing["planner"] is None and nothing["plan_status"] is None


def test_footprint_overlap_implies_model_containment(
    scenario: deltalane.Scenario, mean_plan: deltalane.Plan
) -> None:
    """48 sampled episodes of the mean plan (no risk bound: it collides now and then), scripted and ideal."""
    overlapping = crashes = 0
    for k in range(48):
        r = run_episode(scenario, mean_plan, seed=0, k=k)
        assert r["containment_violations"] == 0, (
            k,
            [row["violations"] for row in r["trace"] if row["violations"]],
        )
        for row in r["trace"]:
            for v in row["vehicles"]:
                assert not v["overlap"] or v["model_inside"]
        if r["footprint_overlap_any"]:
            overlapping += 1
            assert r["model_collision"] and r["min_clearance"][r["model_collision_vehicle"]] == 0.0
            # highway-env tests every pair each step: an overlap is a crash by then.
            assert r["sim_collision"] and r["sim_collision_time"] <= r["first_overlap_time"]
        if r["sim_collision"]:
            crashes += 1
            assert r["sim_collision_kind"] in ("intersecting", "predicted")
            assert r["sim_collision_vehicle"] in r["min_clearance"]
            assert not r["sim_without_model"]
    assert overlapping >= 1 and crashes >= overlapping  # the check above was exercised


def test_idm_vehicles_depart_from_the_model(scenario: deltalane.Scenario, sos_plan: deltalane.Plan) -> None:
    scripted = run_episode(scenario, sos_plan, seed=2, k=1, vehicles="scripted")
    idm = run_episode(scenario, sos_plan, seed=2, k=1, vehicles="idm")
    assert idm["eta"] == scripted["eta"] and idm["vehicles_mode"] == "idm"
    assert idm["trace"][0]["vehicles"] == scripted["trace"][0]["vehicles"]  # same start

    def final(r: dict, name: str) -> dict:
        return next(v for v in r["trace"][-1]["vehicles"] if v["name"] == name)

    # The follower (26 m/s) closes on the vehicle ahead (24 m/s): IDM brakes, the script does not.
    assert final(idm, "follower")["x"] < final(scripted, "follower")["x"] - 0.5
    assert final(idm, "follower")["speed"] < 26.0 == final(scripted, "follower")["speed"]


def test_controller_tracking_error_is_recorded(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan
) -> None:
    r = run_episode(scenario, sos_plan, seed=0, k=0, tracking="controller")
    errors = [row["ego"]["tracking_error"] for row in r["trace"]]
    assert errors[0] == pytest.approx(0.0, abs=1e-12) and r["max_tracking_error"] == max(errors) > 0.1
    for i, row in enumerate(r["trace"]):
        ref = row["ego"]["reference"]
        if i <= 60:  # the horizon; then the run-out's lane keeping
            assert ref == pytest.approx(list(sos_plan.position(row["t"])), abs=1e-12)
        assert row["ego"]["tracking_error"] == pytest.approx(
            math.hypot(row["ego"]["x"] - ref[0], row["ego"]["y"] - ref[1]), abs=1e-12
        )


def test_bad_modes_are_named(scenario: deltalane.Scenario) -> None:
    with pytest.raises(deltalane.DeltalaneError, match="vehicles='scripted '"):
        run_episode(scenario, None, 0, 0, vehicles="scripted ")
    with pytest.raises(deltalane.DeltalaneError, match="tracking='pid'.*'ideal', 'controller'"):
        run_episode(scenario, None, 0, 0, tracking="pid")


def _row(info: dict) -> dict:
    """A step's row of the trace, from gymnasium's ``info``."""
    return {key: info[key] for key in ("t", "ego", "vehicles", "inside", "violations")}


@pytest.mark.parametrize("tracking", ["ideal", "controller"])
def test_advance_takes_the_steps_that_step_takes(
    scenario: deltalane.Scenario, mean_plan: deltalane.Plan, tracking: str
) -> None:
    """The harness's loop (advance) and gymnasium's (step(None)) play the same episode; a crash included."""
    crashed = False
    for k in (5, 6, 9):
        env = LaneChangeEnv(scenario, plan=mean_plan, tracking=tracking)
        _, info = env.reset(seed=0, options={"sample": k})
        by_step, done = [_row(info)], False
        while not done:
            _, _, terminated, truncated, info = env.step(None)
            by_step.append(_row(info))
            done = terminated or truncated
        trace, last = play(env, 0, k, run_out=0.0)  # gymnasium's episode ends at tf
        assert trace.rows() == by_step and last == info
        crashed = crashed or last["crashed"]
    assert crashed or tracking == "controller"  # with ideal tracking the mean plan hits a vehicle in sample 6


def test_a_reused_environment_plays_as_a_fresh_one(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan, mean_plan: deltalane.Plan
) -> None:
    """A campaign worker keeps one environment per planner and resets it for each episode."""
    for plan, vehicles in ((sos_plan, "scripted"), (mean_plan, "idm")):
        env = LaneChangeEnv(scenario, plan=plan, vehicles=vehicles)
        for k in (4, 0, 4, 7):
            fresh = run_episode(scenario, plan, seed=9, k=k, vehicles=vehicles)
            assert play_episode(env, 9, k) == fresh


def test_the_trace_columns_are_its_rows(scenario: deltalane.Scenario, mean_plan: deltalane.Plan) -> None:
    """What the log reads (columns, violations) is what the rows say, step for step."""
    env = LaneChangeEnv(scenario, plan=mean_plan)
    trace, _ = play(env, 0, 6)  # the mean plan overlaps a vehicle in sample 6
    rows, columns = trace.rows(), trace.columns()
    n, m = len(rows), len(trace.vehicle_names)
    assert columns["t"].tolist() == [row["t"] for row in rows]
    assert columns["ego"].shape == (n, 5) and columns["vehicles"].shape == (n, m, 5)
    for k, row in enumerate(rows):
        e = row["ego"]
        assert columns["ego"][k].tolist() == [e["x"], e["y"], e["heading"], e["length"], e["width"]]
        for i, v in enumerate(row["vehicles"]):
            assert columns["vehicles"][k, i].tolist() == [
                v["x"],
                v["y"],
                v["heading"],
                v["length"],
                v["width"],
            ]
            assert columns["clearances"][k, i] == v["clearance"]
    assert trace.violations() == [(row["t"], name) for row in rows for name in row["violations"]]
    assert trace.row(-1) == rows[-1] and trace.row(0) == rows[0]
    assert any(v["overlap"] for row in rows for v in row["vehicles"])


def test_a_trace_names_what_is_wrong_with_a_step(scenario: deltalane.Scenario) -> None:
    eta = list(scenario.sample(0, 0)["eta"].values())
    with pytest.raises(deltalane.DeltalaneError, match="1 vehicle sizes for 3 vehicle obstacles"):
        deltalane._core.EpisodeTrace(scenario, eta, (5.0, 2.0), [(5.0, 2.0)])
    with pytest.raises(deltalane.DeltalaneError, match="eta has 1 values"):
        deltalane._core.EpisodeTrace(scenario, [0.0], (5.0, 2.0), [(5.0, 2.0)] * 3)
    trace = deltalane._core.EpisodeTrace(scenario, eta, (5.0, 2.0), [(5.0, 2.0)] * 3)
    with pytest.raises(deltalane.DeltalaneError, match="2 vehicle states for 3 surrounding vehicles"):
        trace.record(0.0, (0.0, 0.0, 0.0, 20.0, False), (0.0, 0.0), [(10.0, 4.0, 0.0, 20.0, False)] * 2)
    with pytest.raises(IndexError, match="step -1 out of range for 0 steps"):
        trace.row(-1)
    assert len(trace) == 0 and trace.summary()["max_tracking_error"] is None


def test_the_run_out_keeps_the_lane_at_the_final_speed(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan
) -> None:
    """After tf the ego holds its lateral position, heading 0, at the speed it had at tf; the goal
    and the progress are read at tf; no run-out gives the horizon alone, with the same rows."""
    for tracking in ("ideal", "controller"):
        r = run_episode(scenario, sos_plan, seed=4, k=2, tracking=tracking)
        at_tf, after = r["trace"][60]["ego"], r["trace"][61:]
        reference = at_tf["reference"]
        for row in after:
            ref = row["ego"]["reference"]
            assert ref[1] == reference[1]
            assert ref[0] == pytest.approx(reference[0] + at_tf["speed"] * (row["t"] - scenario.tf))
        if tracking == "ideal":
            assert {(row["ego"]["y"], row["ego"]["heading"], row["ego"]["speed"]) for row in after} == {
                (at_tf["y"], 0.0, at_tf["speed"])
            }
        assert r["goal_reached"] and r["final_lane"] == 1
        assert r["x1_progress"] == pytest.approx(at_tf["x"] - r["trace"][0]["ego"]["x"])
        short = run_episode(scenario, sos_plan, seed=4, k=2, tracking=tracking, run_out=0.0)
        assert len(short["trace"]) == 61 and short["trace"] == r["trace"][:61]
        assert (short["goal_reached"], short["x1_progress"]) == (r["goal_reached"], r["x1_progress"])
    with pytest.raises(deltalane.DeltalaneError, match=r"run_out=-1.0: expected a time in \[0, 60\] s"):
        run_episode(scenario, sos_plan, seed=4, k=2, run_out=-1.0)


def test_the_episode_measures_progress_and_comfort(
    scenario: deltalane.Scenario, sos_plan: deltalane.Plan, mean_plan: deltalane.Plan
) -> None:
    """The goal lane's first instant, TTC and the lateral derivatives, recomputed from the trace."""
    r = run_episode(scenario, sos_plan, seed=0, k=1)
    trace = r["trace"]
    first = next(row["t"] for row in trace if scenario.lane_of(row["ego"]["y"]) == 1)
    assert r["goal_lane_time"] == first and 0.0 < first < scenario.tf
    t = [row["t"] for row in trace]
    y = [row["ego"]["y"] for row in trace]
    v = [(y[i + 1] - y[i]) / (t[i + 1] - t[i]) for i in range(len(t) - 1)]
    a = [(v[i + 1] - v[i]) / ((t[i + 2] - t[i]) / 2) for i in range(len(v) - 1)]
    j = [(a[i + 1] - a[i]) / (t[i + 2] - t[i + 1]) for i in range(len(a) - 1)]
    assert r["max_lateral_acceleration"] == pytest.approx(max(map(abs, a)))
    assert r["max_lateral_jerk"] == pytest.approx(max(map(abs, j)))
    assert not r["off_road"] and r["off_road_time"] is None
    # the mean plan's ego is rear-ended in the run-out: TTC falls to 0 with the follower
    m = run_episode(scenario, mean_plan, seed=0, k=0)
    assert m["footprint_overlap_any"] and m["first_overlap_time"] > scenario.tf
    assert m["min_ttc"] == 0.0 and m["min_ttc_vehicle"] == "follower"
    assert m["overlap_instants"]["follower"][0] == round(m["first_overlap_time"] * 15)
    assert (
        m["sim_collision_kind"] in {"predicted", "intersecting"}
        and m["sim_collision_time"] > scenario.tf - 0.1
    )


def test_a_terminated_episode_has_no_run_out(scenario: deltalane.Scenario, mean_plan: deltalane.Plan) -> None:
    """Sample 6 of seed 0 crashes the mean plan's ego within the horizon: with ``terminate_on_crash``
    the episode ends there, without the run-out that follows otherwise."""
    ended = run_episode(scenario, mean_plan, seed=0, k=6, config={"terminate_on_crash": True})
    assert ended["sim_collision"] and ended["sim_collision_time"] <= scenario.tf + 1e-9
    assert len(ended["trace"]) <= ended["horizon_instants"] == 61 and ended["run_out"] == 0.0
    going = run_episode(scenario, mean_plan, seed=0, k=6)
    assert len(going["trace"]) == 61 + 45 and going["run_out"] == 3.0
    assert going["trace"][: len(ended["trace"])] == ended["trace"]
