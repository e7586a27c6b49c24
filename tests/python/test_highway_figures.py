"""The highway figures read as a reviewer needs them: checked through matplotlib's objects (axes,
labels, lines, aspect, legend), not through pixels."""

from __future__ import annotations

from pathlib import Path

import deltalane
import numpy as np
import pytest
from deltalane.figures.highway import VERTICAL_EXAGGERATION, highway_plot
from deltalane.figures.plans import plan_figure
from deltalane.figures.style import plt

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"


@pytest.fixture(scope="module")
def scenario():
    return deltalane.load_scenario(HIGHWAY)


@pytest.fixture(scope="module")
def plans(scenario):
    return [deltalane.plan(scenario, planner=p) for p in ("sos", "mean")]


def test_one_top_view_per_time_with_lanes_in_metres_then_the_timing(scenario, plans) -> None:
    fig = highway_plot(scenario, plans, panels=3)
    try:
        axes = fig.axes
        assert len(axes) == 5
        top, x1_t, x2_t = axes[:3], axes[3], axes[4]
        road = scenario.road()
        boundaries = [road.lane_width * (k - 0.5) for k in range(road.lanes + 1)]
        times = np.linspace(scenario.t0, scenario.tf, 3)
        for ax, t in zip(top, times, strict=True):
            assert ax.get_ylabel() == "x2 [m]"
            assert ax.get_aspect() == VERTICAL_EXAGGERATION
            # The road: its edges and the lines between lanes, horizontal, across the whole view.
            flat = sorted(
                {
                    ln.get_ydata()[0]
                    for ln in ax.lines
                    if np.ptp(ln.get_ydata()) == 0 and len(ln.get_ydata()) == 2
                }
            )
            assert all(any(abs(y - b) < 1e-9 for y in flat) for b in boundaries), flat
            # The panel says its time; each obstacle's contour is a closed, smooth curve.
            assert any(tx.get_text() == f"t = {t:.2f} s" for tx in ax.texts)
            rings = [ln for ln in ax.lines if len(ln.get_xdata()) > 100]
            assert len(rings) == len(scenario.obstacles())
            for ring in rings:
                xy = np.column_stack([ring.get_xdata(), ring.get_ydata()])
                assert np.allclose(xy[0], xy[-1])
                steps = np.hypot(*np.diff(xy, axis=0).T)
                assert steps.max() < 0.1 * steps.sum()  # many short segments, no jagged jumps
        assert top[-1].get_xlabel() == "x1 [m]"
        assert (x1_t.get_ylabel(), x2_t.get_ylabel(), x2_t.get_xlabel()) == ("x1 [m]", "x2 [m]", "t [s]")
        # The timing panels tell the plans apart: one curve per plan, x1(t) from the plan itself.
        for ax in (x1_t, x2_t):
            curves = [ln for ln in ax.lines if ln.get_label() in ("sos", "mean")]
            assert [c.get_label() for c in curves] == ["sos", "mean"]
        for p, c in zip(plans, [ln for ln in x1_t.lines if ln.get_label() in ("sos", "mean")], strict=True):
            t, x1 = c.get_xdata(), c.get_ydata()
            assert x1[len(t) // 2] == pytest.approx(p.position(float(t[len(t) // 2]))[0])
        # The legend names the plans, the contours and the markers; the title states the exaggeration.
        (legend,) = fig.legends
        texts = [tx.get_text() for tx in legend.get_texts()]
        assert "start" in texts and any(s.startswith("sos (") for s in texts)
        assert any("inner Δ-contour" in s for s in texts)
        assert f"vertical exaggeration ×{VERTICAL_EXAGGERATION:g}" in legend.get_title().get_text()
    finally:
        plt.close(fig)


def test_plan_figure_of_a_road_scenario_is_the_highway_figure(tmp_path, scenario, plans) -> None:
    out = plan_figure(scenario, plans, tmp_path / "plans.png")
    assert out.stat().st_size > 10_000
    with pytest.raises(ValueError, match="need a scenario with a \\[road\\]"):
        highway_plot(deltalane.load_scenario(HIGHWAY.with_name("example_c.toml")), [])
