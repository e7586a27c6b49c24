"""``deltalane.plan`` from Python mirrors the Rust planner tests."""

import json

import deltalane
import pytest
from deltalane import DeltalaneError


def test_sos_plan_is_certified_and_bounded(scenarios_dir):
    p = deltalane.plan(scenarios_dir / "example_c.toml")
    assert p.status == "Certified" and p.certified
    assert len(p.waypoints) == 3
    for _, bound in p.max_risk_bound:
        assert bound <= 0.1 + 1e-9
    doc = json.loads(p.to_json(certificate=True))
    assert doc["verification"]["sos_passed"] == doc["verification"]["entries"] == 4
    assert len(doc["certificate"]["entries"]) == 4


def test_delta_and_segments_override(scenarios_dir):
    p = deltalane.plan(scenarios_dir / "example_c.toml", delta=0.3, segments=4)
    assert p.delta == 0.3 and len(p.waypoints) == 5
    tight = deltalane.plan(scenarios_dir / "example_c.toml", delta=0.05, segments=4)
    assert tight.length > p.length, "a smaller Δ keeps further away"


def test_bad_arguments_raise(scenarios_dir):
    with pytest.raises(DeltalaneError, match="unknown planner 'rrt'"):
        deltalane.plan(scenarios_dir / "example_c.toml", planner="rrt")
    with pytest.raises(DeltalaneError, match="segments = 0"):
        deltalane.plan(scenarios_dir / "example_c.toml", segments=0)
    with pytest.raises(DeltalaneError, match="delta"):
        deltalane.plan(scenarios_dir / "example_c.toml", delta=2.0)
