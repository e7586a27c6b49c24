"""Δ-risk contour maps (seed Figures 2 and 3)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from deltalane.commands._args import check_integer
from deltalane.figures.style import plot_extent, plt, save

DEFAULT_DELTAS = (0.01, 0.03, 0.1, 0.5)
MAX_RESOLUTION = 2000
"""Most grid points per axis of a contour map (4·10⁶ points, tens of MB per array)."""


def obstacle_points(scenario, times) -> list[tuple[float, float]]:
    """Expected obstacle centres at the given times (for the plotting window)."""
    pts: list[tuple[float, float]] = []
    for j, _ in enumerate(scenario.obstacles()):
        pts.extend(scenario.expected_centre(j, list(times)))
    return pts


def level_colours(n: int):
    """The colours of ``n`` contour levels (Δs, or times), shared by the markers that refer to them."""
    return plt.cm.viridis(np.linspace(0.0, 0.9, max(n, 1)))


def contour_map(
    scenario,
    out: str | Path,
    deltas: list[float] | None = None,
    times: list[float] | None = None,
    resolution: int = 400,
    ax=None,
) -> Path | None:
    """Draws the inner approximations of the Δ-risk contours (eq. (8), (10)).

    Static obstacles get one curve per Δ; moving obstacles get one curve per
    time (at the first Δ) and their expected path, dashed. The filled
    background is the Cantelli bound at the first time, on a log colour scale.
    """
    check_integer("resolution", resolution, 2, MAX_RESOLUTION)
    obstacles = scenario.obstacles()
    moving = any(not o["static"] for o in obstacles)
    if times is None:
        times = [scenario.t0, 0.5 * (scenario.t0 + scenario.tf), scenario.tf] if moving else [scenario.t0]
    if deltas is None:
        deltas = [scenario.delta] if moving else list(DEFAULT_DELTAS)
    path_times = np.linspace(scenario.t0, scenario.tf, 60)
    pts = obstacle_points(scenario, path_times) + [tuple(scenario.start), tuple(scenario.goal)]
    (x_lo, x_hi), (y_lo, y_hi) = plot_extent(scenario, pts, margin=0.25)
    road = scenario.road()
    if road is not None:  # show the road, not the whole margin around it
        y_lo, y_hi = -0.5 * road.lane_width - 1.0, road.lane_width * (road.lanes - 0.5) + 1.0
    gx, gy = np.meshgrid(np.linspace(x_lo, x_hi, resolution), np.linspace(y_lo, y_hi, resolution))
    fx, fy = gx.ravel().copy(), gy.ravel().copy()

    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(11, 4.5) if road is not None else (7, 6), layout="constrained")
    risk = np.zeros_like(fx)
    for j in range(len(obstacles)):
        risk = np.maximum(risk, scenario.risk_bound(j, fx, fy, float(times[0])))
    im = ax.pcolormesh(
        gx, gy, np.clip(risk, 1e-4, 1).reshape(gx.shape), cmap="Greys", shading="auto", norm="log", alpha=0.6
    )
    if own:
        fig.colorbar(
            im,
            ax=ax,
            orientation="horizontal",
            location="bottom",
            pad=0.12,
            fraction=0.05,
            label=f"shading: largest Cantelli risk bound at t = {times[0]:g}",
        )
    colours = level_colours(max(len(deltas), len(times)))
    handles, labels = [], []
    for j, o in enumerate(obstacles):
        if o["static"]:
            bound = scenario.risk_bound(j, fx, fy, float(times[0])).reshape(gx.shape)
            for k, d in enumerate(deltas):
                # The contour is where the bound crosses Δ (``in_contour`` is ``bound ≤ Δ``),
                # interpolated between grid points: smooth where a mask would be jagged.
                cs = ax.contour(gx, gy, bound, levels=[d], colors=[colours[k]], linewidths=1.6)
                if j == 0:
                    handles.append(cs.legend_elements()[0][0])
                    labels.append(f"Δ = {d:g}")
        else:
            d = deltas[0]
            for k, t in enumerate(times):
                bound = scenario.risk_bound(j, fx, fy, float(t)).reshape(gx.shape)
                cs = ax.contour(gx, gy, bound, levels=[d], colors=[colours[k]], linewidths=1.6)
                if j == 0:
                    handles.append(cs.legend_elements()[0][0])
                    labels.append(f"Δ = {d:g}, t = {t:g}")
            path = np.array(scenario.expected_centre(j, list(path_times)))
            (line,) = ax.plot(path[:, 0], path[:, 1], "k--", lw=1.0)
            if j == 0:
                handles.append(line)
                labels.append("expected obstacle path")
    (start,) = ax.plot(*scenario.start, "s", color="tab:blue", ms=7)
    (goal,) = ax.plot(*scenario.goal, "*", color="tab:red", ms=11)
    handles += [start, goal]
    labels += ["start", "goal"]
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(y_lo, y_hi)
    title = f"{scenario.name}: inner Δ-risk contours\n(outside the curves: risk ≤ Δ)"
    if road is None:
        ax.set_aspect("equal")
        ax.set_xlabel("x1")
        ax.set_ylabel("x2")
    else:  # a road is long and narrow: lanes as lanes, with a stated vertical exaggeration
        from deltalane.figures.highway import VERTICAL_EXAGGERATION, draw_road

        draw_road(ax, road, (x_lo, x_hi))
        ax.set_aspect(VERTICAL_EXAGGERATION)
        ax.set_xlabel("x1 [m]")
        ax.set_ylabel("x2 [m]")
        title = title[:-1] + f", vertical exaggeration ×{VERTICAL_EXAGGERATION:g})"
    ax.set_title(title, fontsize=10)
    ax.legend(handles, labels, loc="best", fontsize=8)
    if own:
        return save(fig, out)
    return None
