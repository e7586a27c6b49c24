"""Plans and scenarios cross process boundaries as objects: pickled exactly, compared on the Rust
value, and a campaign plans once, in its own process (its workers receive the plans)."""

from __future__ import annotations

import os
import pickle
import shutil
from pathlib import Path

import deltalane
import pytest
from deltalane._core import Plan, plans_made
from deltalane.campaign import Campaign, run_campaign

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / "scenarios").glob("*.toml"))
HIGHWAY = ROOT / "scenarios" / "highway_lane_change.toml"
CERTIFYING = {"sos": True, "rrt-sos": True, "mean": False, "grid": False}
"""The planners that certify (src/planner/mod.rs: sos and rrt-sos); mean and grid are baselines."""


@pytest.fixture(scope="module")
def shipped_plans() -> list[tuple[str, Plan]]:
    """A plan of every planner on every shipped scenario."""
    return [
        (f"{path.name}/{planner}", deltalane.plan(path, planner=planner, time_limit=30))
        for path in SHIPPED
        for planner in deltalane.planners()
    ]


def test_the_shipped_plans_are_certified_and_not(shipped_plans: list[tuple[str, Plan]]) -> None:
    # so that the round trips below cover both kinds (mean is NotCertified on highway_lane_change)
    statuses = {plan.status for _, plan in shipped_plans}
    assert "Certified" in statuses and statuses - {"Certified"}


def test_every_plan_pickles_and_reads_back_from_json_exactly(shipped_plans: list[tuple[str, Plan]]) -> None:
    for name, plan in shipped_plans:
        assert pickle.loads(pickle.dumps(plan)) == plan, name
        assert Plan.from_json(plan.to_json(certificate=True)) == plan, name
        assert Plan.from_bytes(plan.to_bytes()) == plan, name


def test_plans_compare_every_field_certificate_included(shipped_plans: list[tuple[str, Plan]]) -> None:
    plans = dict(shipped_plans)
    sos, mean = plans["highway_lane_change.toml/sos"], plans["highway_lane_change.toml/mean"]
    assert sos != mean and sos != sos.to_json()
    # the same plan without its Gram matrices is another plan
    assert Plan.from_json(sos.to_json(certificate=False)) != sos
    # the same path planned again differs in its wall-clock solve_time_s only
    again = deltalane.plan(HIGHWAY, planner="sos")
    assert again.waypoints == sos.waypoints and again.solve_time_s != sos.solve_time_s and again != sos


def test_a_plan_knows_whether_its_planner_certifies(shipped_plans: list[tuple[str, Plan]]) -> None:
    assert set(CERTIFYING) == set(deltalane.planners())
    for name, plan in shipped_plans:
        assert plan.certifies is CERTIFYING[plan.planner], name


def test_bytes_that_are_not_a_plan_are_an_error() -> None:
    with pytest.raises(deltalane.DeltalaneError, match="not a pickled plan"):
        Plan.from_bytes(b"\x00not a plan")


def test_every_shipped_scenario_pickles_and_compares() -> None:
    scenarios = [deltalane.load_scenario(p) for p in SHIPPED]
    for sc in scenarios:
        back = pickle.loads(pickle.dumps(sc))
        assert back == sc and back.hash == sc.hash and back.path == sc.path
    assert scenarios[0] != scenarios[1] and scenarios[0] != scenarios[0].name


def test_a_scenario_given_by_a_relative_path_unpickles_in_another_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(ROOT)
    sc = deltalane.load_scenario("scenarios/example_a.toml")
    data = pickle.dumps(sc)
    monkeypatch.chdir(tmp_path)
    back = pickle.loads(data)
    assert back == sc and back.path == "scenarios/example_a.toml"


def test_a_plan_with_delta_and_segments_overrides_is_the_same_on_an_unpickled_scenario() -> None:
    # --delta and --segments are arguments of the planners, applied to the scenario in Rust
    sc = deltalane.load_scenario(HIGHWAY)
    here = deltalane.plan(sc, delta=0.02, segments=5)
    there = deltalane.plan(pickle.loads(pickle.dumps(sc)), delta=0.02, segments=5)
    assert (there.status, there.waypoints, there.delta) == (here.status, here.waypoints, 0.02)
    assert len(here.waypoints) == 6
    assert pickle.loads(pickle.dumps(here)) == here


def test_a_scenario_changed_on_disk_is_refused_when_unpickled(tmp_path: Path) -> None:
    path = tmp_path / "a.toml"
    shutil.copy(ROOT / "scenarios" / "example_a.toml", path)
    data = pickle.dumps(deltalane.load_scenario(path))
    path.write_text(path.read_text() + "\n# edited\n")
    with pytest.raises(deltalane.DeltalaneError, match=r"a\.toml: changed since the scenario was pickled"):
        pickle.loads(data)


def test_a_scenario_made_from_text_cannot_be_pickled() -> None:
    sc = deltalane.scenario_from_str((ROOT / "scenarios" / "example_a.toml").read_text(), "inline")
    with pytest.raises(deltalane.DeltalaneError, match="not loaded from a file"):
        pickle.dumps(sc)


def test_a_campaign_with_two_workers_plans_once_in_its_own_process(tmp_path: Path) -> None:
    # Workers are forked from a fork server, so they are counted by Rust's own counter of plans
    # (every planner runs through `planner::plan`), which each worker reports with its rows.
    before = plans_made()
    result = run_campaign(
        Campaign(
            scenario=HIGHWAY, episodes=4, planners=("sos", "mean", "mobil"), seed=3, workers=2,
            out=tmp_path / "run", logs="none", progress=False,
        ),
        echo=lambda _: None,
    )  # fmt: skip
    assert result.summary["complete"] and len(result.rows) == 12
    assert plans_made() - before == 2  # sos and mean, here; mobil does not plan
    # every row was played by the parent's plan: its planning_time is that plan's solve_time_s
    assert set(result.plans) == {"sos", "mean"}
    for row in result.rows:
        plan = result.plans.get(row["planner"])
        assert row["planning_time"] == (plan.solve_time_s if plan else None), row["planner"]
    assert result.worker_plans and os.getpid() not in result.worker_plans
    assert set(result.worker_plans.values()) == {0}
