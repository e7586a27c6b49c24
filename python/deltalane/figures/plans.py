"""Plans drawn over the Δ-risk contours (seed Figures 4, 5 and 6)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from deltalane.figures.contours import contour_map, level_colours
from deltalane.figures.style import plt, save

PLANNER_STYLE = {
    "sos": dict(color="tab:red", ls="-", marker="o"),
    "mean": dict(color="tab:green", ls="--", marker="x"),
    "grid": dict(color="tab:blue", ls=":", marker="+"),
    "rrt-sos": dict(color="tab:purple", ls="-.", marker="s"),
}


def plan_figure(scenario, plans, out: str | Path) -> Path:
    """The trajectories of ``plans`` over the scenario's contour map.

    Moving obstacles are drawn at t0, the middle and tf; each plan's position
    at those times is marked so the reader can match it with the contour.
    A scenario with a road gets :func:`deltalane.figures.highway.highway_figure`
    (lanes, one panel per time, the plans' timing).
    """
    if scenario.road() is not None:
        from deltalane.figures.highway import highway_figure

        return highway_figure(scenario, plans, out)
    fig, ax = plt.subplots(figsize=(8, 6))
    moving = any(not o["static"] for o in scenario.obstacles())
    times = [scenario.t0, 0.5 * (scenario.t0 + scenario.tf), scenario.tf]
    contour_map(
        scenario, out, deltas=[plans[0].delta] if plans else None, times=times if moving else None, ax=ax
    )
    for p in plans:
        w = np.array(p.waypoints)
        style = PLANNER_STYLE.get(p.planner, dict(color="k", ls="-", marker="."))
        ax.plot(
            w[:, 0],
            w[:, 1],
            label=f"{p.planner}: {p.status}, length {p.length:.3f}",
            lw=2,
            ms=5,
            **style,
        )
        if moving:
            # Ringed in the colour of the contour of the same time.
            for t, c in zip(times, level_colours(len(times)), strict=True):
                x = p.position(t)
                ax.plot(*x, "o", mfc="none", mec=c, mew=2, ms=10)
    handles, labels = ax.get_legend_handles_labels()
    old = ax.get_legend()
    if old is not None:  # the contour map's entries (levels, start, goal) first
        handles, labels = list(old.legend_handles) + handles, [t.get_text() for t in old.get_texts()] + labels
    if moving and plans:
        for t, c in zip(times, level_colours(len(times)), strict=True):
            handles.append(plt.Line2D([], [], marker="o", mfc="none", mec=c, mew=2, ms=9, ls="none"))
            labels.append(f"plan position at t = {t:g}")
    ax.legend(handles, labels, loc="best", fontsize=8)
    ax.set_title(f"{scenario.name}: plans at Δ = {plans[0].delta:g}" if plans else scenario.name)
    return save(fig, out)
