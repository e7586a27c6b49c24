"""Under ``allocation = "total"`` the sos planner chooses each vehicle's Δ_j (iterative risk
allocation, ``src/planner/allocation.rs``); the rest of the harness takes them from the plan:

* the campaign's verdict checks each vehicle against the Δ_j its planner's plan was certified
  with, and a planner that does not choose keeps the even split;
* the episode logs draw each contour on the boundary of the plan's own Δ_j;
* a replanning run keeps the scenario's even split throughout (its first plan and its replans
  plan with ``reallocate=False``): Δ_j chosen for the prior at t0 do not suit the replans;
* a choice that breaks the rule is an error naming it.
"""

from __future__ import annotations

import json
from pathlib import Path

import deltalane
import numpy as np
import pytest
from deltalane.campaign import read_jsonl
from deltalane.cli import main
from deltalane.replay import read_episode
from deltalane.sim.replan import chosen_deltas

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
DELTA = 0.01


@pytest.fixture(scope="module")
def total(tmp_path_factory: pytest.TempPathFactory) -> Path:
    text = HIGHWAY.read_text().replace("segments = 6\n", 'segments = 6\nallocation = "total"\n', 1)
    path = tmp_path_factory.mktemp("total") / "highway_total.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def run(total: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run") / "run"
    argv = ["run", str(total), "--seed", "2", "--episodes", "3", "--delta", str(DELTA)]
    assert (
        main([*argv, "--planner", "sos", "mean", "--workers", "1", "--out", str(out), "--no-progress"]) == 0
    )
    return out


def test_sos_chooses_its_delta_j_and_keeps_their_sum_within_delta(total: Path) -> None:
    sc = deltalane.load_scenario(total)
    p = deltalane.plan(sc, delta=DELTA)
    even = deltalane.plan(sc, delta=DELTA, reallocate=False)
    assert p.certified and even.certified
    chosen = chosen_deltas(p)
    assert chosen is not None and sum(chosen) <= DELTA
    assert chosen_deltas(even) == pytest.approx((DELTA / 3,) * 3)
    assert chosen[1] > DELTA / 3, "the follower, the tight one, receives the others' slack"
    assert p.length < even.length
    assert deltalane.verify(p, sc, delta=DELTA).verified


def test_a_plan_at_given_delta_j_keeps_them_and_a_sum_above_delta_is_refused(total: Path) -> None:
    sc = deltalane.load_scenario(total)
    given = (0.001, 0.007, 0.001)
    p = deltalane.plan(sc, delta=DELTA, deltas=given, reallocate=False)
    assert chosen_deltas(p) == given
    with pytest.raises(deltalane.DeltalaneError, match="the Δ_j sum to"):
        deltalane.plan(sc, delta=DELTA, deltas=(0.005, 0.005, 0.005))


def test_the_verdict_checks_each_planner_against_its_own_delta_j(run: Path) -> None:
    doc = json.loads((run / "run.json").read_text())
    summary = json.loads((run / "summary.json").read_text())
    for planner in ("sos", "mean"):
        planned = {o["name"]: o["delta"] for o in doc["plans"][planner]["obstacles"]}
        assert summary["planners"][planner]["guarantee"]["delta"] == pytest.approx(planned)
    assert summary["planners"]["mean"]["guarantee"]["delta"] == pytest.approx(summary["vehicle_deltas"])
    assert summary["planners"]["sos"]["guarantee"]["delta"] != pytest.approx(summary["vehicle_deltas"])


def test_each_logged_contour_lies_on_its_plans_delta_j_boundary(total: Path, run: Path) -> None:
    sc = deltalane.load_scenario(total)
    index = {o["name"]: j for j, o in enumerate(sc.obstacles())}
    plans = json.loads((run / "run.json").read_text())["plans"]
    for row in read_jsonl(run / "episodes.jsonl"):
        planned = {o["name"]: o["delta"] for o in plans[row["planner"]]["obstacles"]}
        ep = read_episode(run / row["log"])
        assert set(ep.contours) == set(planned)
        for name, steps in ep.contours.items():
            for t, xy in (steps[0], steps[-1]):
                assert len(xy) > 0, f"{name} at t = {t}: no contour points"
                # The contour drawn at the plan's Δ_j, not at the scenario's even split.
                at_plan = sc.contour_points(index[name], t, delta=planned[name], rays=len(xy))
                at_rule = sc.contour_points(index[name], t, delta=DELTA / 3, rays=len(xy))
                assert np.allclose(xy, at_plan, rtol=0, atol=1e-4), (
                    row["planner"],
                    name,
                    t,
                )  # float32 in the log
                if row["planner"] == "sos":
                    assert np.abs(xy - np.array(at_rule)).max() > 0.01, (name, t)
                else:
                    assert np.allclose(xy, at_rule, rtol=0, atol=1e-4), (row["planner"], name, t)


def test_a_replanning_run_keeps_the_even_split(total: Path, tmp_path: Path) -> None:
    argv = ["run", str(total), "--seed", "2", "--episodes", "2", "--delta", str(DELTA), "--planner", "sos"]
    assert (
        main([*argv, "--replan-every", "1", "--out", str(tmp_path / "r"), "--no-progress", "--no-logs"]) == 0
    )
    doc = json.loads((tmp_path / "r" / "run.json").read_text())
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert [o["delta"] for o in doc["plans"]["sos"]["obstacles"]] == pytest.approx([DELTA / 3] * 3)
    assert summary["planners"]["sos"]["guarantee"]["delta"] == pytest.approx(summary["vehicle_deltas"])
    rows = read_jsonl(tmp_path / "r" / "episodes.jsonl")
    assert all(r["replans_certified"] > 0 for r in rows)
