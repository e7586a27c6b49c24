"""The Rerun viewer, run headless (Xvfb, Vulkan on Mesa's software driver), shows a replay and a raw
episode log: its own screenshot is not blank, and the replay's shows the vehicles in their colours."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from deltalane.cli import main
from deltalane.replay import read_episode
from deltalane.replay.screenshot import missing_tools, screenshot

PIL = pytest.importorskip("PIL.Image")

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
pytestmark = pytest.mark.skipif(bool(missing_tools()), reason=f"headless viewer: {missing_tools()}")


@pytest.fixture(scope="module")
def run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("shots") / "run"
    argv = ["run", str(HIGHWAY), "--seed", "2", "--episodes", "1", "--planner", "sos", "mean"]
    assert main([*argv, "--workers", "1", "--out", str(out), "--no-progress"]) == 0
    assert main(["replay", str(out), "--episode", "0"]) == 0
    return out


def pixels(png: Path) -> np.ndarray:
    return np.asarray(PIL.open(png).convert("RGB"), dtype=int)


def near(img: np.ndarray, rgb, tol: int = 30) -> int:
    """How many pixels are within ``tol`` of ``rgb`` in every channel."""
    return int((np.abs(img - np.asarray(rgb)).max(axis=2) <= tol).sum())


def not_blank(img: np.ndarray) -> None:
    flat = img.reshape(-1, 3)
    assert img.shape[0] > 500 and img.shape[1] > 800
    assert flat.std(axis=0).max() > 10, "one colour"
    assert len(np.unique(flat[::7], axis=0)) > 200, "hardly anything drawn"


def test_the_replay_of_two_planners_is_not_blank_and_shows_the_vehicles(run: Path, tmp_path: Path) -> None:
    png = screenshot(run / "episode_0.rrd", tmp_path / "replay.png")
    img = pixels(png)
    not_blank(img)
    ep = read_episode(next(run.glob("episodes/mean/*.mcap")))
    top = img[: img.shape[0] // 2]  # the two top views
    for name, rgb in ep.colors.items():
        assert near(top, rgb) > 50, f"{name} ({rgb}) is not drawn"


def test_the_raw_log_is_not_blank(run: Path, tmp_path: Path) -> None:
    png = screenshot(next(run.glob("episodes/sos/*.mcap")), tmp_path / "raw.png")
    not_blank(pixels(png))
