"""``deltalane run``: the Monte Carlo campaign in real highway-env (no mocks, fixed seeds).

One campaign of 150 episodes per planner (sos, mean, mobil; scripted vehicles,
ideal tracking, 2 worker processes) is shared by the tests of this module.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import deltalane
import numpy as np
import pyarrow.parquet as pq
import pytest
from deltalane.campaign import Campaign, read_jsonl, run_campaign, summarise
from deltalane.campaign.output import new_run_dir
from deltalane.campaign.spec import max_local_workers
from deltalane.cli import main
from deltalane.replay import read_episode
from deltalane.sim import run_episode
from deltalane.sim.mobil import MobilEgo, MobilLaneChangeEnv, run_mobil_episode

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
EPISODES, SEED, DELTA = 150, 5, 0.05
PLANNERS = ["sos", "mean", "mobil"]
TIMING = {"wall_time", "planning_time"}  # wall-clock fields: they may differ between identical runs
ROW_FIELDS = {
    "scenario", "seed", "k", "eta", "planner", "delta", "vehicles_mode", "tracking", "plan_status",
    "plan_length", "planning_time", "fallback", "fallback_reason", "sim_collision", "sim_collision_time",
    "sim_collision_vehicle", "sim_collision_kind", "sim_without_model", "footprint_overlap_any",
    "overlap_steps", "first_overlap_time", "min_clearance", "model_collision", "model_collision_vehicle",
    "model_collision_time", "model_collision_steps", "containment_violations", "max_tracking_error", "steps",
    "instants", "run_out", "horizon_instants", "dt", "overlap_instants", "x1_progress", "goal_lane_time",
    "min_ttc", "min_ttc_vehicle", "min_ttc_time", "max_lateral_acceleration", "max_lateral_jerk",
    "off_road", "off_road_time",
    "final_lane", "goal_reached", "log", "wall_time",
    "horizon_tracking_error", "tracking_margin", "tube_exceeded", "tube_exceeded_steps",
    "replans", "replans_certified", "replan_time_p50", "replan_time_p95", "replan_time_max", "replan_records",
}  # fmt: skip
HORIZON, RUN_OUT = 61, 45  # trace rows in [t0, tf] and after it (3 s at 15 Hz)


def run_args(out: Path, *extra: str) -> list[str]:
    return ["run", str(HIGHWAY), "--seed", str(SEED), "--out", str(out), "--no-progress", *extra]


@pytest.fixture(scope="module")
def campaign(tmp_path_factory: pytest.TempPathFactory) -> dict:
    out = tmp_path_factory.mktemp("harness") / "run"
    argv = run_args(out, "--episodes", str(EPISODES), "--planner", *PLANNERS, "--workers", "2", "--no-logs")
    started = time.perf_counter()
    code = main(argv)
    return {"code": code, "out": out, "seconds": time.perf_counter() - started}


@pytest.fixture(scope="module")
def rows(campaign: dict) -> list[dict]:
    return read_jsonl(campaign["out"] / "episodes.jsonl")


@pytest.fixture(scope="module")
def summary(campaign: dict) -> dict:
    return json.loads((campaign["out"] / "summary.json").read_text())


def test_a_run_writes_its_files_with_the_documented_fields(
    campaign: dict, rows: list[dict], summary: dict
) -> None:
    assert campaign["code"] == 0
    out = campaign["out"]
    run = json.loads((out / "run.json").read_text())
    assert run["planners"] == PLANNERS and run["seed"] == SEED and run["delta"] == DELTA
    assert set(run["plans"]) == {"sos", "mean"} and run["plans"]["sos"]["status"] == "Certified"
    assert len(rows) == EPISODES * len(PLANNERS)
    sc = deltalane.load_scenario(HIGHWAY)
    names = [p["name"] for p in sc.params()]
    for r in rows:
        assert set(r) == ROW_FIELDS
        assert r["seed"] == SEED and r["delta"] == DELTA and r["log"] is None
        assert r["vehicles_mode"] == "scripted" and r["instants"] == r["steps"] + 1 == HORIZON + RUN_OUT
        assert r["horizon_instants"] == HORIZON and r["run_out"] == 3.0
        assert list(r["eta"]) == names
    # ordered by (planner, k); planner p's episode k plays sample k of the seed: identical traffic for all
    assert [(r["planner"], r["k"]) for r in rows] == [(p, k) for p in PLANNERS for k in range(EPISODES)]
    by_k = {}
    for r in rows:
        by_k.setdefault(r["k"], []).append(r["eta"])
    assert all(etas[0] == e for etas in by_k.values() for e in etas)
    assert rows[0]["eta"] == sc.sample(SEED, 0)["eta"]
    sos = [r for r in rows if r["planner"] == "sos"]
    assert {(r["plan_status"], r["fallback"], r["tracking"]) for r in sos} == {("Certified", False, "ideal")}
    mobil = [r for r in rows if r["planner"] == "mobil"]
    assert {(r["plan_status"], r["fallback"], r["tracking"], r["planning_time"]) for r in mobil} == {
        ("Online", False, "mobil", None)
    }
    assert summary["episodes_done"] == len(rows) and summary["complete"] and not summary["interrupted"]
    assert summary["episodes_per_planner"] == EPISODES and summary["episodes_total"] == len(rows)
    assert list(summary["planners"]) == PLANNERS == list(summary["verdicts"])
    for name, s in summary["planners"].items():
        assert s["verdict"] == summary["verdicts"][name] in {"PASS", "FAIL", "INCONCLUSIVE"}
        assert {"guarantee", "run_out_instants", "episode_collision", "sim_crash", "goal_reached"} <= set(s)
        assert {"model_collision", "plan_success", "progress", "comfort", "min_ttc_s"} <= set(s)
        assert {"fallbacks", "containment_violations", "timing", "plan_status", "episodes", "delta"} <= set(s)
        assert set(s["timing"]["episode_wall_time_s"]) == {"p50", "p90", "p99"}


def test_the_verdicts_of_sos_and_mean(summary: dict) -> None:
    """sos's largest per-instant frequency in [t0, tf] stays below Δ (its certified bound is
    tight, so it is not 0): at 150 episodes its simultaneous upper bound is above Δ, leaving it
    INCONCLUSIVE with the episodes that would decide, never FAIL; mean's largest per-instant
    frequency, at tf, has its simultaneous lower bound above Δ: FAIL."""
    sos, mean = summary["planners"]["sos"], summary["planners"]["mean"]
    assert sos["delta"] == DELTA and sos["episodes"] == EPISODES
    g = sos["guarantee"]
    assert g["instants"] == HORIZON and g["intervals"] == HORIZON * 3 and g["max"]["frequency"] < DELTA
    assert sos["verdict"] == "INCONCLUSIVE" and g["max_upper"] > DELTA and g["max_lower"] <= DELTA
    n = g["episodes_to_decide"]
    assert n > EPISODES
    # at that count, the same largest frequency would have its upper bound at most Δ
    hits = round(g["max"]["frequency"] * n)
    assert deltalane._core.clopper_pearson_interval(hits, n, g["interval_confidence"])[1] <= DELTA * 1.01
    assert sos["containment_violations"] == 0 and sos["sim_without_model"] == 0
    assert mean["verdict"] == "FAIL" and mean["guarantee"]["max_lower"] > DELTA
    assert mean["guarantee"]["max"]["t"] == pytest.approx(4.0)


def test_mobil_reaches_the_goal_lane_though_not_by_tf(rows: list[dict], summary: dict) -> None:
    """highway-env's MOBIL merges once the follower has passed, after tf: the goal at tf is
    never reached, the goal lane is, in most episodes (the rate's lower confidence bound is
    above one half), and the summary counts exactly the rows with a goal-lane time."""
    mobil = summary["planners"]["mobil"]
    mine = [r for r in rows if r["planner"] == "mobil"]
    lane = mobil["goal_lane_reached"]
    assert lane["count"] == sum(r["goal_lane_time"] is not None for r in mine) and lane["n"] == EPISODES
    assert lane["ci"][0] > 0.5
    assert all(r["goal_lane_time"] > 4.0 for r in mine if r["goal_lane_time"] is not None)
    assert mobil["goal_reached"]["count"] == 0


def test_the_verdict_is_recomputed_from_the_rows(rows: list[dict], summary: dict) -> None:
    """Bonferroni over the horizon's instants × vehicles, Clopper–Pearson from the counts of
    ``overlap_instants``, each against Δ (every vehicle's Δ_j is Δ in this scenario)."""
    for p in PLANNERS:
        mine = [r for r in rows if r["planner"] == p]
        vehicles = list(mine[0]["overlap_instants"])
        level = 1 - 0.05 / (HORIZON * len(vehicles))
        uppers, lowers = [], []
        for i in range(HORIZON):
            for v in vehicles:
                hits = sum(i in r["overlap_instants"][v] for r in mine)
                lo, hi = deltalane._core.clopper_pearson_interval(hits, len(mine), level)
                uppers.append(hi)
                lowers.append(lo)
        verdict = "FAIL" if max(lowers) > DELTA else "PASS" if max(uppers) <= DELTA else "INCONCLUSIVE"
        g = summary["planners"][p]["guarantee"]
        assert (g["max_upper"], g["max_lower"], g["verdict"]) == (max(uppers), max(lowers), verdict)


def test_a_collision_in_the_run_out_counts(rows: list[dict], summary: dict) -> None:
    """mean ends its plan slower than the follower behind it in the goal lane: the run-out shows the
    rear-end collisions that stopping at tf hid; they count at the episode level, not in the verdict."""
    mean = [r for r in rows if r["planner"] == "mean"]
    late = [r for r in mean if r["first_overlap_time"] is not None and r["first_overlap_time"] > 4.0]
    assert late and all(r["footprint_overlap_any"] for r in late)
    s = summary["planners"]["mean"]
    assert s["episode_collision"]["count"] == sum(r["footprint_overlap_any"] for r in mean)
    assert s["run_out_instants"]["instants"] == RUN_OUT and s["run_out_instants"]["max"]["t"] > 4.0
    assert s["sim_crash"]["predicted"] + s["sim_crash"]["intersecting"] == s["sim_crash"]["count"]


def _fisher_greater(a: int, n1: int, b: int, n2: int) -> float:
    """One-sided Fisher exact test: P(≥ a of the a + b events fall in the first group of n1)."""
    total, events = n1 + n2, a + b
    den = math.comb(total, n1)
    return (
        sum(math.comb(events, x) * math.comb(total - events, n1 - x) for x in range(a, min(events, n1) + 1))
        / den
    )


def test_mean_overlaps_more_often_than_sos_within_the_horizon(summary: dict) -> None:
    """At the worst instant of [t0, tf]. (After tf both egos are rear-ended by the faster
    follower in every episode: both plans end slower than it, and the run-out shows it.)"""
    sos, mean = summary["planners"]["sos"], summary["planners"]["mean"]
    assert sos["episode_collision"]["count"] == mean["episode_collision"]["count"] == EPISODES
    a, b = (round(p["guarantee"]["max"]["frequency"] * EPISODES) for p in (mean, sos))
    assert a > b
    # not by chance: one-sided Fisher exact test on the two counts at the 1 % level
    assert _fisher_greater(a, EPISODES, b, EPISODES) < 0.01
    assert summary["planners"]["mean"]["containment_violations"] == 0


def test_summary_equals_what_episodes_jsonl_gives(rows: list[dict], summary: dict) -> None:
    assert summarise(rows, PLANNERS, DELTA, deltas=summary["vehicle_deltas"]) == summary["planners"]
    for p in PLANNERS:
        mine = [r for r in rows if r["planner"] == p]
        s = summary["planners"][p]
        n = len(mine)
        crashes = sum(r["sim_collision"] for r in mine)
        overlaps = sum(r["footprint_overlap_any"] for r in mine)
        assert s["sim_crash"]["count"] == crashes and s["sim_crash"]["rate"] == crashes / n
        assert s["episode_collision"]["count"] == overlaps
        assert s["episode_collision"]["ci"] == list(
            deltalane._core.clopper_pearson_interval(overlaps, n, 0.95)
        )
        assert s["goal_reached"]["count"] == sum(r["goal_reached"] for r in mine)
        assert s["off_road_episodes"] == sum(r["off_road"] for r in mine)
        ttc = [r["min_ttc"] for r in mine if r["min_ttc"] is not None]
        assert s["min_ttc_s"]["min"] == min(ttc)
        assert s["model_collision"]["count"] == sum(r["model_collision"] for r in mine)
        assert s["plan_success"]["rate"] == sum(not r["fallback"] for r in mine) / n
        assert s["fallbacks"] == sum(r["fallback"] for r in mine)
        assert s["containment_violations"] == sum(r["containment_violations"] for r in mine)
        walls = [r["wall_time"] for r in mine]
        assert s["timing"]["episode_wall_time_s"]["p90"] == pytest.approx(float(np.percentile(walls, 90)))


def test_rows_do_not_depend_on_the_number_of_workers(tmp_path: Path, rows: list[dict]) -> None:
    k = 12
    assert (
        main(run_args(tmp_path / "one", "--episodes", str(k), "--planner", *PLANNERS, "--workers", "1")) == 0
    )
    single = read_jsonl(tmp_path / "one" / "episodes.jsonl")
    ignore = TIMING | {"log"}  # that run writes MCAP logs, the shared one does not
    strip = [{f: v for f, v in r.items() if f not in ignore} for r in single]
    assert strip == [{f: v for f, v in r.items() if f not in ignore} for r in rows if r["k"] < k]
    # the per-episode MCAP logs of that run read back with the episode's steps and events
    for r in single:
        ep = read_episode(tmp_path / "one" / r["log"])
        assert ep.complete and len(ep.ego) == r["instants"] and set(ep.vehicles) == set(r["min_clearance"])
        assert ep.meta["planner"] == r["planner"] and ep.meta["seed"] == SEED and ep.meta["sample"] == r["k"]
        crash = [e for e in ep.events if e.text.startswith("simulator collision")]
        assert len(crash) == int(r["sim_collision"])
        if crash:
            assert crash[0].t == pytest.approx(r["sim_collision_time"])


def test_logs_events_keeps_the_logs_of_the_episodes_worth_replaying(tmp_path: Path, rows: list[dict]) -> None:
    """``--logs events``: an MCAP log exactly for the episodes with a collision, overlap, model-set
    entry, containment violation or fallback; the rows are those of any other run."""
    k = 30
    argv = run_args(tmp_path / "ev", "--episodes", str(k), "--planner", "sos", "mean", "--logs", "events")
    assert main(argv) == 0
    mine = read_jsonl(tmp_path / "ev" / "episodes.jsonl")
    eventful = [r for r in mine if r["sim_collision"] or r["footprint_overlap_any"] or r["model_collision"]]
    assert eventful  # with the run-out every episode has events
    for r in mine:
        assert (r["log"] is not None) == (r in eventful or r["fallback"] or r["containment_violations"] > 0)
        if r["log"] is not None:
            assert read_episode(tmp_path / "ev" / r["log"]).complete
    for planner in ("sos", "mean"):
        folder = tmp_path / "ev" / "episodes" / planner
        logged = sorted(p.name for p in folder.iterdir()) if folder.exists() else []
        wanted = [r for r in mine if r["planner"] == planner and r["log"] is not None]
        assert logged == sorted(Path(r["log"]).name for r in wanted)
    ignore = TIMING | {"log"}
    same = [
        {f: v for f, v in r.items() if f not in ignore}
        for r in rows
        if r["planner"] != "mobil" and r["k"] < k
    ]
    assert [{f: v for f, v in r.items() if f not in ignore} for r in mine] == same
    assert json.loads((tmp_path / "ev" / "run.json").read_text())["logs"] == "events"


def test_an_existing_run_folder_is_never_overwritten(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "run"
    argv = run_args(out, "--episodes", "2", "--workers", "1", "--no-logs")
    assert main(argv) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    assert main(argv) == 0
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert len(read_jsonl(tmp_path / "run-2" / "episodes.jsonl")) == 2
    monkeypatch.chdir(tmp_path)  # the default folder: logs/<scenario>-<time>, suffixed when taken
    now = time.time()
    first, second = new_run_dir(None, "highway", now), new_run_dir(None, "highway", now)
    assert first.parent == Path("logs") and first.name == "highway-" + time.strftime(
        "%Y%m%d-%H%M%S", time.localtime(now)
    )
    assert second == first.with_name(first.name + "-2") and second.is_dir()


def test_bad_arguments_are_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for extra, named in (
        (["--delta", "1.5"], "--delta = 1.5: expected a number in (0, 1)"),
        (["--planner", "astar"], "--planner='astar'"),
        (["--episodes", "0"], "argument --episodes: '0': expected an integer ≥ 1"),
        (["--episodes", "100001"], "--episodes = 100001: expected an integer from 1 to 100000"),
        (["--workers", "0"], "argument --workers: '0': expected an integer ≥ 1"),
        # each worker is a process of its own: a run would have forked 100 000 of them
        (["--workers", "100000"], f"--workers = 100000: expected an integer from 1 to {max_local_workers()}"),
        # these used to end in an OverflowError once the run folder was made
        (["--seed", "-1"], "argument --seed: '-1': expected an integer ≥ 0 (at most 2^64 − 1)"),
        (["--seed", str(2**64)], f"argument --seed: '{2**64}': expected an integer ≥ 0 (at most 2^64 − 1)"),
        (["--vehicles", "ghost"], "--vehicles='ghost'"),
        (["--tracking", "psychic"], "--tracking='psychic'"),
        (["--no-logs", "--logs", "all"], "--no-logs and --logs all"),
        (["--run-out", "-1"], "--run-out=-1.0: expected a time in [0, 60] s"),
        (["--run-out", "nan"], "--run-out=nan: expected a time in [0, 60] s"),
    ):
        assert main(run_args(tmp_path / "bad", *extra)) == 2
        assert named in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()
    assert main(["run", str(HIGHWAY.parent / "example_a.toml"), "--out", str(tmp_path / "bad")]) == 2
    assert "needs a [road]" in capsys.readouterr().err
    (tmp_path / "a-file").write_text("")  # an --out below a file used to be a FileExistsError traceback
    assert main(run_args(tmp_path / "a-file" / "run", "--episodes", "1")) == 2
    assert f"--out='{tmp_path / 'a-file' / 'run'}': cannot make the run folder" in capsys.readouterr().err


def test_a_seed_beyond_u64_is_refused_before_the_run_folder_is_made(tmp_path: Path) -> None:
    """From Python as from the command line: 2^64 used to reach the sampler (an OverflowError)
    after the run folder and its run.json were written."""
    c = Campaign(scenario=HIGHWAY, seed=2**64, out=tmp_path / "bad", progress=False)
    with pytest.raises(
        deltalane.DeltalaneError, match="--seed = 18446744073709551616: expected an integer ≥ 0"
    ):
        run_campaign(c, echo=lambda _: None)
    assert not (tmp_path / "bad").exists()


def test_mobil_is_highway_envs_driver_in_the_same_loop() -> None:
    sc = deltalane.load_scenario(HIGHWAY)
    plan = deltalane.plan(sc, planner="sos")
    mobil, planned = run_mobil_episode(sc, 3, 4), run_episode(sc, plan, 3, 4)
    assert list(mobil) == list(planned)  # the baseline's summary has run_episode's keys …
    assert (mobil["planner"], mobil["plan_status"], mobil["plan_length"]) == ("mobil", "Online", None)
    assert len(mobil["trace"]) == len(planned["trace"])  # … and the same horizon
    env = MobilLaneChangeEnv(sc)
    env.reset(seed=3, options={"sample": 4})
    assert isinstance(env.vehicle, MobilEgo) and env.road.vehicles[0] is env.vehicle
    assert (env.vehicle.LENGTH, env.vehicle.WIDTH, env.vehicle.route) == (5.0, 2.0, [("0", "1", 1)])


def test_ctrl_c_keeps_the_finished_episodes(tmp_path: Path) -> None:
    out = tmp_path / "run"
    cmd = [
        sys.executable,
        "-m",
        "deltalane.cli",
        *run_args(out, "--episodes", "5000", "--workers", "2", "--no-logs"),
    ]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    episodes = out / "episodes.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (
        episodes.exists() and len(episodes.read_text().splitlines()) >= 5
    ):
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    kept = read_jsonl(episodes)
    summary = json.loads((out / "summary.json").read_text())
    assert 5 <= len(kept) < 5000 and summary["interrupted"] and not summary["complete"]
    assert summary["episodes_done"] == summary["planners"]["sos"]["episodes"] == len(kept)
    assert [r["k"] for r in kept] == list(range(len(kept)))  # the tasks run in order: no gaps
    assert f"interrupted: {len(kept)} of 5000 episodes done" in stdout
    assert "Traceback" not in stderr
    assert os.path.getsize(episodes) > 0
    assert pq.read_table(out / "episodes.parquet").num_rows == len(kept)  # written when interrupted too
