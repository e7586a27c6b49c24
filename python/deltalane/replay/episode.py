"""An episode log read back into arrays (see ``src/mcap_log/`` for what is written where).

Log times are nanoseconds since the Unix epoch (the run's start is simulation time 0); they are read
back as simulation seconds, counted from the first message (``/episode/meta``, written at time 0).
"""

from __future__ import annotations

import math
from collections import Counter, defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from deltalane import DeltalaneError
from deltalane.replay import wire
from deltalane.replay.check import OK, UNREADABLE, FileCheck, check_file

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
    """Everything read from one episode log; ``status`` is what ``logs check`` reports of it, and
    ``complete`` is False unless it is ``ok``: for a file cut short the messages of its complete
    chunks were recovered, for a damaged one those before the damage (``error`` says what and where)."""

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
    #: The RGB colour each vehicle is logged in (``ego`` and the vehicles' names).
    colors: dict[str, tuple[int, int, int]] = field(default_factory=dict)
    #: The run-level log the road, expected paths and contours were read from, if any.
    run_log: Path | None = None
    counts: Counter = field(default_factory=Counter)
    status: str = OK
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
        ep.meta = wire.episode_meta(data)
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
            _keep_color(ep, "ego", cloud)
        elif topic.startswith(VEHICLES):
            name = topic[len(VEHICLES) :]
            ep.vehicles[name].append((t, Footprint.from_outline(cloud.xy)))
            _keep_color(ep, name, cloud)
        elif topic.startswith(CONTOURS):
            ep.contours[topic[len(CONTOURS) :]].append((t, cloud.xy))
        elif topic.startswith(EXPECTED_PATHS):
            ep.expected_paths[topic[len(EXPECTED_PATHS) :]] = cloud.xy
        elif topic == PLAN:
            ep.plans.append(Plan(t, cloud.xy, cloud.fields.get("t"), cloud.fields.get("knot")))
        elif topic == ROAD:
            ep.road = _road_lines(cloud.xy)


def _keep_color(ep: Episode, name: str, cloud: wire.PointCloud) -> None:
    if name not in ep.colors and len(cloud.xy) and all(c in cloud.fields for c in ("red", "green", "blue")):
        ep.colors[name] = tuple(int(cloud.fields[c][0]) for c in ("red", "green", "blue"))


class _Clock:
    """Simulation seconds of log times: nanoseconds after the first message's."""

    def __init__(self) -> None:
        self.origin: int | None = None

    def __call__(self, log_time: int) -> float:
        if self.origin is None:
            self.origin = log_time
        return (log_time - self.origin) * 1e-9


def _episode_messages(counts: Counter) -> int:
    """How many messages are on the topics an episode log writes."""
    return sum(
        n
        for topic, n in counts.items()
        if topic in (META, EVENTS) or topic.startswith(("/world/", "/metrics/"))
    )


def _read(path: Path, on_message) -> FileCheck:
    """One checked pass over ``path`` (``check_file``); a file that is not an MCAP log is an error."""
    c = check_file(path, on_message)
    if c.status == UNREADABLE:
        raise DeltalaneError(f"{path}: {c.error}")
    return c


def run_log_of(path: Path) -> Path | None:
    """The run-level log of the run an episode log belongs to (``RUN/episodes/<planner>/…``)."""
    from deltalane.campaign.episode_log import RUN_LOG

    for folder in list(path.parents)[:3]:
        candidate = folder / RUN_LOG
        if candidate.is_file() and candidate != path:
            return candidate
    return None


def _add_run_log(ep: Episode) -> None:
    """The road, expected paths and contours of ``ep`` from its run's run-level log, when the
    episode's file leaves them out and the run log is of the same scenario."""
    if ep.contours or ep.road or ep.expected_paths:
        return
    run = run_log_of(ep.path)
    if run is None:
        return
    shared = Episode(run)
    clock = _Clock()

    def add(channel, message) -> None:
        t = clock(message.log_time)
        if channel.topic == META or channel.topic.startswith("/world/"):
            try:
                _add(shared, channel.topic, t, message.data)
            except (wire.DecodeError, ValueError, KeyError, UnicodeDecodeError):
                pass

    try:
        _read(run, add)
    except DeltalaneError:  # an unreadable run log: the episode as its own file has it
        return
    if shared.meta.get("scenario_hash") != ep.meta.get("scenario_hash"):
        return
    end = ep.duration + 1e-9
    ep.road, ep.expected_paths = shared.road, shared.expected_paths
    for name, steps in shared.contours.items():
        ep.contours[name] = sorted((s for s in steps if s[0] <= end), key=lambda s: s[0])
    for name, rgb in shared.colors.items():
        ep.colors.setdefault(name, rgb)
    ep.run_log = run


def read_episode(path: str | Path) -> Episode:
    """Reads an episode log in one linear pass, chunk by chunk, checking it as ``logs check`` does,
    so that a file cut short yields every message of its complete chunks (``Episode.complete`` is
    then False, and ``status`` and ``error`` say why). A file that is not an MCAP file, or holds
    no episode message, raises ``DeltalaneError`` naming it. An episode of a run that wrote a
    run-level log (``run_log.mcap``) gets the road, expected paths and contours from it."""
    path = Path(path)
    ep = Episode(path)
    clock = _Clock()

    def add(channel, message) -> None:
        t = clock(message.log_time)
        try:
            _add(ep, channel.topic, t, message.data)
        except (wire.DecodeError, ValueError, KeyError, UnicodeDecodeError) as e:
            ep.undecoded += 1
            ep.decode_error = ep.decode_error or f"{channel.topic}: {e}"

    c = _read(path, add)
    ep.counts, ep.status, ep.complete, ep.error = c.counts, c.status, c.status == OK, c.error
    if not _episode_messages(c.counts):
        why = f" ({c.status}: {c.error})" if c.error else ""
        raise DeltalaneError(f"{path}: no episode messages{why}")
    for steps in (ep.ego, *ep.vehicles.values(), *ep.contours.values()):
        steps.sort(key=lambda s: s[0])
    ep.events.sort(key=lambda e: e.t)
    ep.plans.sort(key=lambda p: p.t)
    _add_run_log(ep)
    return ep


def read_events(path: str | Path) -> list[Event]:
    """Only the events of a log (recovering what a file cut short or damaged holds); a file that
    is not an MCAP file raises ``DeltalaneError`` naming it."""
    events = []
    clock = _Clock()

    def add(channel, message) -> None:
        t = clock(message.log_time)
        if channel.topic == EVENTS:
            try:
                log = wire.log_message(message.data)
            except ValueError:  # wire.DecodeError, or text that is not UTF-8: not an event
                return
            events.append(Event(t, log.level, log.text))

    _read(Path(path), add)
    events.sort(key=lambda e: e.t)
    return events


def has_collision(events: list[Event]) -> bool:
    """Whether an event mentions a collision."""
    return any("collision" in e.text.lower() for e in events)
