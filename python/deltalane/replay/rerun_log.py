"""Logging episodes to Rerun, on the ``sim_time`` timeline, with a blueprint that answers "what
happened, and was the risk bounded?": a top view (road edges and lane lines, the plan, the ego's
trail, every vehicle's footprint rotated by its heading, each obstacle's Δ_j-contour as a closed
line), the risk bound of each obstacle against its Δ_j on a log scale, the clearances and the
events. Each vehicle has
the colour its log gives it, in every view. Several episodes (one per planner, of the same sample)
go into one recording side by side, each under its own prefix, sharing the timeline.

Entity paths, below an episode's prefix (none for a single episode): ``world/road/edges``,
``world/road/lanes``, ``world/plan``, ``world/expected_paths/<obstacle>``, ``world/ego``,
``world/ego_trail``, ``world/vehicles/<name>``, ``world/contours/<obstacle>``,
``metrics/risk/<obstacle>`` (with ``metrics/risk/delta`` = Δ), ``metrics/risk_ratio/<obstacle>``
(``log10(bound / Δ_j)``, with ``metrics/risk_ratio/delta`` = 0 and ``metrics/risk_ratio/events``),
``metrics/clearance/<obstacle>`` (with ``metrics/clearance/events``), ``events``, ``episode`` (the
metadata).

Rerun 0.41's time series have no logarithmic axis, so the risk view plots ``log10(bound / Δ_j)``:
every obstacle against its own Δ_j on one axis, the guarantee being "below the 0 line", and bounds
decades below Δ_j visible (the bounds themselves, ``metrics/risk``, are in the recording for a
view of one's own). Each event has a marker, at its time, on that view's 0 line and on the
clearance view's 0 line (a collision red, a warning orange, anything else grey).
"""

from __future__ import annotations

import json
import math

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from deltalane.replay.episode import Episode, Footprint, Series

TIMELINE = "sim_time"
APPLICATION_ID = "deltalane_replay"

EGO_COLOR = [0, 120, 255]
FALLBACK_COLOR = [255, 127, 14]
PLAN_COLOR = [40, 200, 80]
ROAD_EDGE_COLOR = [90, 90, 90]
LANE_LINE_COLOR = [170, 170, 170]
DELTA_COLOR = [40, 40, 40]
RATIO_FLOOR = -12.0
"""[log10] Bounds more than 12 decades below Δ_j (and bounds of 0) are drawn at this floor."""
EVENT_COLORS = {"collision": [220, 30, 30], "warning": [255, 140, 0], "other": [120, 120, 120]}
AROUND_EVENT = 1.0
"""The timeline's selection starts this long [s] before the first event and ends as long after it."""
LEVEL = {"DEBUG": rr.TextLogLevel.DEBUG, "INFO": rr.TextLogLevel.INFO, "WARN": rr.TextLogLevel.WARN}
LEVEL |= {"ERROR": rr.TextLogLevel.ERROR, "FATAL": rr.TextLogLevel.CRITICAL}


def _color(ep: Episode, name: str) -> list[int]:
    if name == "ego":
        return list(ep.colors.get("ego", EGO_COLOR))
    return list(ep.colors.get(name, FALLBACK_COLOR))


def _bounds(ep: Episode) -> rrb.VisualBounds2D | None:
    """Frame what moves (the road may be drawn much longer), with every lane across."""
    xy = [np.array([[f.x, f.y] for _, f in ep.ego])] if ep.ego else []
    xy += [np.array([[f.x, f.y] for _, f in steps]) for steps in ep.vehicles.values() if steps]
    if not xy:
        return None
    pts = np.vstack(xy)
    lo, hi = pts.min(axis=0) - 8.0, pts.max(axis=0) + 8.0
    if ep.road:
        ys = np.concatenate([line[:, 1] for line in ep.road])
        lo[1], hi[1] = min(lo[1], ys.min() - 1.0), max(hi[1], ys.max() + 1.0)
    return rrb.VisualBounds2D(x_range=[lo[0], hi[0]], y_range=[lo[1], hi[1]])


def first_event_time(ep: Episode) -> float | None:
    """The time of the first event worth looking at: a collision, else a warning or an error."""
    for wanted in (lambda e: "collision" in e.text.lower(), lambda e: e.level in ("WARN", "ERROR", "FATAL")):
        times = [e.t for e in ep.events if wanted(e)]
        if times:
            return min(times)
    return None


def blueprint(
    episodes: Episode | list[Episode] | None = None, prefixes: list[str] | None = None
) -> rrb.Blueprint:
    """One top view per episode (stacked: a highway is long and narrow), then per episode its risk
    bounds against Δ_j (log10 of their ratio) and its clearances, and the events; the time panel
    selects the second around the first event (a collision, else a warning) of any episode and
    plays it in a loop."""
    if episodes is None:
        episodes = []
    if isinstance(episodes, Episode):
        episodes = [episodes]
    prefixes = prefixes or [""] * len(episodes)
    if not episodes:
        return rrb.Blueprint(rrb.Spatial2DView(origin="/world", name="top view"), collapse_panels=True)
    tops, plots = [], []
    for ep, prefix in zip(episodes, prefixes, strict=True):
        who = f"{prefix.strip('/')}: " if prefix else ""
        tops.append(
            rrb.Spatial2DView(origin=f"/{prefix}world", name=f"{who}top view", visual_bounds=_bounds(ep))
        )
        plots.append(
            rrb.TimeSeriesView(origin=f"/{prefix}metrics/risk_ratio", name=f"{who}log10(bound / Δ_j)")
        )
        plots.append(rrb.TimeSeriesView(origin=f"/{prefix}metrics/clearance", name=f"{who}clearance [m]"))
    events = [
        rrb.TextLogView(origin=f"/{p}events", name=f"{p.strip('/') + ': ' if p else ''}events")
        for p in prefixes
    ]
    times = [t for t in map(first_event_time, episodes) if t is not None]
    panel = None
    if times:
        t = min(times)
        selection = rr.encodings.AbsoluteTimeRange(
            int(max(t - AROUND_EVENT, 0.0) * 1e9), int((t + AROUND_EVENT) * 1e9)
        )
        panel = rrb.TimePanel(
            timeline=TIMELINE, time_selection=selection, loop_mode="selection", play_state="paused"
        )
    bottom = rrb.Horizontal(*plots, rrb.Vertical(*events), column_shares=[2] * len(plots) + [3])
    return rrb.Blueprint(
        rrb.Vertical(*tops, bottom, row_shares=[2] * len(tops) + [3]),
        rrb.BlueprintPanel(state="collapsed"),
        rrb.SelectionPanel(state="collapsed"),
        panel or rrb.TimePanel(state="collapsed", timeline=TIMELINE),
    )


def outline(f: Footprint) -> np.ndarray:
    """The footprint's closed outline (its four corners, the first repeated)."""
    c, s = math.cos(f.heading), math.sin(f.heading)
    hl, hw = f.length / 2, f.width / 2
    corners = [(hl, hw), (-hl, hw), (-hl, -hw), (hl, -hw), (hl, hw)]
    return np.array([[f.x + a * c - b * s, f.y + a * s + b * c] for a, b in corners])


def _closed(xy: np.ndarray) -> np.ndarray:
    return np.vstack([xy, xy[:1]]) if len(xy) > 2 else xy


def _series(rec: rr.RecordingStream, path: str, s: Series) -> None:
    if s.t:
        rec.send_columns(
            path,
            indexes=[rr.TimeColumn(TIMELINE, duration=np.asarray(s.t))],
            columns=rr.Scalars.columns(scalars=np.asarray(s.value, dtype=float)),
        )


def obstacle_delta(ep: Episode, name: str) -> float:
    """The Δ_j of obstacle ``name`` in ``ep``'s log (the episode's Δ when its log has no own Δ_j)."""
    own = ep.meta.get("obstacle_delta", {})
    if name in own:
        return float(own[name])
    finite = [v for v in ep.delta.value if math.isfinite(v)]
    return float(finite[0]) if finite else float(ep.meta.get("delta", 0.05))


def risk_ratio(bound: np.ndarray, delta: float) -> np.ndarray:
    """``log10(bound / Δ_j)``, at least :data:`RATIO_FLOOR` (a bound of 0 included)."""
    with np.errstate(divide="ignore"):
        return np.maximum(np.log10(np.asarray(bound, dtype=float) / delta), RATIO_FLOOR)


def event_kind(text: str, level: str) -> str:
    """``collision``, ``warning`` or ``other``: the colour of the event's marker."""
    if "collision" in text.lower():
        return "collision"
    return "warning" if level in ("WARN", "ERROR", "FATAL") else "other"


def _markers(rec: rr.RecordingStream, path: str, ep: Episode) -> None:
    """A marker at 0 on ``path`` at each event's time, coloured by its kind."""
    if not ep.events:
        return
    for kind, color in EVENT_COLORS.items():
        times = [e.t for e in ep.events if event_kind(e.text, e.level) == kind]
        if not times:
            continue
        rec.log(
            f"{path}/{kind}",
            rr.SeriesPoints(
                names=[f"event: {kind}"], colors=[color], markers=["diamond"], marker_sizes=[6.0]
            ),
            static=True,
        )
        _series(rec, f"{path}/{kind}", Series(times, [0.0] * len(times)))


def _road(rec: rr.RecordingStream, ep: Episode, prefix: str) -> None:
    if not ep.road:
        return
    ys = [line[0, 1] for line in ep.road]
    edges = [line for line, y in zip(ep.road, ys, strict=True) if y in (min(ys), max(ys))]
    lanes = [line for line, y in zip(ep.road, ys, strict=True) if y not in (min(ys), max(ys))]
    rec.log(
        f"{prefix}world/road/edges",
        rr.LineStrips2D(edges, colors=[ROAD_EDGE_COLOR], radii=[0.15]),
        static=True,
    )
    if lanes:
        rec.log(
            f"{prefix}world/road/lanes",
            rr.LineStrips2D(lanes, colors=[LANE_LINE_COLOR], radii=[0.06]),
            static=True,
        )


def log_episode(rec: rr.RecordingStream, ep: Episode, prefix: str = "") -> None:
    """Logs everything of ``ep`` to ``rec``, below ``prefix`` (``""``, or e.g. ``"sos/"``)."""
    doc = f"```json\n{json.dumps(ep.meta, indent=1)}\n```"
    rec.log(f"{prefix}episode", rr.TextDocument(doc, media_type=rr.MediaType.MARKDOWN), static=True)
    _road(rec, ep, prefix)
    for name, xy in ep.expected_paths.items():
        rec.log(
            f"{prefix}world/expected_paths/{name}",
            rr.LineStrips2D([xy], colors=[_color(ep, name) + [140]], radii=[0.08]),
            static=True,
        )
    for plan in ep.plans:
        strip = rr.LineStrips2D([plan.xy], colors=[PLAN_COLOR], radii=[0.2], draw_order=20.0)
        if len(ep.plans) == 1:
            rec.log(f"{prefix}world/plan", strip, static=True)
        else:
            rec.set_time(TIMELINE, duration=plan.t)
            rec.log(f"{prefix}world/plan", strip)
    ego = _color(ep, "ego")
    trail = np.array([[f.x, f.y] for _, f in ep.ego])
    for k, (t, f) in enumerate(ep.ego):
        rec.set_time(TIMELINE, duration=t)
        rec.log(
            f"{prefix}world/ego",
            rr.LineStrips2D([outline(f)], colors=[ego], radii=[0.12], labels=["ego"], draw_order=40.0),
        )
        if k:
            rec.log(
                f"{prefix}world/ego_trail",
                rr.LineStrips2D([trail[: k + 1]], colors=[ego + [200]], radii=[0.1], draw_order=30.0),
            )
    for name, steps in ep.vehicles.items():
        color = _color(ep, name)
        for t, f in steps:
            rec.set_time(TIMELINE, duration=t)
            rec.log(
                f"{prefix}world/vehicles/{name}",
                rr.LineStrips2D([outline(f)], colors=[color], radii=[0.12], labels=[name], draw_order=40.0),
            )
    for name, steps in ep.contours.items():
        color = _color(ep, name) + [190]
        for t, xy in steps:
            rec.set_time(TIMELINE, duration=t)
            rec.log(
                f"{prefix}world/contours/{name}",
                rr.LineStrips2D([_closed(xy)], colors=[color], radii=[0.08], draw_order=10.0),
            )
    for name, s in ep.risk_bound.items():
        rec.log(
            f"{prefix}metrics/risk/{name}",
            rr.SeriesLines(names=[name], colors=[_color(ep, name)], widths=[2.0]),
            static=True,
        )
        _series(rec, f"{prefix}metrics/risk/{name}", s)
    for name, s in ep.risk_bound.items():
        path = f"{prefix}metrics/risk_ratio/{name}"
        rec.log(path, rr.SeriesLines(names=[name], colors=[_color(ep, name)], widths=[2.0]), static=True)
        _series(rec, path, Series(s.t, list(risk_ratio(np.asarray(s.value), obstacle_delta(ep, name)))))
    if ep.delta.t:
        rec.log(
            f"{prefix}metrics/risk_ratio/delta",
            rr.SeriesLines(names=["Δ_j"], colors=[DELTA_COLOR], widths=[2.5]),
            static=True,
        )
        _series(rec, f"{prefix}metrics/risk_ratio/delta", Series(ep.delta.t, [0.0] * len(ep.delta.t)))
    _markers(rec, f"{prefix}metrics/risk_ratio/events", ep)
    _markers(rec, f"{prefix}metrics/clearance/events", ep)
    if ep.delta.t:
        rec.log(
            f"{prefix}metrics/risk/delta",
            rr.SeriesLines(names=["Δ"], colors=[DELTA_COLOR], widths=[2.5]),
            static=True,
        )
        _series(rec, f"{prefix}metrics/risk/delta", ep.delta)
    for name, s in ep.clearance.items():
        rec.log(
            f"{prefix}metrics/clearance/{name}",
            rr.SeriesLines(names=[name], colors=[_color(ep, name)], widths=[2.0]),
            static=True,
        )
        _series(rec, f"{prefix}metrics/clearance/{name}", s)
    for e in ep.events:
        rec.set_time(TIMELINE, duration=e.t)
        rec.log(f"{prefix}events", rr.TextLog(e.text, level=LEVEL.get(e.level, rr.TextLogLevel.INFO)))
    rec.flush()


def recording(ep: Episode, name: str | None = None) -> rr.RecordingStream:
    """A new recording for ``ep`` with the id ``name`` (default: the log file's name)."""
    return rr.RecordingStream(APPLICATION_ID, recording_id=name or ep.path.stem)
