"""The calibration plot, checked through matplotlib's objects: a zero count is drawn as an upper
bound (a bar with an arrow down, never a point that reads as a measured value above Δ), a plan
that is not certified is ringed, each quantity has one glyph, and a simulator sweep says what its
series are."""

from __future__ import annotations

import numpy as np
from deltalane.figures.calibration import SERIES, SIM_LABELS, UPPER_BOUND, calibration_plot
from deltalane.figures.style import plt
from deltalane.validation.sweep import SweepRow

SAMPLES = 300


def row(planner, delta, status, seen_pointwise, seen_trajectory):
    """A sweep row whose counts are ``seen_*`` of ``SAMPLES`` (intervals: the rule of three)."""

    def est(k):
        p = k / SAMPLES
        return p, max(p - 0.01, 0.0), p + 3.0 / SAMPLES

    pw, tr = est(seen_pointwise), est(seen_trajectory)
    return SweepRow(
        planner=planner,
        delta=delta,
        status=status,
        length=100.0,
        bound_max=delta * 0.9 if planner == "sos" else None,
        pointwise_max=pw[0],
        pointwise_lo=pw[1],
        pointwise_hi=pw[2],
        trajectory_risk=tr[0],
        trajectory_lo=tr[1],
        trajectory_hi=tr[2],
        samples=SAMPLES,
    )


ROWS = [
    row("sos", 0.005, "Infeasible", 0, 0),  # the fallback: nothing seen, bound 0.01 above Δ
    row("sos", 0.05, "Certified", 3, 6),
    row("mean", 0.005, "NotCertified", 9, 30),
    row("mean", 0.05, "NotCertified", 9, 30),
]


def markers(ax, marker):
    return [ln for ln in ax.lines if ln.get_marker() == marker]


def test_zero_counts_are_upper_bounds_and_the_fallback_is_ringed() -> None:
    fig = calibration_plot(ROWS, settings={"mode": "sim"})
    try:
        (ax,) = fig.axes
        # The zero-count sos row at Δ = 0.005: two bars (pointwise, trajectory) at the upper bound,
        # each with an arrow down, and no circle or square of a measured value there.
        bars = [ln for ln in markers(ax, UPPER_BOUND["marker"]) if ln.get_markersize() == UPPER_BOUND["ms"]]
        assert len(bars) == 2
        for bar in bars:
            (x,), (y,) = bar.get_xdata(), bar.get_ydata()
            assert abs(x / 0.005 - 1) < 0.1 and y == 3.0 / SAMPLES
        arrows = [a for a in ax.texts if getattr(a, "arrow_patch", None) is not None]
        assert len(arrows) == 2
        for a in arrows:
            assert a.xy[1] < a.xyann[1]  # pointing down from the bound
        for m in (SERIES["pointwise"]["marker"], SERIES["trajectory"]["marker"]):
            for ln in (ln for ln in markers(ax, m) if ln.get_markersize() != 15):  # not the rings
                xs = np.asarray(ln.get_xdata(), dtype=float)
                ys = np.asarray(ln.get_ydata(), dtype=float)[np.abs(xs / 0.005 - 1) < 0.1]
                assert not np.any(ys == 3.0 / SAMPLES), "a zero count drawn as a value"
        # Ringed: the not-certified sos row (twice: both series); mean certifies nothing, no ring.
        rings = [ln for ln in markers(ax, "o") if ln.get_markersize() == 15]
        assert len(rings) == 2
        # One glyph per quantity: no triangles at all.
        assert not [ln for ln in ax.lines if ln.get_marker() in ("^", "v", "<", ">")]
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert SIM_LABELS["pointwise"] in legend and SIM_LABELS["trajectory"] in legend
        assert not any("pointwise max" in t for t in legend)
        assert any(t.startswith("no collision: upper confidence bound") for t in legend)
        assert "not certified: fallback, the ego keeps its lane" in legend
        assert ax.get_ylabel() == "empirical rate in the simulator" and ax.get_xlabel() == "risk bound Δ"
    finally:
        plt.close(fig)


def test_a_model_sweep_keeps_the_model_labels() -> None:
    fig = calibration_plot(ROWS[1:], settings={"mode": "model"})
    try:
        legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        assert SERIES["pointwise"]["label"] in legend
        assert not any(t.startswith("no collision") for t in legend)  # every count > 0 here
        assert fig.axes[0].get_ylabel() == "empirical collision probability"
    finally:
        plt.close(fig)
