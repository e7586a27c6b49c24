import os
import secrets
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


@pytest.fixture(scope="session")
def ray_auth_token():
    """One Ray token for the whole test session, in RAY_AUTH_TOKEN.

    Ray 2.60 protects a local runtime with a token and writes one into ~/.ray/auth_token unless
    RAY_AUTH_TOKEN gives it (a later run would take that file for the user's). A process reads
    the token once, so every local runtime the tests start in this process must share it: a
    second ``ray.init`` with another token starts a cluster its own client cannot talk to."""
    saved = {v: os.environ.get(v) for v in ("RAY_AUTH_MODE", "RAY_AUTH_TOKEN")}
    os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
    try:
        yield os.environ["RAY_AUTH_TOKEN"]
    finally:
        for v, old in saved.items():
            if old is None:
                os.environ.pop(v, None)
            else:
                os.environ[v] = old
