"""Calibration figures: empirical risk against Δ, and the risk along one trajectory."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.ticker import NullFormatter

from deltalane.figures.plans import PLANNER_STYLE
from deltalane.figures.style import plt, save

__all__ = ["calibration_figure", "calibration_plot", "risk_over_time_figure"]

# One glyph per quantity: filled circle, open square, open diamond.
SERIES = {
    "pointwise": dict(marker="o", ls="-", mfc=None, label="pointwise max (per obstacle, per instant)"),
    "trajectory": dict(marker="s", ls="--", mfc="none", label="trajectory level (any obstacle, any t)"),
    "bound": dict(marker="D", ls=":", mfc="none", label="certified bound (largest along the plan)"),
}
#: What the measured series are in a sweep through the simulator (``Sweep.settings["mode"] == "sim"``).
SIM_LABELS = {
    "pointwise": "per-instant footprint-overlap rate (all steps of all episodes)",
    "trajectory": "per-episode collision rate (highway-env)",
}
UPPER_BOUND = dict(marker="_", ms=14, mew=2.0)
"""The glyph of a zero count: a bar at the upper confidence bound, with an arrow down from it."""


def _colour(planner: str, k: int) -> str:
    if planner in PLANNER_STYLE:
        return PLANNER_STYLE[planner]["color"]
    return f"C{(k + 3) % 10}"


def _estimate(row, key: str) -> tuple[float, float, float]:
    """(p, lo, hi) of a row's ``pointwise`` or ``trajectory`` series."""
    if key == "pointwise":
        return row.pointwise_max, row.pointwise_lo, row.pointwise_hi
    return row.trajectory_risk, row.trajectory_lo, row.trajectory_hi


def _floor(rows) -> float:
    """The bottom of the log axis: below every positive value shown, and below Δ / 10."""
    values = [r.delta / 10 for r in rows]
    for r in rows:
        for v in (r.pointwise_lo, r.pointwise_hi, r.trajectory_lo, r.trajectory_hi, r.bound_max):
            if v is not None and v > 0:
                values.append(v / 3)
    return min(values) if values else 1e-6


def _series(ax, xs, est, colour, style, floor) -> None:
    """One series: counted points with Clopper–Pearson error bars, joined by a line; a zero count
    as its upper confidence bound only (a bar with an arrow down, not joined: no value was seen)."""
    if not est:
        return
    xs = np.asarray(xs, dtype=float)
    p, lo, hi = np.asarray(est, dtype=float).T
    seen = p > 0
    mfc = colour if style["mfc"] is None else style["mfc"]
    if seen.any():
        yerr = np.vstack([p[seen] - np.maximum(lo[seen], floor), hi[seen] - p[seen]])
        ax.errorbar(
            xs[seen],
            p[seen],
            yerr=yerr,
            color=colour,
            marker=style["marker"],
            mfc=mfc,
            ls="none",
            capsize=3,
            ms=6,
            lw=1.2,
        )
        ax.plot(xs[seen], p[seen], color=colour, ls=style["ls"], lw=1.0, alpha=0.8)
    for x, h in zip(xs[~seen], hi[~seen], strict=True):
        ax.plot([x], [h], color=colour, ls="none", **UPPER_BOUND)
        ax.annotate(
            "",
            xy=(x, max(h / 4, floor)),
            xytext=(x, h),
            arrowprops=dict(arrowstyle="-|>", color=colour, lw=1.2, ls=style["ls"], shrinkA=0, shrinkB=0),
        )


def _not_certified(row, certifying: set[str]) -> bool:
    return row.planner in certifying and not row.certified


def calibration_figure(
    rows: Sequence, out: str | Path, title: str | None = None, settings: dict | None = None
) -> Path:
    """:func:`calibration_plot`, written to ``out``."""
    return save(calibration_plot(rows, title, settings), out)


def calibration_plot(rows: Sequence, title: str | None = None, settings: dict | None = None):
    """Empirical risk against Δ on log–log axes, one colour per planner, one glyph per quantity.

    ``rows`` are :class:`deltalane.validation.sweep.SweepRow`, ``settings`` the sweep's (for a
    sweep through the simulator, ``mode = "sim"``, the measured series are the simulator's rates).
    Filled circles are the pointwise maximum (what the planner bounds by Δ), open squares the
    trajectory level, open diamonds the Cantelli bound the plan is certified by; bars are
    Clopper–Pearson intervals. A zero count is drawn as its upper confidence bound only: a bar with
    an arrow down (the value is below it), which is no violation even above y = Δ. Points above the
    y = Δ line with a count exceed Δ. A ringed point is a plan its certifying planner did not
    certify (in the simulator: the fallback, the ego keeps its lane); a plan without a trajectory
    (infeasible, model sweep) is × at the bottom. Several planners' series are dodged along x.
    """
    import deltalane

    sim = (settings or {}).get("mode") == "sim"
    labels = {k: SIM_LABELS.get(k, v["label"]) if sim else v["label"] for k, v in SERIES.items()}
    certifying = {k.name for k in deltalane.planner_kinds() if k.certifies}
    fig, ax = plt.subplots(figsize=(10, 6), layout="constrained")
    floor = _floor(rows)
    planners = list(dict.fromkeys(r.planner for r in rows))
    deltas = sorted({r.delta for r in rows})
    n_series = 2 * len(planners)
    shown = {"upper": False, "ring": False, "none": False}
    for k, name in enumerate(planners):
        colour = _colour(name, k)
        mine = sorted((r for r in rows if r.planner == name), key=lambda r: r.delta)
        done = [r for r in mine if r.validated]
        for s, key in enumerate(("pointwise", "trajectory")):
            dodge = 1.0 + 0.025 * (2 * k + s - (n_series - 1) / 2)
            xs = [r.delta * dodge for r in done]
            est = [_estimate(r, key) for r in done]
            _series(ax, xs, est, colour, SERIES[key], floor)
            shown["upper"] = shown["upper"] or any(e[0] == 0 for e in est)
            for x, r, e in zip(xs, done, est, strict=True):
                if _not_certified(r, certifying):
                    y = e[0] if e[0] > 0 else e[2]
                    ax.plot([x], [y], "o", ms=15, mfc="none", mec="k", mew=1.2)
                    shown["ring"] = True
        bounded = [r for r in mine if r.bound_max is not None]
        if bounded:
            st = SERIES["bound"]
            ax.plot(
                [r.delta for r in bounded],
                [max(r.bound_max, floor) for r in bounded],
                color=colour,
                marker=st["marker"],
                mfc="none",
                ls=st["ls"],
                lw=0.9,
                ms=5,
                alpha=0.7,
            )
        missing = [r.delta for r in mine if not r.validated]
        if missing:
            ax.plot(missing, [floor * 1.3] * len(missing), "x", color=colour, ms=8, mew=2)
            shown["none"] = True
    if deltas:
        lo, hi = deltas[0] / 1.6, deltas[-1] * 1.6
        ax.plot([lo, hi], [lo, hi], color="0.3", lw=1.2)
        ax.set_xlim(lo, hi)
    ax.set_xscale("log")
    ax.set_yscale("log")
    if deltas:  # a tick at each Δ swept, no crowded minor labels
        ax.set_xticks(deltas, labels=[f"{d:g}" for d in deltas])
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_ylim(floor, 1.3)
    ax.set_xlabel("risk bound Δ")
    ax.set_ylabel("empirical collision probability" if not sim else "empirical rate in the simulator")
    conf = next((r for r in rows if r.validated), None)
    what = "episodes" if sim else "samples"
    n_text = f", {conf.samples} {what}" if conf else ""
    ax.set_title(title or f"calibration{n_text}")
    ax.grid(True, which="major", alpha=0.3)
    handles: list = [Line2D([], [], color="0.3", lw=1.2)]
    names = ["y = Δ"]
    for k, name in enumerate(planners):
        handles.append(Line2D([], [], color=_colour(name, k), lw=6))
        names.append(name)
    for key, st in SERIES.items():
        handles.append(Line2D([], [], color="0.2", marker=st["marker"], ls=st["ls"], mfc=st["mfc"] or "0.2"))
        names.append(labels[key])
    if shown["upper"]:
        handles.append(Line2D([], [], color="0.2", ls="none", **UPPER_BOUND))
        names.append("no collision: upper confidence bound (value below it; not a violation)")
    if shown["ring"]:
        handles.append(Line2D([], [], marker="o", ms=12, mfc="none", mec="k", ls="none"))
        names.append("not certified: fallback, the ego keeps its lane" if sim else "plan not certified")
    if shown["none"]:
        handles.append(Line2D([], [], marker="x", color="0.2", ms=8, mew=2, ls="none"))
        names.append("no trajectory (infeasible)")
    ax.legend(handles, names, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, frameon=False)
    return fig


def risk_over_time_figure(result, out: str | Path, title: str | None = None) -> Path:
    """The risk along one validated trajectory, one panel per obstacle.

    ``result`` is a :class:`deltalane.ValidationReport`. Each panel
    shows the estimated pointwise risk ``Prob(x(t) ∈ obstacle)`` with its
    Clopper–Pearson band (each grid time on its own), the Cantelli bound on
    the same grid and the obstacle's Δ; the y axis is logarithmic down to
    0.3 / samples (where a zero count is drawn as the band only).
    """
    obstacles = result.per_obstacle
    n = max(len(obstacles), 1)
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.2 + 2.6 * n), sharex=True, squeeze=False)
    floor = 0.3 / max(result.samples, 1)
    t = result.grid_times
    for j, (ax, o) in enumerate(zip(axes[:, 0], obstacles, strict=False)):
        p = result.pointwise[j]
        ax.fill_between(
            t,
            np.maximum(result.pointwise_lo[j], floor),
            np.maximum(result.pointwise_hi[j], floor),
            color="tab:blue",
            alpha=0.25,
            lw=0,
            label=f"{result.trajectory_risk.confidence:.0%} interval",
        )
        ax.plot(t, np.where(p > 0, p, np.nan), color="tab:blue", lw=1.6, label="pointwise risk (Monte Carlo)")
        ax.plot(
            t,
            np.maximum(result.bound[j], floor),
            color="tab:orange",
            ls="--",
            lw=1.4,
            label="certified bound",
        )
        ax.axhline(o.delta, color="tab:red", ls=":", lw=1.4, label=f"Δ = {o.delta:g}")
        ax.set_yscale("log")
        ax.set_ylim(floor, 1.3)
        ax.set_ylabel("probability")
        ax.set_title(
            f"{o.name}: pointwise max {o.pointwise_max} at t = {o.pointwise_max_time:g}, "
            f"trajectory level {o.trajectory_risk.p:.5f}",
            fontsize=9,
        )
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7.5)
    axes[-1, 0].set_xlabel("t")
    plan = result.plan
    who = "trajectory (given)" if plan is None else f"{plan.planner} ({plan.status})"
    r = result.trajectory_risk
    fig.suptitle(
        title or f"{result.scenario}: {who}, {result.samples} samples; collision at some t: {r}",
        fontsize=10,
    )
    return save(fig, out)
