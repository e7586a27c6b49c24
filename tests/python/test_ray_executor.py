"""``deltalane run --executor ray``: the same rows as the local executor, and no episode lost or counted
twice when a Ray worker process is killed. One real local Ray runtime (2 CPUs) is shared by the module."""

from __future__ import annotations

import json
import os
import shutil
import signal
import threading
import time
from pathlib import Path

import pytest
from deltalane.campaign import Campaign, read_jsonl, run_campaign
from deltalane.campaign.ray_executor import batches, run_on_ray
from deltalane.campaign.workers import RunSpec
from deltalane.cli import main
from deltalane.planning import as_scenario
from deltalane.planning import plan as make_plan
from deltalane.replay import read_episode
from processes import descendants

ray = pytest.importorskip("ray")

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
EPISODES, SEED = 10, 5
PLANNERS = ["sos", "mean", "mobil"]
IGNORE = {"wall_time", "planning_time", "log"}  # wall-clock fields, and the log paths (runs differ)


def run_args(out: Path, *extra: str) -> list[str]:
    return [
        "run", str(HIGHWAY), "--seed", str(SEED), "--out", str(out), "--no-progress",
        "--episodes", str(EPISODES), "--planner", *PLANNERS, *extra,
    ]  # fmt: skip


def strip(rows: list[dict]) -> list[dict]:
    return [{f: v for f, v in r.items() if f not in IGNORE} for r in rows]


@pytest.fixture(scope="module")
def ray_runtime(ray_auth_token: str):
    """A local Ray runtime for the whole module: the executor uses it rather than starting its own,
    with the session's token (``ray_auth_token``), so that no file is left behind."""
    try:
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)  # sets RAY_AUTH_MODE=token
        yield
    finally:
        ray.shutdown()


@pytest.fixture(scope="module")
def local_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("local") / "run"
    assert main(run_args(out, "--workers", "1", "--no-logs")) == 0
    return out


@pytest.fixture(scope="module")
def local_rows(local_run: Path) -> list[dict]:
    return read_jsonl(local_run / "episodes.jsonl")


def test_ray_and_local_give_the_same_rows(tmp_path: Path, ray_runtime: None, local_rows: list[dict]) -> None:
    out = tmp_path / "ray"
    assert main(run_args(out, "--workers", "2", "--executor", "ray")) == 0
    rows = read_jsonl(out / "episodes.jsonl")
    assert [(r["planner"], r["k"]) for r in rows] == [(p, k) for p in PLANNERS for k in range(EPISODES)]
    assert strip(rows) == strip(local_rows)
    summary = (out / "summary.json").read_text()
    assert '"complete": true' in summary and '"episodes_done": 30' in summary
    # the MCAP logs were written by the Ray workers into the run folder, as the local pool does
    for r in rows:
        ep = read_episode(out / r["log"])
        assert ep.complete and len(ep.ego) == r["instants"]
        assert ep.meta["planner"] == r["planner"] and ep.meta["sample"] == r["k"]


def _batch_workers() -> list[int]:
    """Pids of this process's descendants that are Ray workers running a batch (their process title)."""
    busy = []
    for pid, _ in descendants(os.getpid()):
        try:
            title = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if title.startswith("ray::run_batch"):
            busy.append(pid)
    return busy


def test_a_killed_worker_loses_no_episode_and_counts_none_twice(
    tmp_path: Path, ray_runtime: None, local_rows: list[dict]
) -> None:
    c = Campaign(
        scenario=HIGHWAY, episodes=EPISODES, planners=PLANNERS, seed=SEED, workers=2,
        out=tmp_path / "run", logs=False, progress=False, executor="ray",
    )  # fmt: skip
    result: dict = {}
    thread = threading.Thread(target=lambda: result.update(r=run_campaign(c, echo=lambda _: None)))
    thread.start()
    killed = None
    deadline = time.monotonic() + 60
    while killed is None and thread.is_alive() and time.monotonic() < deadline:
        busy = _batch_workers()
        if busy:
            killed = busy[0]
            os.kill(killed, signal.SIGKILL)
        else:
            time.sleep(0.02)
    assert killed is not None and thread.is_alive(), "no Ray worker was running a batch"
    thread.join(120)
    assert not thread.is_alive()
    assert not Path(f"/proc/{killed}").exists() or "ray::" not in Path(f"/proc/{killed}/cmdline").read_text()
    run = result["r"]
    assert not run.interrupted and run.summary["complete"]
    rows = read_jsonl(tmp_path / "run" / "episodes.jsonl")
    keys = [(r["planner"], r["k"]) for r in rows]
    assert keys == [(p, k) for p in PLANNERS for k in range(EPISODES)]  # none lost, none twice
    assert strip(rows) == strip(local_rows)
    assert run.summary["episodes_done"] == len(rows) == EPISODES * len(PLANNERS)


def test_the_driver_records_each_episode_once(tmp_path: Path, ray_runtime: None) -> None:
    sc = as_scenario(HIGHWAY)
    spec = RunSpec(
        scenario_path=str(sc.path), scenario_hash=sc.hash, delta=float(sc.delta), seed=SEED,
        vehicles="scripted", tracking="ideal", plans=(make_plan(sc, planner="mean"),),
    )  # fmt: skip
    recorded: list[dict] = []
    # a repeated (planner, k), as a batch run again after its worker died would return, is dropped
    tasks = [("mean", 0), ("mean", 1), ("mean", 0), ("mean", 1), ("mean", 2)]
    run_on_ray(spec, 2, tasks, recorded.append, batch_size=2)
    assert sorted((r["planner"], r["k"]) for r in recorded) == [("mean", 0), ("mean", 1), ("mean", 2)]
    assert ray.is_initialized()  # the module's runtime was used, not shut down


def test_batches_keep_the_task_order() -> None:
    tasks = [(p, k) for k in range(10) for p in ("sos", "mean")]
    assert [t for b in batches(tasks, 2) for t in b] == tasks
    assert max(len(b) for b in batches(tasks, 2)) == 3 and len(batches(tasks, 1, size=7)) == 3


def test_bad_executor_arguments_are_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for extra, named in (
        (["--executor", "dask"], "--executor='dask'"),
        (["--address", "localhost:6379"], "only with --executor ray"),
    ):
        assert main(run_args(tmp_path / "bad", *extra)) == 2
        assert named in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


@pytest.mark.parametrize("executor", ["local", "ray"])
def test_resume_runs_only_the_missing_episodes(
    tmp_path: Path, local_run: Path, local_rows: list[dict], executor: str, request: pytest.FixtureRequest
) -> None:
    if executor == "ray":
        request.getfixturevalue("ray_runtime")
    out = tmp_path / "run"
    shutil.copytree(local_run, out)
    (out / "summary.json").unlink()
    # an interrupted run: episodes finished out of order, and a last line cut short by the kill
    kept = [local_rows[i] for i in (0, 1, 2, 11, 12, 25)]
    lines = "".join(json.dumps(r) + "\n" for r in kept) + json.dumps(local_rows[3])[:40]
    (out / "episodes.jsonl").write_text(lines)
    assert main(["run", "--resume", str(out), "--no-progress", "--executor", executor, "--workers", "2"]) == 0
    rows = read_jsonl(out / "episodes.jsonl")
    assert [(r["planner"], r["k"]) for r in rows] == [(p, k) for p in PLANNERS for k in range(EPISODES)]
    assert strip(rows) == strip(local_rows)
    assert all(r in rows for r in kept)  # the finished episodes were kept as they were, not run again
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["episodes_done"] == 30 and summary["resumed"]
    run = json.loads((out / "run.json").read_text())
    assert run["resumed"][-1]["executor"] == executor
    assert main(["run", "--resume", str(out), "--no-progress"]) == 0  # nothing left: a no-op
    assert read_jsonl(out / "episodes.jsonl") == rows


def test_replanning_rows_are_the_same_on_ray_and_locally(tmp_path: Path, ray_runtime: None) -> None:
    """The replans' observation noise is keyed by (seed, k, replan index): the executor does not matter."""
    clock = IGNORE | {"replan_time_p50", "replan_time_p95", "replan_time_max"}

    def rows(out: Path, *extra: str) -> list[dict]:
        argv = ["run", str(HIGHWAY), "--seed", str(SEED), "--out", str(out), "--no-progress", "--no-logs"]
        argv += ["--episodes", "3", "--planner", "sos", "mean", "--replan-every", "0.5", *extra]
        assert main(argv) == 0
        out_rows = []
        for r in read_jsonl(out / "episodes.jsonl"):
            kept = {f: v for f, v in r.items() if f not in clock}
            kept["replan_records"] = [
                {k: v for k, v in x.items() if k != "planning_time"} for x in r["replan_records"]
            ]
            out_rows.append(kept)
        return out_rows

    local = rows(tmp_path / "local", "--workers", "1")
    on_ray = rows(tmp_path / "ray", "--workers", "2", "--executor", "ray")
    assert local == on_ray
    assert all(r["replans"] == 13 for r in local)
