"""An episode log read back into arrays (see ``src/mcap_log/`` for what is written where)."""

from __future__ import annotations

import json
import math
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mcap.reader import NonSeekingReader

from deltalane.replay import wire

META, ROAD, PLAN, EGO, EVENTS, DELTA = (
    "/episode/meta",
    "/world/road",
    "/world/plan",
    "/world/ego",
    "/events",
    "/metrics/delta",
)
VEHICLES, EXPECTED_PATHS, CONTOURS = "/world/vehicles/", "/world/expected_paths/", "/world/contours/"
RISK_BOUND, CLEARANCE = "/metrics/risk_bound/", "/metrics/clearance/"


@dataclass(frozen=True)
class Footprint:
    """A rectangle: centre, heading [rad], length along it and width across it [m]."""

    x: float
    y: float
    heading: float
    length: float
    width: float

    @classmethod
    def from_outline(cls, xy: np.ndarray) -> Footprint:
        """The footprint of an outline as the writer samples it: the first point is the
        front-left corner and the second lies behind it on the left edge."""
        if len(xy) < 2:
            raise wire.DecodeError("an outline needs at least two points")
        d = xy[0] - xy[1]
        heading = math.atan2(d[1], d[0]) if np.any(d) else 0.0
        u = np.array([math.cos(heading), math.sin(heading)])
        v = np.array([-u[1], u[0]])
        a, b = (xy - xy[0]) @ u, (xy - xy[0]) @ v
        centre = xy[0] + u * (a.max() + a.min()) / 2 + v * (b.max() + b.min()) / 2
        return cls(float(centre[0]), float(centre[1]), heading, float(np.ptp(a)), float(np.ptp(b)))


@dataclass
class Event:
    t: float
    level: str
    text: str


@dataclass
class Series:
    """A scalar series: times [s] and values."""

    t: list[float] = field(default_factory=list)
    value: list[float] = field(default_factory=list)


@dataclass
class Plan:
    t: float
    xy: np.ndarray
    times: np.ndarray | None
    knots: np.ndarray | None

    @property
    def waypoints(self) -> np.ndarray:
        """The plan's waypoints (the samples marked ``knot``)."""
        return self.xy if self.knots is None else self.xy[self.knots > 0.5]


@dataclass
class Episode:
    """Everything read from one episode log; ``complete`` is False for a file cut short,
    whose complete chunks were recovered (``error`` says where reading stopped)."""

    path: Path
    meta: dict = field(default_factory=dict)
    road: list[np.ndarray] = field(default_factory=list)
    plans: list[Plan] = field(default_factory=list)
    expected_paths: dict[str, np.ndarray] = field(default_factory=dict)
    ego: list[tuple[float, Footprint]] = field(default_factory=list)
    vehicles: dict[str, list[tuple[float, Footprint]]] = field(default_factory=lambda: defaultdict(list))
    contours: dict[str, list[tuple[float, np.ndarray]]] = field(default_factory=lambda: defaultdict(list))
    risk_bound: dict[str, Series] = field(default_factory=lambda: defaultdict(Series))
    clearance: dict[str, Series] = field(default_factory=lambda: defaultdict(Series))
    delta: Series = field(default_factory=Series)
    events: list[Event] = field(default_factory=list)
    counts: Counter = field(default_factory=Counter)
    complete: bool = True
    error: str | None = None
    undecoded: int = 0
    decode_error: str | None = None

    @property
    def has_collision(self) -> bool:
        """Whether an event mentions a collision."""
        return has_collision(self.events)

    @property
    def duration(self) -> float:
        return max((t for t, _ in self.ego), default=0.0)


def _road_lines(xy: np.ndarray) -> list[np.ndarray]:
    """Lane boundaries: the road's points grouped by their ``y``, each sorted along ``x``."""
    lines = []
    for y in np.unique(xy[:, 1]):
        pts = xy[xy[:, 1] == y]
        lines.append(pts[np.argsort(pts[:, 0])])
    return lines


def _add(ep: Episode, topic: str, t: float, data: bytes) -> None:
    if topic == META:
        ep.meta = json.loads(data)
    elif topic == EVENTS:
        m = wire.log_message(data)
        ep.events.append(Event(t, m.level, m.text))
    elif topic.startswith("/metrics/"):
        value = wire.float64_multi_array(data)
        v = float(value[0]) if len(value) else math.nan
        if topic == DELTA:
            series = ep.delta
        elif topic.startswith(RISK_BOUND):
            series = ep.risk_bound[topic[len(RISK_BOUND) :]]
        elif topic.startswith(CLEARANCE):
            series = ep.clearance[topic[len(CLEARANCE) :]]
        else:
            return
        series.t.append(t)
        series.value.append(v)
    elif topic.startswith("/world/"):
        cloud = wire.point_cloud(data)
        if topic == EGO:
            ep.ego.append((t, Footprint.from_outline(cloud.xy)))
        elif topic.startswith(VEHICLES):
            ep.vehicles[topic[len(VEHICLES) :]].append((t, Footprint.from_outline(cloud.xy)))
        elif topic.startswith(CONTOURS):
            ep.contours[topic[len(CONTOURS) :]].append((t, cloud.xy))
        elif topic.startswith(EXPECTED_PATHS):
            ep.expected_paths[topic[len(EXPECTED_PATHS) :]] = cloud.xy
        elif topic == PLAN:
            ep.plans.append(Plan(t, cloud.xy, cloud.fields.get("t"), cloud.fields.get("knot")))
        elif topic == ROAD:
            ep.road = _road_lines(cloud.xy)


def read_episode(path: str | Path) -> Episode:
    """Reads an episode log linearly with the ``mcap`` reader, chunk by chunk, so that a file cut
    short yields every message of its complete chunks (``Episode.complete`` is then False)."""
    path = Path(path)
    ep = Episode(path)
    with open(path, "rb") as f:
        messages = NonSeekingReader(f, validate_crcs=True).iter_messages(log_time_order=False)
        while True:
            try:
                _schema, channel, message = next(messages)
            except StopIteration:
                break
            except Exception as e:  # whatever the reader raises, the file ends here
                ep.complete = False
                ep.error = f"{type(e).__name__}: {e}" if str(e) else type(e).__name__
                break
            ep.counts[channel.topic] += 1
            try:
                _add(ep, channel.topic, message.log_time * 1e-9, message.data)
            except (wire.DecodeError, ValueError, KeyError, UnicodeDecodeError) as e:
                ep.undecoded += 1
                ep.decode_error = ep.decode_error or f"{channel.topic}: {e}"
    for steps in (ep.ego, *ep.vehicles.values(), *ep.contours.values()):
        steps.sort(key=lambda s: s[0])
    ep.events.sort(key=lambda e: e.t)
    ep.plans.sort(key=lambda p: p.t)
    return ep


def read_events(path: str | Path) -> list[Event]:
    """Only the events of a log (recovering what a file cut short holds)."""
    events = []
    with open(path, "rb") as f:
        try:
            for _s, _c, m in NonSeekingReader(f).iter_messages(topics=[EVENTS], log_time_order=False):
                log = wire.log_message(m.data)
                events.append(Event(m.log_time * 1e-9, log.level, log.text))
        except Exception:  # a file cut short: keep the events before the cut
            pass
    return events


def has_collision(events: list[Event]) -> bool:
    """Whether an event mentions a collision."""
    return any("collision" in e.text.lower() for e in events)
