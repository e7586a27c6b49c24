"""Receding-horizon replanning in an episode (``deltalane.sim.replan``).

An episode with ``replan_every = 0.25`` replans at the step nearest to each
t0 + i · 0.25 s over the horizon and the run-out and records every replan's
status and action; a Certified ``sos`` replan is adopted; its rows are the
same whatever the worker count; bad periods and bad ``[sensor]`` tables are
usage errors naming the field.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import deltalane
import numpy as np
import pytest
from deltalane import DeltalaneError
from deltalane._core import Observation
from deltalane.campaign import read_jsonl
from deltalane.cli import main
from deltalane.sim.env import LaneChangeEnv
from deltalane.sim.play import RUN_OUT_S, play_episode
from deltalane.sim.replan import ACTIONS, Braking, check_replan_every
from deltalane.sim.tracking import PlanReference

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
HIGHWAY = SCENARIOS / "highway_lane_change.toml"
STATUSES = {"Certified", "Infeasible", "NotCertified", "MaxIterations", "SolverError", "TimeLimit", "Invalid"}
PERIOD = 0.25
#: The row fields measured with a clock: they differ between identical runs.
WALL_CLOCK = {"wall_time", "planning_time", "replan_time_p50", "replan_time_p95", "replan_time_max"}


def expected_replans(duration: float, dt: float, period: float) -> int:
    """Replans at the step nearest to t0 + i · period, i ≥ 1, before the last step."""
    steps = round(duration / dt)
    return len({round(i * period / dt) for i in range(1, 10_000) if round(i * period / dt) < steps})


@pytest.fixture(scope="module")
def highway():
    return deltalane.load_scenario(HIGHWAY)


@pytest.mark.parametrize("planner", ["sos", "mean"])
def test_an_episode_records_every_replan_with_its_status(highway, planner: str) -> None:
    plan = deltalane.plan(highway, planner=planner)
    env = LaneChangeEnv(highway, plan=plan, config={"replan_every": PERIOD})
    row = play_episode(env, seed=0, k=0)
    duration = highway.tf - highway.t0 + RUN_OUT_S
    assert row["replans"] == expected_replans(duration, env.dt, PERIOD) == 27
    records = row["replan_records"]
    assert len(records) == row["replans"]
    times = [r["t"] for r in records]
    assert times == sorted(times) and highway.t0 < times[0] and times[-1] < highway.t0 + duration
    for i, r in enumerate(records):
        assert abs(r["t"] - (highway.t0 + (i + 1) * PERIOD)) <= env.dt / 2 + 1e-9
        assert r["status"] in STATUSES and r["action"] in ACTIONS
        assert r["planning_time"] > 0.0
    certified = sum(r["status"] == "Certified" for r in records) / len(records)
    assert row["replans_certified"] == certified
    assert row["replan_time_max"] == max(r["planning_time"] for r in records)
    assert row["replan_time_p50"] <= row["replan_time_p95"] <= row["replan_time_max"]
    if planner == "sos":
        # The replans of sos adopt exactly the Certified ones.
        assert [r["action"] == "adopted" for r in records] == [r["status"] == "Certified" for r in records]
        assert all(r["max_bound"] <= highway.delta for r in records if r["status"] == "Certified")


def test_an_adopted_replan_drives_the_ego_from_where_it_is(highway) -> None:
    plan = deltalane.plan(highway)
    env = LaneChangeEnv(highway, plan=plan, config={"replan_every": 1.0})
    play_episode(env, seed=0, k=1)
    adopted = env.replanner.plans
    assert adopted, "a 1 Hz sos replanning episode adopts some replan"
    last = adopted[-1]
    assert isinstance(env.reference, PlanReference) and env.reference.plan is last
    assert last.certified and last.knot_times[0] > highway.t0
    # The last adopted plan starts where the first one had the ego at that time.
    t = last.knot_times[0]
    assert env.trace.row(round((t - highway.t0) / env.dt))["ego"]["x"] == pytest.approx(last.waypoints[0][0])


def test_the_fallback_brakes_in_lane_within_the_limits() -> None:
    b = Braking((10.0, 4.0), speed=25.0, t0=2.0, deceleration=7.5, floor=15.0)
    assert b.position(2.0) == (10.0, 4.0)
    assert b.velocity(3.0) == (17.5, 0.0)
    stop = 2.0 + 10.0 / 7.5
    assert b.velocity(stop + 1.0) == (15.0, 0.0)
    # Distance: 25 τ − 7.5 τ²/2 until the floor, then 15 m/s.
    tau = 10.0 / 7.5
    assert b.position(stop + 1.0)[0] == pytest.approx(10.0 + 25.0 * tau - 3.75 * tau * tau + 15.0)
    assert b.position(stop + 1.0)[1] == 4.0


def test_the_replanned_scenario_is_the_observation_s(highway) -> None:
    truth = [
        Observation("leader", (53.0, 0.0), 18.0),
        Observation("follower", (4.0, 4.0), 26.0),
        Observation("ahead", (74.0, 4.0), 24.0),
    ]
    seen = highway.observe(0, 0, 0, truth)
    assert seen == highway.observe(0, 0, 0, truth) != highway.observe(0, 0, 1, truth)
    r = highway.replanned(1.0, (25.0, 0.0), (25.0, 0.0), seen)
    assert (r.t0, r.tf) == (1.0, 5.0)
    centres = r.expected_centre(0, [1.0])
    assert centres[0][0] == pytest.approx(seen[0].position[0])


def _run(out: Path, workers: int, *extra: str) -> list[dict]:
    argv = ["run", str(HIGHWAY), "--episodes", "3", "--planner", "sos", "mean", "--seed", "5"]
    argv += ["--replan-every", str(PERIOD), "--workers", str(workers), "--out", str(out)]
    assert main([*argv, "--no-progress", "--logs", "none", *extra]) == 0
    return read_jsonl(out / "episodes.jsonl")


def _without_clock(row: dict) -> dict:
    kept = {k: v for k, v in row.items() if k not in WALL_CLOCK}
    kept["replan_records"] = [
        {k: v for k, v in r.items() if k != "planning_time"} for r in row["replan_records"]
    ]
    return kept


def test_replanning_rows_are_the_same_with_one_and_two_workers(tmp_path: Path) -> None:
    one = _run(tmp_path / "one", 1)
    two = _run(tmp_path / "two", 2)
    assert [_without_clock(r) for r in one] == [_without_clock(r) for r in two]
    assert all(r["replans"] == 27 for r in one)
    summary = (tmp_path / "one" / "summary.json").read_text()
    assert '"replan_every": 0.25' in summary


@pytest.mark.parametrize("value", ["0", "-1", "nan", "61"])
def test_a_bad_replan_period_is_a_usage_error(tmp_path: Path, capsys, value: str) -> None:
    argv = ["run", str(HIGHWAY), "--episodes", "1", "--replan-every", value, "--out", str(tmp_path / "r")]
    assert main([*argv, "--no-progress"]) == 2
    assert f"--replan-every={float(value)!r}" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_a_bad_sensor_table_is_a_usage_error_naming_the_field(tmp_path: Path, capsys) -> None:
    text = HIGHWAY.read_text().replace(
        "[planner]", '[sensor]\nspeed_noise = { dist = "beta", a = 2.0, b = 2.0 }\n\n[planner]'
    )
    bad = tmp_path / "bad_sensor.toml"
    bad.write_text(text)
    assert main(["run", str(bad), "--episodes", "1", "--no-progress", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "bad_sensor.toml" in err and "sensor.speed_noise = beta(2, 2)" in err


def test_check_replan_every_names_its_argument() -> None:
    assert check_replan_every("p", 0.5) == 0.5
    for bad in (0.0, math.inf, True, "1"):
        with pytest.raises(DeltalaneError, match="p="):
            check_replan_every("p", bad)


def test_every_followed_plan_is_in_the_episode_log(tmp_path: Path) -> None:
    """The plan topic is published again at each adopted replan (Rerun's plan entity changes over
    time), and each replan has an event line; read back from the MCAP."""
    from deltalane.replay.episode import read_episode, read_events

    out = tmp_path / "run"
    argv = ["run", str(HIGHWAY), "--episodes", "1", "--planner", "sos", "--replan-every", "0.5"]
    assert main([*argv, "--no-progress", "--out", str(out)]) == 0
    (row,) = read_jsonl(out / "episodes.jsonl")
    ep = read_episode(out / row["log"])
    assert ep.complete
    adopted = [r for r in row["replan_records"] if r["action"] == "adopted"]
    assert len(adopted) >= 2
    assert len(ep.plans) == 1 + len(adopted)
    assert [p.t for p in ep.plans[1:]] == pytest.approx([r["t"] for r in adopted], abs=1e-6)
    # Each plan starts where the ego was when it was made: the plans differ.
    starts = {tuple(np.round(p.waypoints[0], 6)) for p in ep.plans}
    assert len(starts) == len(ep.plans)
    lines = [e.text for e in read_events(out / row["log"]) if e.text.startswith("replan ")]
    assert len(lines) == row["replans"]


def test_a_replanning_run_resumes_with_its_own_period(tmp_path: Path) -> None:
    finished = tmp_path / "finished"
    rows = _run(finished, 1)
    run = tmp_path / "run"
    shutil.copytree(finished, run)
    lines = (run / "episodes.jsonl").read_text().splitlines()
    (run / "episodes.jsonl").write_text("".join(line + "\n" for line in lines[:2]))
    assert main(["run", "--resume", str(run), "--no-progress"]) == 0
    resumed = read_jsonl(run / "episodes.jsonl")
    assert [_without_clock(r) for r in resumed] == [_without_clock(r) for r in rows]
    assert all(r["replans"] == 27 for r in resumed)
