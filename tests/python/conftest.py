from pathlib import Path

import deltalane
import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture
def scenarios_dir() -> Path:
    return SCENARIOS


@pytest.fixture(scope="module")
def scenario() -> deltalane.Scenario:
    """The default highway scenario."""
    return deltalane.load_scenario(SCENARIOS / "highway_lane_change.toml")


@pytest.fixture(scope="module")
def sos_plan(scenario: deltalane.Scenario) -> deltalane.Plan:
    """Its certified sos plan."""
    plan = deltalane.plan(scenario, planner="sos")
    assert plan.status == "Certified", plan.message
    return plan
