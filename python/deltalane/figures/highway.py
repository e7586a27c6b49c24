"""Plans on a highway: the road as a road, one top-view panel per time, and the plans' timing.

A scenario with a ``[road]`` is long and narrow (hundreds of metres by a few lanes), so its top views
are drawn with a stated vertical exaggeration: lanes look like lanes and the contours keep their
shape across the road. Every panel is in metres. Below the top views, ``x1``–``t`` and ``x2``–``t``
panels show when each plan moves, which is what tells apart plans that follow the same line.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.lines import Line2D

from deltalane.figures.style import plt, save

__all__ = ["VERTICAL_EXAGGERATION", "draw_road", "highway_figure", "highway_plot"]

VERTICAL_EXAGGERATION = 4.0
"""How much more a metre across the road is drawn than a metre along it in the top views."""
CONTOUR_RAYS = 181
"""Boundary points per drawn contour (exact points on rays from the expected centre)."""
WIDTH = 11.0
"""Width of the figure [in]."""

OBSTACLE_COLOURS = ("tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")


def draw_road(ax, road, x_range: tuple[float, float]) -> None:
    """Road edges (solid) and the lines between lanes (dashed) over ``x_range`` [m]."""
    w = road.lane_width
    for k in range(road.lanes + 1):
        y = w * (k - 0.5)
        edge = k in (0, road.lanes)
        ax.plot(
            x_range,
            [y, y],
            color="0.25" if edge else "0.55",
            lw=1.6 if edge else 1.0,
            ls="-" if edge else (0, (6, 6)),
            zorder=1,
        )
    ax.axhspan(-0.5 * w, w * (road.lanes - 0.5), color="0.93", zorder=0)


def _times(scenario, n: int) -> list[float]:
    return list(np.linspace(scenario.t0, scenario.tf, n))


def _x_range(scenario, plans, times) -> tuple[float, float]:
    xs = [scenario.start[0], scenario.goal[0]]
    for p in plans:
        xs += [float(w[0]) for w in p.waypoints]
    for j in range(len(scenario.obstacles())):
        xs += [c[0] for c in scenario.expected_centre(j, list(times))]
    lo, hi = min(xs), max(xs)
    pad = 0.06 * (hi - lo) + 8.0
    return lo - pad, hi + pad


def _planner_style(name: str, k: int) -> dict:
    from deltalane.figures.plans import PLANNER_STYLE

    return PLANNER_STYLE.get(name, dict(color=f"C{(k + 4) % 10}", ls="-", marker="."))


def _ego_box(ax, centre, heading: float, length: float, width: float, colour) -> None:
    c, s = np.cos(heading), np.sin(heading)
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1], [1, 1]]) * [length / 2, width / 2]
    xy = corners @ np.array([[c, s], [-s, c]]) + np.asarray(centre)
    ax.fill(xy[:, 0], xy[:, 1], facecolor=colour, edgecolor="k", lw=0.6, alpha=0.85, zorder=5)


def highway_figure(scenario, plans, out: str | Path, panels: int = 3) -> Path:
    """:func:`highway_plot`, written to ``out``."""
    return save(highway_plot(scenario, plans, panels), out)


def highway_plot(scenario, plans, panels: int = 3):
    """The figure of the plans of a scenario with a road: ``panels`` top views at times from t0 to
    tf, each with the road, every obstacle's inner Δ-contour at that time (at the plans' Δ) and its
    expected path, the plans and the ego's footprint on each plan at that time; then ``x1``–``t``
    and ``x2``–``t`` panels of the plans (lanes marked on the second)."""
    road = scenario.road()
    if road is None:
        raise ValueError(f"{scenario.name}: highway figures need a scenario with a [road]")
    times = _times(scenario, panels)
    path_times = np.linspace(scenario.t0, scenario.tf, 60)
    x_lo, x_hi = _x_range(scenario, plans, path_times)
    y_lo, y_hi = -0.5 * road.lane_width - 1.0, road.lane_width * (road.lanes - 0.5) + 1.0
    delta = plans[0].delta if plans else scenario.delta
    ego = scenario.ego()
    obstacles = scenario.obstacles()

    # The top views' height follows from their width, the extents and the exaggeration.
    view = 0.9 * WIDTH * (y_hi - y_lo) * VERTICAL_EXAGGERATION / (x_hi - x_lo)
    fig = plt.figure(figsize=(WIDTH, panels * view + 2 * 2.1 + 1.2), layout="constrained")
    grid = fig.add_gridspec(panels + 2, 1, height_ratios=[view] * panels + [2.1, 2.1])
    top = [fig.add_subplot(grid[0, 0])]
    top += [fig.add_subplot(grid[i, 0], sharex=top[0], sharey=top[0]) for i in range(1, panels)]
    ax_x1 = fig.add_subplot(grid[panels, 0])
    ax_x2 = fig.add_subplot(grid[panels + 1, 0], sharex=ax_x1)

    handles: dict[str, object] = {}
    for ax, t in zip(top, times, strict=True):
        draw_road(ax, road, (x_lo, x_hi))
        for j, o in enumerate(obstacles):
            colour = OBSTACLE_COLOURS[j % len(OBSTACLE_COLOURS)]
            path = np.array(scenario.expected_centre(j, list(path_times)))
            ax.plot(path[:, 0], path[:, 1], color=colour, lw=0.8, ls=":", zorder=2)
            pts = np.asarray(scenario.contour_points(j, float(t), delta=delta, rays=CONTOUR_RAYS))
            pts = pts[~np.isnan(pts).any(axis=1)]
            if len(pts) > 2:
                ring = np.vstack([pts, pts[:1]])
                ax.fill(ring[:, 0], ring[:, 1], color=colour, alpha=0.18, lw=0, zorder=2)
                (line,) = ax.plot(ring[:, 0], ring[:, 1], color=colour, lw=1.4, zorder=3)
                handles.setdefault(f"{o['name']}: inner Δ-contour, Δ = {delta:g}", line)
            (centre,) = ax.plot(*scenario.expected_centre(j, [float(t)])[0], "+", color=colour, ms=8)
            handles.setdefault("expected obstacle centre (dotted: its path)", centre)
        for k, p in enumerate(plans):
            st = _planner_style(p.planner, k)
            w = np.asarray(p.waypoints)
            (line,) = ax.plot(w[:, 0], w[:, 1], color=st["color"], ls=st["ls"], lw=1.3, zorder=4)
            handles.setdefault(f"{p.planner} ({p.status})", line)
            if ego["length"] > 0:
                v = p.velocity(float(t))
                _ego_box(
                    ax,
                    p.position(float(t)),
                    float(np.arctan2(v[1], v[0])),
                    ego["length"],
                    ego["width"],
                    st["color"],
                )
        (start,) = ax.plot(*scenario.start, "s", color="k", ms=5, zorder=6)
        handles.setdefault("start", start)
        ax.text(
            0.005,
            0.93,
            f"t = {t:.2f} s",
            transform=ax.transAxes,
            va="top",
            fontsize=9,
            bbox=dict(fc="white", ec="none", alpha=0.8),
        )
        ax.set_aspect(VERTICAL_EXAGGERATION)
        ax.set_ylabel("x2 [m]")
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(y_lo, y_hi)
    for ax in top[:-1]:
        ax.tick_params(labelbottom=False)
    top[-1].set_xlabel("x1 [m]")
    handles["ego footprint at the panel's time"] = Line2D([], [], marker="s", color="0.5", ls="none", ms=8)
    title = (
        f"{scenario.name}: plans at Δ = {delta:g} "
        f"(top views: vertical exaggeration ×{VERTICAL_EXAGGERATION:g}, metres on both axes)"
    )
    fig.legend(
        list(handles.values()),
        list(handles),
        loc="outside upper center",
        ncol=3,
        fontsize=7.5,
        frameon=False,
        title=title,
        title_fontsize=10,
    )

    ts = np.linspace(scenario.t0, scenario.tf, 200)
    for k, p in enumerate(plans):
        st = _planner_style(p.planner, k)
        xy = np.array([p.position(float(t)) for t in ts])
        knots = np.asarray(p.times)
        w = np.asarray(p.waypoints)
        for ax, col in ((ax_x1, 0), (ax_x2, 1)):
            ax.plot(ts, xy[:, col], color=st["color"], ls=st["ls"], lw=1.5, label=p.planner)
            ax.plot(knots, w[:, col], st["marker"], color=st["color"], ms=4)
    for t in times:
        for ax in (ax_x1, ax_x2):
            ax.axvline(t, color="0.8", lw=0.8, zorder=0)
    for k in range(road.lanes + 1):
        ax_x2.axhline(road.lane_width * (k - 0.5), color="0.55", lw=0.8, ls=(0, (6, 6)))
    for k in range(road.lanes):
        ax_x2.text(scenario.tf, road.lane_centre(k), f" lane {k}", va="center", fontsize=8)
    ax_x1.set_ylabel("x1 [m]")
    ax_x2.set_ylabel("x2 [m]")
    ax_x2.set_xlabel("t [s]")
    ax_x1.tick_params(labelbottom=False)
    ax_x2.set_ylim(y_lo, y_hi)
    if plans:
        ax_x1.legend(loc="upper left", fontsize=8)
    for ax in (ax_x1, ax_x2):
        ax.grid(True, alpha=0.3)
    return fig
