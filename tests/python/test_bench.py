"""``deltalane bench``: on a three-scenario suite, the leaderboard is the rows' own count, sos is
never FAIL where it is Certified, the rows are the same with 1 and 2 workers and with local and Ray
executors, and an interrupted bench resumes without losing or redoing a scenario."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from deltalane.bench import WALL_CLOCK
from deltalane.campaign import read_jsonl
from deltalane.cli import main

ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "tests" / "suites" / "tiny.toml"
PLANNERS = ["sos", "mean"]
EPISODES, SEED = 4, 11
EPISODE_WALL_CLOCK = {"wall_time", "planning_time", "log"}


def bench(out: Path, *extra: str) -> int:
    return main(
        [
            "bench",
            str(TINY),
            "--planner",
            *PLANNERS,
            "--episodes",
            str(EPISODES),
            "--seed",
            str(SEED),
            "--out",
            str(out),
            "--no-progress",
            *extra,
        ]
    )


def strip(rows: list[dict], fields: set[str] | frozenset[str]) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in fields} for r in rows]


def episode_rows(out: Path) -> dict[str, list[dict]]:
    return {
        d.name: strip(read_jsonl(d / "episodes.jsonl"), EPISODE_WALL_CLOCK)
        for d in sorted((out / "runs").iterdir())
    }


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bench") / "w1"
    assert bench(out, "--workers", "1") == 0
    return out


def test_the_bench_writes_rows_a_leaderboard_and_the_report(one_worker: Path) -> None:
    rows = read_jsonl(one_worker / "rows.jsonl")
    assert [(r["scenario_id"], r["planner"]) for r in rows] == [
        (f"tiny/{i:03d}", p) for i in range(3) for p in PLANNERS
    ]
    import pandas as pd

    assert pd.read_parquet(one_worker / "rows.parquet").to_dict("records")[0]["scenario_id"] == "tiny/000"
    for r in rows:  # each row is its scenario's summary
        summary = json.loads((one_worker / r["run_dir"] / "summary.json").read_text())
        s = summary["planners"][r["planner"]]
        assert (r["verdict"], r["episodes"], r["goal_count"], r["collision_count"]) == (
            s["verdict"],
            EPISODES,
            s["goal_reached"]["count"],
            s["episode_collision"]["count"],
        )
    board = json.loads((one_worker / "leaderboard.json").read_text())
    assert board["scenarios_done"] == board["scenarios_total"] == 3 and board["complete"]
    for p in PLANNERS:
        mine, s = [r for r in rows if r["planner"] == p], board["planners"][p]
        assert sum(s["verdicts"].values()) == s["scenarios"] == 3
        for v in ("PASS", "FAIL", "INCONCLUSIVE"):
            assert s["verdicts"][v] == sum(r["verdict"] == v for r in mine)
        assert s["episodes"] == 3 * EPISODES
        assert s["goal_reached"]["count"] == sum(r["goal_count"] for r in mine)
        assert s["episode_collision"]["count"] == sum(r["collision_count"] for r in mine)
        lo, hi = s["episode_collision"]["ci"]
        assert lo <= s["episode_collision"]["rate"] <= hi
        assert s["certified"] == sum(r["certified"] for r in mine)
    md = (one_worker / "report.md").read_text()
    assert "## Leaderboard" in md and "## Per scenario" in md and "tiny/002" in md
    assert (one_worker / "report.html").read_text().count("<tr>") == 1 + 2 + 1 + 3  # both tables


def test_sos_is_never_fail_where_it_is_certified(one_worker: Path) -> None:
    rows = [r for r in read_jsonl(one_worker / "rows.jsonl") if r["planner"] == "sos"]
    assert any(r["certified"] for r in rows)
    assert [r["scenario_id"] for r in rows if r["certified"] and r["verdict"] == "FAIL"] == []
    board = json.loads((one_worker / "leaderboard.json").read_text())
    assert board["planners"]["sos"]["fail_where_certified"] == []


def test_one_and_two_workers_give_the_same_rows(tmp_path: Path, one_worker: Path) -> None:
    out = tmp_path / "w2"
    assert bench(out, "--workers", "2") == 0
    assert strip(read_jsonl(out / "rows.jsonl"), WALL_CLOCK | {"run_dir"}) == strip(
        read_jsonl(one_worker / "rows.jsonl"), WALL_CLOCK | {"run_dir"}
    )
    assert episode_rows(out) == episode_rows(one_worker)


def test_an_interrupted_bench_resumes_without_losing_or_redoing(
    tmp_path: Path, one_worker: Path, capsys: pytest.CaptureFixture
) -> None:
    out = tmp_path / "resumed"
    shutil.copytree(one_worker, out)
    # as an interrupt leaves it: scenario 1 half played (no summary yet), scenario 2 not started
    kept = out / "runs" / "tiny-000" / "episodes.jsonl"
    before = kept.stat().st_mtime_ns
    half = out / "runs" / "tiny-001"
    lines = (half / "episodes.jsonl").read_text().splitlines(keepends=True)
    (half / "episodes.jsonl").write_text("".join(lines[:3]))
    (half / "summary.json").unlink()
    shutil.rmtree(out / "runs" / "tiny-002")
    assert bench(out) == 0
    assert kept.stat().st_mtime_ns == before  # the finished scenario was not run again
    assert strip(read_jsonl(out / "rows.jsonl"), WALL_CLOCK) == strip(
        read_jsonl(one_worker / "rows.jsonl"), WALL_CLOCK
    )
    assert episode_rows(out) == episode_rows(one_worker)
    # other settings on the same folder are refused, naming the setting
    assert (
        main(
            [
                "bench",
                str(TINY),
                "--planner",
                "sos",
                "--episodes",
                str(EPISODES),
                "--seed",
                str(SEED),
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 2
    )
    assert "planners is ['sos', 'mean']" in capsys.readouterr().err


def test_ray_and_local_give_the_same_rows(tmp_path: Path, one_worker: Path, ray_auth_token: str) -> None:
    ray = pytest.importorskip("ray")
    try:
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)  # the session's token
        out = tmp_path / "ray"
        assert bench(out, "--executor", "ray", "--workers", "2") == 0
    finally:
        ray.shutdown()
    assert strip(read_jsonl(out / "rows.jsonl"), WALL_CLOCK | {"run_dir"}) == strip(
        read_jsonl(one_worker / "rows.jsonl"), WALL_CLOCK | {"run_dir"}
    )
    assert episode_rows(out) == episode_rows(one_worker)


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        (["--planner", "nope"], "nope"),
        (["--vehicles", "random"], "--vehicles"),
        (["--run-out", "-1"], "--run-out"),
        (["--executor", "cluster"], "--executor"),
    ],
)
def test_bad_bench_options_are_exit_2_before_anything_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture, extra: list[str], named: str
) -> None:
    out = tmp_path / "bench"
    assert main(["bench", str(TINY), "--episodes", "2", "--out", str(out), "--no-progress", *extra]) == 2
    assert named in capsys.readouterr().err
    assert not out.exists()


def test_replan_every_reaches_every_scenarios_episodes(tmp_path: Path) -> None:
    """``--replan-every`` is passed to each scenario's campaign: every episode of every scenario
    replans at the step nearest each t0 + i·S, and the bench records the period."""
    out = tmp_path / "replan"
    assert bench(out, "--workers", "1", "--replan-every", "2") == 0
    doc = json.loads((out / "bench.json").read_text())
    assert doc["options"]["replan_every"] == 2.0
    for name, rows in episode_rows(out).items():
        assert rows, name
        for r in rows:
            assert r["replans"] == len(r["replan_records"]) > 0, (name, r["planner"], r["k"])
            assert all(p["action"] in ("adopted", "kept_previous", "fallback") for p in r["replan_records"])
