"""Planners and policies as plugins: ``deltalane.certify``, ``deltalane.Trajectory``, the registry
and ``deltalane run --planner module:Name`` with the real planners, highway-env and logs."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys
from pathlib import Path

import deltalane
import pytest
from deltalane import DeltalaneError, Trajectory
from deltalane.plugins import plan_with, plugin, registered

ROOT = Path(__file__).resolve().parents[2]
HIGHWAY = ROOT / "scenarios" / "highway_lane_change.toml"


# --- Trajectory and certify ------------------------------------------------------------------------


def test_a_trajectory_is_validated_pickled_and_evaluated() -> None:
    t = Trajectory([0.0, 1.0, 3.0], [(0.0, 0.0), (10.0, 0.0), (30.0, 4.0)])
    assert pickle.loads(pickle.dumps(t)) == t and t != Trajectory([0.0, 3.0], [(0.0, 0.0), (30.0, 4.0)])
    assert t.position(2.0) == [20.0, 2.0] and t.velocity(2.0) == (10.0, 2.0) and t.piece(0.5) == 0
    assert t.knot_times == t.times == [0.0, 1.0, 3.0] and len(t) == 3
    with pytest.raises(DeltalaneError, match="expected strictly increasing times"):
        Trajectory([0.0, 0.0], [(0.0, 0.0), (1.0, 0.0)])


@pytest.mark.parametrize("name", deltalane.planners())
def test_certify_agrees_with_plan_on_the_built_in_plans(scenario: deltalane.Scenario, name: str) -> None:
    p = deltalane.plan(scenario, planner=name)
    c = deltalane.certify(scenario, p.trajectory, planner=name)
    assert c.status in ("Certified", "NotCertified")
    if p.status not in ("Certified", "NotCertified"):  # the planner's own outcome (Infeasible, …)
        assert name != "sos", p.message
        return
    assert (c.status, c.message, c.max_risk_bound, c.length) == (
        p.status,
        p.message,
        p.max_risk_bound,
        p.length,
    )
    mine, theirs = json.loads(c.to_json(certificate=True)), json.loads(p.to_json(certificate=True))
    for key in ("verification", "certificate", "obstacles", "times", "waypoints", "delta"):
        assert mine[key] == theirs[key], key
    assert deltalane.certify(scenario, p).status == p.status  # a Plan's trajectory
    assert deltalane.certify(scenario, p).planner == "external"


def test_certify_at_another_delta_is_the_planners_certificate_there(scenario: deltalane.Scenario) -> None:
    p = deltalane.plan(scenario, delta=0.2, planner="sos")
    c = deltalane.certify(scenario, p.trajectory, delta=0.2, planner="sos")
    assert c.delta == 0.2 and (c.status, c.max_risk_bound) == (p.status, p.max_risk_bound)


def test_a_colliding_trajectory_is_not_certified(scenario: deltalane.Scenario) -> None:
    # straight into the slower leader (35 m ahead at 18 m/s), then across: through the leader
    leader = scenario.vehicle_motion(0, list(scenario.sample(0, 0)["eta"].values()))
    x1, x2 = leader.centre(scenario.tf)
    t = Trajectory([scenario.t0, scenario.tf], [tuple(scenario.start), (x1, x2)])
    c = deltalane.certify(scenario, t)
    assert c.status == "NotCertified" and "certificate fails" in c.message
    assert max(b for _, b in c.max_risk_bound) > c.delta


def test_certify_refuses_a_trajectory_off_the_horizon(scenario: deltalane.Scenario) -> None:
    with pytest.raises(DeltalaneError, match=r"expected the scenario's horizon \[0, 4\]"):
        deltalane.certify(scenario, Trajectory([0.0, 2.0], [(0.0, 0.0), (50.0, 0.0)]))


# --- the registry --------------------------------------------------------------------------------------


def test_the_built_in_planners_are_entry_points() -> None:
    assert list(registered())[:5] == ["sos", "rrt-sos", "mean", "grid", "mobil"]
    assert plugin("sos").kind == "planner" and plugin("mobil").kind == "self-driving"
    assert plugin("tests.plugins:GapPolicy").kind == "policy"


def test_an_open_loop_plugin_gets_its_certificate_status(scenario: deltalane.Scenario) -> None:
    p = plan_with(plugin("tests.plugins:Straight"), scenario, 0.05)
    assert p.planner == "tests.plugins:Straight" and p.accepted_by_planner
    assert p.status == deltalane.certify(scenario, p.trajectory).status == "NotCertified"
    assert "must equal 4" in p.message  # it never reaches the goal lane: a limit it breaks


@pytest.mark.parametrize(
    ("name", "fragment"),
    [
        ("nosuch", "expected one of sos, rrt-sos, mean, grid, mobil"),
        ("tests.nosuch:X", "cannot import module 'tests.nosuch'"),
        ("tests.plugins:Nope", "has no attribute 'Nope'"),
        ("tests.plugins:Nothing", "has no plan(scenario, delta)"),
    ],
)
def test_a_bad_plugin_name_is_an_error_naming_it(name: str, fragment: str) -> None:
    with pytest.raises(DeltalaneError, match=f"--planner={name!r}") as e:
        plugin(name)
    assert fragment in str(e.value)


def test_a_planner_returning_no_trajectory_is_an_error(scenario: deltalane.Scenario) -> None:
    with pytest.raises(DeltalaneError, match="returned list: expected a deltalane.Trajectory"):
        plan_with(plugin("tests.plugins:NotATrajectory"), scenario, 0.05)


# --- deltalane run -----------------------------------------------------------------------------------


def _run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("deltalane")
    return subprocess.run([str(exe), *args], cwd=cwd, capture_output=True, text=True, timeout=600)


def test_run_with_plugins_rows_summary_logs_and_replay(tmp_path: Path) -> None:
    out = tmp_path / "run"
    straight, policy = "tests.plugins:Straight", "tests.plugins:GapPolicy"
    r = _run(
        "run", str(HIGHWAY), "--planner", straight, policy, "sos",
        "--episodes", "4", "--workers", "2", "--out", str(out), "--no-progress",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    by = {p: [row for row in rows if row["planner"] == p] for p in (straight, policy, "sos")}
    assert all(len(v) == 4 for v in by.values())
    assert {row["plan_status"] for row in by[straight]} == {"NotCertified"}  # its certificate status
    assert {row["plan_status"] for row in by["sos"]} == {"Certified"}
    assert {(row["plan_status"], row["tracking"]) for row in by[policy]} == {("Online", "policy")}
    assert all(row["goal_reached"] for row in by[policy])  # the meta-actions changed lane
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["planners"]) == {straight, policy, "sos"}
    assert summary["planners"][straight]["plan_status"] == "NotCertified"
    for row in rows:
        assert (out / row["log"]).is_file()
    check = _run("logs", "check", str(out))
    assert check.returncode == 0 and "13 ok, 0 not ok" in check.stdout
    replay = _run("replay", str(out), "--episode", "1", "--save", str(tmp_path / "r.rrd"))
    assert replay.returncode == 0, replay.stderr
    # one recording of the episode, every planner below its folder's name
    # (Rerun escapes the ':' of an entity path part)
    assert b"/tests.plugins\\:GapPolicy/episode" in (tmp_path / "r.rrd").read_bytes()
    # the same rows in this process as in two workers (but for the times measured)
    one = tmp_path / "one"
    r = _run(
        "run", str(HIGHWAY), "--planner", straight, policy, "sos",
        "--episodes", "4", "--workers", "1", "--out", str(one), "--no-progress", "--logs", "none",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    same = [json.loads(line) for line in (one / "episodes.jsonl").read_text().splitlines()]
    strip = [{k: v for k, v in row.items() if k not in ("wall_time", "log", "planning_time")} for row in rows]
    assert [
        {k: v for k, v in row.items() if k not in ("wall_time", "log", "planning_time")} for row in same
    ] == strip


def test_run_with_a_bad_plugin_is_exit_code_2(tmp_path: Path) -> None:
    r = _run(
        "run",
        str(HIGHWAY),
        "--planner",
        "tests.plugins:Nope",
        "--episodes",
        "1",
        "--out",
        str(tmp_path / "x"),
    )
    assert r.returncode == 2 and "--planner='tests.plugins:Nope'" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x").exists()


def test_the_readme_policy_runs_from_its_own_folder(tmp_path: Path) -> None:
    """The README's example policy, as a user saves it, beside sos and mobil."""
    text = (ROOT / "README.md").read_text()
    code = text.split("```python\n# my_policy.py", 1)[1].split("```", 1)[0]
    assert len(code.splitlines()) <= 20
    (tmp_path / "my_policy.py").write_text("# my_policy.py" + code)
    out = tmp_path / "run"
    r = _run(
        "run", str(HIGHWAY), "--planner", "my_policy:GapPolicy", "sos", "mobil",
        "--episodes", "3", "--out", str(out), "--no-progress", "--logs", "none",
        cwd=tmp_path,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert list(summary["planners"]) == ["my_policy:GapPolicy", "sos", "mobil"]
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert all(row["goal_reached"] for row in rows if row["planner"] == "my_policy:GapPolicy")


def test_plan_prints_an_open_loop_plugins_certificate() -> None:
    r = _run("plan", str(HIGHWAY), "--planner", "tests.plugins:Straight")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("tests.plugins:Straight NotCertified  length   100.0000")
    bad = _run("plan", str(HIGHWAY), "--planner", "tests.plugins:GapPolicy")
    assert bad.returncode == 2 and "a policy plugin makes no plan at t0" in bad.stderr


def test_an_installed_plugin_is_selected_by_its_entry_point_name(tmp_path: Path) -> None:
    """A distribution that declares an entry point of ``deltalane.planners`` (as ``pip install``
    writes it) makes its planner a name of ``--planner`` and of the registry."""
    dist = tmp_path / "site" / "straight_plugin-0.1.dist-info"
    dist.mkdir(parents=True)
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: straight-plugin\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[deltalane.planners]\nstraight = tests.plugins:Straight\n")
    env = {**os.environ, "PYTHONPATH": f"{tmp_path / 'site'}:{ROOT}"}
    out = tmp_path / "run"
    exe = Path(sys.executable).with_name("deltalane")
    args = [
        "run",
        str(HIGHWAY),
        "--planner",
        "straight",
        "--episodes",
        "2",
        "--out",
        str(out),
        "--no-progress",
    ]
    r = subprocess.run([str(exe), *args], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert [(row["planner"], row["plan_status"]) for row in rows] == [("straight", "NotCertified")] * 2
    listed = subprocess.run(
        [sys.executable, "-c", "from deltalane.plugins import registered; print(list(registered()))"],
        env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert listed.stdout.strip() == "['sos', 'rrt-sos', 'mean', 'grid', 'mobil', 'straight']"


def test_a_policy_action_outside_the_action_space_is_exit_code_2(tmp_path: Path) -> None:
    r = _run(
        "run", str(HIGHWAY), "--planner", "tests.plugins:BadAction", "--episodes", "1",
        "--out", str(tmp_path / "x"), "--no-progress", "--logs", "none",
    )  # fmt: skip
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert (
        "policy 'tests.plugins:BadAction': action 7 at t = 0 s is not in the action space Discrete(5)"
        in r.stderr
    )


def test_a_continuous_policy_that_leaves_the_road_ends_its_episodes(tmp_path: Path) -> None:
    out = tmp_path / "run"
    r = _run(
        "run", str(HIGHWAY), "--planner", "tests.plugins:Steer", "--episodes", "2",
        "--out", str(out), "--no-progress", "--logs", "none",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    rows = [json.loads(line) for line in (out / "episodes.jsonl").read_text().splitlines()]
    assert [row["tracking"] for row in rows] == ["policy"] * 2
    assert all(row["steps"] < 60 and not row["goal_reached"] for row in rows)  # ended off road
