"""An episode log draws each obstacle's contour at the Δ_j the planner enforced.

The logs used to draw every contour at the run's Δ, so under
``allocation = "total"`` or an obstacle's own ``delta`` the replay showed a
contour other than the one that was certified. The fixture is the default
highway scenario with ``allocation = "total"`` and the follower's own
Δ = 0.01: the run's Δ = 0.05 leaves (0.05 − 0.01) / 2 = 0.02 each to the
leader and the vehicle ahead. It is planned, played and logged through the
real campaign; the logged contour points are decoded and their Cantelli
risk bound (``Scenario.risk_bound``, independent of the log writer) is
checked to equal each obstacle's Δ_j.
"""

from __future__ import annotations

import json
from pathlib import Path

import deltalane
import numpy as np
import pytest
from deltalane.campaign import read_jsonl
from deltalane.cli import main
from deltalane.replay import read_episode, wire
from mcap.reader import make_reader

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
RUN_DELTA, FOLLOWER_DELTA = 0.05, 0.01
EXPECTED = {"leader": 0.02, "follower": FOLLOWER_DELTA, "ahead": 0.02}  # the "total" rule, by hand
BOUNDARY_TOLERANCE = 1e-5  # the boundary points lie a relative 1e-7 inside the contour


@pytest.fixture(scope="module")
def total_allocation(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The highway scenario with ``allocation = "total"`` and the follower's own Δ."""
    text = HIGHWAY.read_text()
    text = text.replace("segments = 6\n", 'segments = 6\nallocation = "total"\n', 1)
    follower = 'name = "follower"        # faster vehicle behind in the target lane\n'
    assert follower in text, "the fixture edits the follower of highway_lane_change.toml"
    text = text.replace(follower, f"{follower}delta = {FOLLOWER_DELTA}\n", 1)
    path = tmp_path_factory.mktemp("total") / "highway_total.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def run(total_allocation: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("run") / "run"
    argv = ["run", str(total_allocation), "--seed", "3", "--episodes", "2", "--planner", "sos", "mean"]
    assert main([*argv, "--workers", "1", "--out", str(out), "--no-progress"]) == 0
    return out


def test_the_fixture_allocates_as_the_readme_says(total_allocation: Path) -> None:
    sc = deltalane.load_scenario(total_allocation)
    assert sc.delta == RUN_DELTA
    assert {o["name"]: o["delta"] for o in sc.obstacles()} == pytest.approx(EXPECTED)


def test_each_logged_contour_lies_on_its_delta_j_boundary(total_allocation: Path, run: Path) -> None:
    sc = deltalane.load_scenario(total_allocation)
    index = {o["name"]: j for j, o in enumerate(sc.obstacles())}
    for row in read_jsonl(run / "episodes.jsonl"):
        ep = read_episode(run / row["log"])
        assert set(ep.contours) == set(EXPECTED)
        for name, steps in ep.contours.items():
            for t, xy in (steps[0], steps[len(steps) // 2], steps[-1]):
                assert len(xy) > 0, f"{name} at t = {t}: no contour points"
                risk = sc.risk_bound(index[name], xy[:, 0].copy(), xy[:, 1].copy(), t)
                assert np.abs(risk - EXPECTED[name]).max() < BOUNDARY_TOLERANCE, (name, t, risk)
                assert np.abs(risk - RUN_DELTA).min() > 0.01, f"{name} is drawn at the run's Δ"


def test_the_meta_and_the_metrics_record_each_delta_j(run: Path) -> None:
    row = read_jsonl(run / "episodes.jsonl")[0]
    ep = read_episode(run / row["log"])
    assert ep.meta["delta"] == RUN_DELTA
    assert ep.meta["obstacle_delta"] == pytest.approx(EXPECTED)
    series: dict[str, list[float]] = {}
    with open(run / row["log"], "rb") as f:
        reader = make_reader(f)
        record = next(m for m in reader.iter_metadata() if m.name == "episode")
        assert json.loads(record.metadata["obstacle_delta"]) == pytest.approx(EXPECTED)
        for _, channel, message in reader.iter_messages(topics=[f"/metrics/delta/{n}" for n in EXPECTED]):
            series.setdefault(channel.topic, []).extend(wire.float64_multi_array(message.data))
    for name, delta in EXPECTED.items():
        values = series[f"/metrics/delta/{name}"]
        assert values == pytest.approx([delta] * row["instants"]), name
    assert set(ep.delta.value) == {RUN_DELTA}, "/metrics/delta stays the run's Δ"
