"""Δ has one rule (``Delta::new`` in ``src/scenario/delta.rs``): the campaign's ``--delta``, a
sweep's list of Δ from Python and from the command line refuse a bad Δ with its message. Each
used to carry its own copy of the check, with three different messages."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from deltalane import DeltalaneError
from deltalane.campaign import Campaign, run_campaign
from deltalane.cli import main
from deltalane.validation.sweep import run_sweep

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
RULE = re.escape("expected a number in (0, 1)")  # Delta::EXPECTED


@pytest.mark.parametrize("delta", [0.0, 1.0, -0.2, float("nan"), float("inf")])
def test_a_campaign_refuses_a_bad_delta_before_any_work(tmp_path, delta):
    c = Campaign(
        scenario=str(SCENARIOS / "highway_lane_change.toml"), episodes=1, delta=delta, out=str(tmp_path)
    )
    with pytest.raises(DeltalaneError, match=rf"--delta = .*: {RULE}"):
        run_campaign(c, echo=lambda _: None)
    assert list(tmp_path.iterdir()) == []


def test_a_sweep_names_the_bad_delta_by_its_place():
    with pytest.raises(DeltalaneError, match=rf"deltas\[1\] = 1.5: {RULE}"):
        run_sweep(SCENARIOS / "example_c.toml", deltas=[0.1, 1.5], samples=10)


def test_the_sweep_command_refuses_a_bad_delta_as_a_usage_error(tmp_path, capsys):
    assert (
        main(["sweep", str(SCENARIOS / "example_c.toml"), "--deltas", "0.1,0", "--out", str(tmp_path / "o")])
        == 2
    )
    assert "'0.1,0': Δ = 0.0: expected a number in (0, 1)" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()
