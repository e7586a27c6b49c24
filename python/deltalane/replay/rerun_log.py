"""Logging an episode to Rerun: a top view of the road, vehicles, plan and contours over
``sim_time``, the risk bounds against Δ and the clearances, and the events.

Entity paths: ``world/road``, ``world/plan``, ``world/expected_paths/<obstacle>``, ``world/ego``,
``world/vehicles/<name>``, ``world/contours/<obstacle>``, ``metrics/risk/<obstacle>`` (with
``metrics/risk/delta`` = Δ), ``metrics/clearance/<obstacle>``, ``events``, ``episode`` (the metadata).
"""

from __future__ import annotations

import json

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from deltalane.replay.episode import Episode, Footprint, Series

TIMELINE = "sim_time"
APPLICATION_ID = "deltalane_replay"

EGO_COLOR = [0, 160, 255]
VEHICLE_COLOR = [255, 120, 0]
PLAN_COLOR = [40, 200, 80]
PATH_COLOR = [150, 150, 150]
CONTOUR_COLOR = [230, 40, 40, 170]
ROAD_COLOR = [200, 200, 200]
DELTA_COLOR = [120, 120, 120]
LEVEL = {"DEBUG": rr.TextLogLevel.DEBUG, "INFO": rr.TextLogLevel.INFO, "WARN": rr.TextLogLevel.WARN}
LEVEL |= {"ERROR": rr.TextLogLevel.ERROR, "FATAL": rr.TextLogLevel.CRITICAL}


def blueprint(ep: Episode | None = None) -> rrb.Blueprint:
    """Top view above; the risk bounds (with Δ), the clearances and the event log below it."""
    bounds = None
    if ep is not None:
        # Frame what moves (the road may be drawn much longer), with every lane across.
        xy = [np.array([[f.x, f.y] for _, f in ep.ego])] if ep.ego else []
        xy += [np.array([[f.x, f.y] for _, f in steps]) for steps in ep.vehicles.values() if steps]
        if xy:
            pts = np.vstack(xy)
            lo, hi = pts.min(axis=0) - 5.0, pts.max(axis=0) + 5.0
            if ep.road:
                ys = np.concatenate([line[:, 1] for line in ep.road])
                lo[1], hi[1] = min(lo[1], ys.min() - 1.0), max(hi[1], ys.max() + 1.0)
            bounds = rrb.VisualBounds2D(x_range=[lo[0], hi[0]], y_range=[lo[1], hi[1]])
    # A highway is long and narrow: the top view gets the full width, the plots share the row below.
    return rrb.Blueprint(
        rrb.Vertical(
            rrb.Spatial2DView(origin="/world", name="top view", visual_bounds=bounds),
            rrb.Horizontal(
                rrb.TimeSeriesView(origin="/metrics/risk", name="risk bound vs Δ"),
                rrb.TimeSeriesView(origin="/metrics/clearance", name="clearance [m]"),
                rrb.TextLogView(origin="/events", name="events"),
                column_shares=[2, 2, 3],
            ),
            row_shares=[2, 3],
        ),
        collapse_panels=True,
    )


def _box(f: Footprint, color: list[int], label: str) -> rr.Boxes2D:
    # Boxes2D are axis-aligned: the heading (≤ a few degrees in a lane change) is not drawn.
    return rr.Boxes2D(centers=[[f.x, f.y]], sizes=[[f.length, f.width]], colors=[color], labels=[label])


def _series(rec: rr.RecordingStream, path: str, s: Series) -> None:
    if s.t:
        rec.send_columns(
            path,
            indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(s.t))],
            columns=rr.Scalars.columns(scalars=np.asarray(s.value, dtype=float)),
        )


def log_episode(rec: rr.RecordingStream, ep: Episode) -> None:
    """Logs everything of ``ep`` to ``rec``."""
    doc = f"```json\n{json.dumps(ep.meta, indent=1)}\n```"
    rec.log("episode", rr.TextDocument(doc, media_type=rr.MediaType.MARKDOWN), static=True)
    if ep.road:
        rec.log("world/road", rr.LineStrips2D(ep.road, colors=[ROAD_COLOR], radii=[0.05]), static=True)
    for name, xy in ep.expected_paths.items():
        rec.log(
            f"world/expected_paths/{name}",
            rr.LineStrips2D([xy], colors=[PATH_COLOR], radii=[0.08]),
            static=True,
        )
    for plan in ep.plans:
        strip = rr.LineStrips2D([plan.xy], colors=[PLAN_COLOR], radii=[0.15])
        if len(ep.plans) == 1:
            rec.log("world/plan", strip, static=True)
        else:
            rec.set_time(TIMELINE, duration=plan.t)
            rec.log("world/plan", strip)
    for t, f in ep.ego:
        rec.set_time(TIMELINE, duration=t)
        rec.log("world/ego", _box(f, EGO_COLOR, "ego"))
    for name, steps in ep.vehicles.items():
        for t, f in steps:
            rec.set_time(TIMELINE, duration=t)
            rec.log(f"world/vehicles/{name}", _box(f, VEHICLE_COLOR, name))
    for name, steps in ep.contours.items():
        for t, xy in steps:
            rec.set_time(TIMELINE, duration=t)
            rec.log(f"world/contours/{name}", rr.Points2D(xy, colors=[CONTOUR_COLOR], radii=[0.1]))
    for name, s in ep.risk_bound.items():
        rec.log(f"metrics/risk/{name}", rr.SeriesLines(names=[name]), static=True)
        _series(rec, f"metrics/risk/{name}", s)
    if ep.delta.t:
        rec.log(
            "metrics/risk/delta", rr.SeriesLines(names=["Δ"], colors=[DELTA_COLOR], widths=[2.0]), static=True
        )
        _series(rec, "metrics/risk/delta", ep.delta)
    for name, s in ep.clearance.items():
        rec.log(f"metrics/clearance/{name}", rr.SeriesLines(names=[name]), static=True)
        _series(rec, f"metrics/clearance/{name}", s)
    for e in ep.events:
        rec.set_time(TIMELINE, duration=e.t)
        rec.log("events", rr.TextLog(e.text, level=LEVEL.get(e.level, rr.TextLogLevel.INFO)))
    rec.flush()


def recording(ep: Episode, name: str | None = None) -> rr.RecordingStream:
    """A new recording for ``ep`` with the id ``name`` (default: the log file's name)."""
    return rr.RecordingStream(APPLICATION_ID, recording_id=name or ep.path.stem)
