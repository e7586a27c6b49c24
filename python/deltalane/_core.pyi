"""Type stubs of the native module (see src/python/)."""

from collections.abc import Sequence
from os import PathLike
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
OUTLINE_SPACING: float  # [m] largest spacing of the points along logged vehicle outlines
DEFAULT_TIME_LIMIT_S: float  # [s] the default wall-clock budget of a validation

class DeltalaneError(ValueError): ...
class ScenarioError(DeltalaneError): ...
class ArgumentTypeError(DeltalaneError, TypeError): ...  # an argument of the wrong type
class ArgumentIndexError(DeltalaneError, IndexError): ...  # an index out of range

class Road:
    lanes: int
    lane_width: float  # [m]
    length: float  # [m]
    def lane_of(self, x2: float) -> int: ...  # nearest lane centre, clamped; ties to the even lane
    def lane_centre(self, lane: int) -> float: ...
    edges: tuple[float, float]  # [m] the outer edges of the first and last lanes: beyond, off the road

class Goal:
    POINT_TOLERANCE: float  # [m]
    kind: str  # "point" or "lane"
    point: tuple[float, float]
    lane: int | None
    x1_window: tuple[float, float] | None
    def reached(self, x: tuple[float, float]) -> bool: ...

class VehicleMotion:
    name: str
    lane: int
    speed: float  # [m/s]
    lateral_speed: float  # [m/s] along x2
    t0: float  # [s]
    def centre(self, t: float) -> tuple[float, float]: ...
    def track(self, dt: float, steps: int) -> tuple[list[float], list[float]]: ...  # x1, x2 at t0 + n·dt

class Scenario:
    @staticmethod
    def load_unchanged(
        path: str | PathLike[str], hash: str, given: str | PathLike[str] | None = None
    ) -> Scenario: ...  # what unpickling calls
    name: str
    description: str
    path: str
    hash: str
    t0: float
    tf: float
    delta: float
    segments: int
    allocation: str
    start: tuple[float, float]
    goal: tuple[float, float]
    lane_width: float | None
    def goal_spec(self) -> Goal: ...
    def ego(self) -> dict[str, Any]: ...
    def road(self) -> Road | None: ...
    def lane_of(self, x2: float) -> int | None: ...
    def goal_lane(self) -> int | None: ...
    def goal_reached(self, x: tuple[float, float]) -> bool: ...
    def vehicle_motion(self, vehicle: int, eta: list[float]) -> VehicleMotion: ...
    def bounds(self) -> tuple[tuple[float, float] | None, tuple[float, float] | None]: ...
    def var_names(self) -> list[str]: ...
    def params(self) -> list[dict[str, Any]]: ...
    def obstacles(self) -> list[dict[str, Any]]: ...
    def moments_at(
        self, obstacle: int, x1: npt.NDArray[np.float64], x2: npt.NDArray[np.float64], t: float
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def risk_bound(
        self,
        obstacle: int,
        x1: npt.NDArray[np.float64],
        x2: npt.NDArray[np.float64],
        t: float | npt.NDArray[np.float64],
    ) -> npt.NDArray[np.float64]: ...
    def in_contour(
        self,
        obstacle: int,
        x1: npt.NDArray[np.float64],
        x2: npt.NDArray[np.float64],
        t: float,
        delta: float | None = None,
    ) -> npt.NDArray[np.bool_]: ...
    def expected_centre(self, obstacle: int, times: list[float]) -> list[tuple[float, float]]: ...
    def contour_points(
        self, obstacle: int, t: float, delta: float | None = None, rays: int = 32
    ) -> list[tuple[float, float]]: ...
    def sample(self, seed: int, k: int) -> dict[str, Any]: ...
    def contains(self, obstacle: int, x: tuple[float, float], t: float, eta: list[float]) -> bool: ...
    def limits(self) -> Limits: ...
    replan_every: float | None  # [planner] replan_every [s]
    def observe(self, seed: int, k: int, index: int, truth: Sequence[Observation]) -> list[Observation]: ...
    def replanned(
        self,
        t: float,
        ego_position: tuple[float, float],
        ego_velocity: tuple[float, float],
        observations: Sequence[Observation],
    ) -> Scenario: ...  # built from the observations only (src/scenario/replan.rs)

class Observation:
    """A vehicle's measured centre [m] and speed along x1 [m/s]."""

    def __init__(self, name: str, position: tuple[float, float], speed: float) -> None: ...
    name: str
    position: tuple[float, float]
    speed: float

class Limits:
    speed_max: float | None
    x1_speed_min: float | None
    x1_speed_max: float | None
    lateral_speed_max: float | None
    velocity_change_max: float | None

def load_scenario(path: str | PathLike[str]) -> Scenario: ...
def scenario_from_str(text: str, name: str = "<string>") -> Scenario: ...
def check_delta(name: str, value: float) -> float: ...  # Δ by the one rule, or DeltalaneError naming `name`

class Plan:
    planner: str
    status: str
    certified: bool
    allocation: str  # "per_obstacle" or "total" (the Δ_j chosen are in obstacles)
    message: str
    waypoints: list[tuple[float, float]]
    times: list[float]
    length: float
    iterations: int
    solve_time_s: float
    delta: float
    accepted_by_planner: bool
    max_risk_bound: list[tuple[str, float]]
    obstacles: list[ObstacleReport]
    certifies: bool  # the planner certifies (sos, rrt-sos) or is a baseline (mean, grid)
    def to_bytes(self) -> bytes: ...  # exact (CBOR): what pickling sends
    @staticmethod
    def from_bytes(data: bytes) -> Plan: ...
    def position(self, t: float) -> tuple[float, float]: ...
    knot_times: list[float]
    def piece(self, t: float) -> int: ...
    def velocity(self, t: float) -> tuple[float, float]: ...
    def to_json(self, certificate: bool = False) -> str: ...
    @staticmethod
    def from_json(text: str, source: str = "<string>") -> Plan: ...
    trajectory: Trajectory  # its knot times and waypoints

class Trajectory:
    """Knot times t_0 < … < t_s [s] and one waypoint [x1, x2] [m] per time, linear between."""

    def __init__(self, times: Sequence[float], waypoints: Sequence[Sequence[float]]) -> None: ...
    times: list[float]
    knot_times: list[float]
    waypoints: list[tuple[float, float]]
    length: float
    def position(self, t: float) -> tuple[float, float]: ...
    def velocity(self, t: float) -> tuple[float, float]: ...
    def piece(self, t: float) -> int: ...
    def __len__(self) -> int: ...

def certify(
    scenario: Scenario, trajectory: Trajectory | Plan, delta: float | None = None, planner: str | None = None
) -> Plan: ...  # Certified or NotCertified, by the planners' own certificate path

DEFAULT_SCENARIO_TOML: str  # scenarios/highway_lane_change.toml, built in

def plan_scenario(
    scenario: Scenario,
    delta: float | None = None,
    planner: str = "sos",
    segments: int | None = None,
    time_limit: float | None = None,
    warm_start: Trajectory | Plan | None = None,  # the first SCP start, resampled at the knot times
    deltas: Sequence[float] | None = None,  # each obstacle's Δ_j, kept to the allocation rule
    reallocate: bool = True,  # sos under allocation = "total": choose the Δ_j (iterative risk allocation)
) -> Plan: ...

class VerifyReport:
    verified: bool
    planner: str
    stored_status: str
    checked_status: str | None
    problems: list[str]
    limit_violations: list[str]
    certificate_entries: tuple[int, int, int] | None
    risk: list[tuple[str, float, float]]
    verify_time_s: float
    def to_json(self) -> str: ...

def verify_plan(
    plan: Plan, scenario: Scenario, delta: float | None = None, segments: int | None = None
) -> VerifyReport: ...
def planners() -> list[str]: ...
def plans_made() -> int: ...  # plans made by this process

class ObstacleReport:
    name: str
    delta: float
    bounds: list[str]  # per polynomial: "cantelli(2)" or "moments(2k)"
    max_bound: float  # the largest bound along the path (the certified value when Certified)
    max_bound_time: float

class PlannerKind:
    name: str
    certifies: bool  # its plans are followed only when Certified

def planner_kinds() -> list[PlannerKind]: ...
def clopper_pearson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]: ...

NO_TRAJECTORY: list[str]  # plan statuses that hold no trajectory to validate

class Estimate:
    """``hits`` in ``n`` samples: ``p = hits / n`` and its Clopper–Pearson interval ``[lo, hi]``."""

    hits: int
    n: int
    p: float
    lo: float
    hi: float
    confidence: float
    half_width: float
    def to_json(self, indent: int | None = None) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> Estimate: ...

class ObstacleRisk:
    """The risks of one obstacle along the trajectory."""

    name: str
    delta: float
    trajectory_risk: Estimate
    pointwise_max: Estimate
    pointwise_max_time: float
    bound_max: float
    bound_max_time: float
    verdict: str  # "ok", "violated" or "inconclusive"
    def to_json(self, indent: int | None = None) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> ObstacleRisk: ...

class ValidationSettings:
    samples: int
    seed: int
    confidence: float
    grid: int
    batch: int
    stop_below: float | None
    half_width: float | None
    time_limit_s: float | None
    def to_json(self, indent: int | None = None) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> ValidationSettings: ...

class PlanSummary:
    planner: str
    status: str
    delta: float
    length: float
    allocation: str
    source: str | None
    def to_json(self, indent: int | None = None) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> PlanSummary: ...

class ValidationReport:
    """Monte Carlo estimates for one trajectory (frozen, picklable)."""

    settings: ValidationSettings
    samples: int
    trajectory_risk: Estimate
    per_obstacle: list[ObstacleRisk]
    grid_times: np.ndarray  # (grid,)
    pointwise: np.ndarray  # (obstacles, grid)
    pointwise_lo: np.ndarray
    pointwise_hi: np.ndarray
    bound: np.ndarray  # (obstacles, grid): each obstacle's bound at the grid times
    stopped_by: str  # "max_samples", "below_target", "half_width" or "time_limit"
    scenario: str
    plan: PlanSummary | None
    ok: bool
    def obstacle(self, name: str) -> ObstacleRisk: ...
    def to_json(self, indent: int | None = None) -> str: ...
    @classmethod
    def from_json(cls, text: str) -> ValidationReport: ...

def validate(
    scenario: Scenario,
    trajectory: Plan | list[tuple[float, float]],
    times: list[float] | None = None,  # bare waypoints only; default: equal pieces
    samples: int = 1_000_000,
    seed: int = 0,
    confidence: float = 0.95,
    grid: int = 101,
    batch: int = 4096,
    stop_below: float | None = None,
    half_width: float | None = None,
    time_limit: float | None = None,  # [s]; None: no limit
    source: str | None = None,  # the plan's file, recorded in the report
) -> ValidationReport: ...
def first_collisions(
    scenario: Scenario, waypoints: list[tuple[float, float]], times: list[float], eta: list[float]
) -> list[tuple[float, int] | None]: ...

Footprint = tuple[float, float, float, float, float]  # (x, y, heading, length, width)

class EpisodeWriter:
    """One episode's MCAP log (see ``deltalane.replay``); a context manager."""

    path: PathLike[str]
    finished: bool
    def __init__(
        self,
        path: str | PathLike[str],
        *,
        scenario_name: str,
        scenario_hash: str,
        seed: int,
        sample: int,
        planner: str,
        delta: float,
        plan_status: str,
        certificate_summary_json: str = "",
        eta: dict[str, float] | list[tuple[str, float]] | None = None,
    ) -> None: ...
    def log_road(self, lanes: int, lane_width: float, x_min: float, x_max: float) -> None: ...
    def log_plan(self, t: float, waypoints: list[tuple[float, float]], times: list[float]) -> None: ...
    def log_expected_paths(
        self, paths: dict[str, list[tuple[float, float]]] | list[tuple[str, list[tuple[float, float]]]]
    ) -> None: ...
    def log_step(
        self,
        t: float,
        ego: Footprint,
        vehicles: list[tuple[str, Footprint]],
        risk_bounds: list[float],
        clearances: list[float],
    ) -> None: ...
    def log_contour(self, t: float, obstacle: str, points: list[tuple[float, float]]) -> None: ...
    def log_event(self, t: float, level: str, text: str) -> None: ...
    def finish(self) -> None: ...
    def __enter__(self) -> EpisodeWriter: ...
    def __exit__(self, *args: object) -> bool: ...

class EpisodeLog:
    """The episode logs of one run at Δ = ``delta``; each contour drawn at its obstacle's Δ_j."""

    delta: float
    vehicle_deltas: list[tuple[str, float]]
    def __init__(
        self,
        scenario: Scenario,
        delta: float,
        road_x: tuple[float, float],
        *,
        time_origin_ns: int | None = None,
        run_file: bool | None = None,
        deltas: Sequence[float] | None = None,  # a plan's chosen Δ_j (allocation = "total")
    ) -> None: ...
    def write_episode(
        self,
        path: str | PathLike[str],
        *,
        trace: EpisodeTrace,
        plan: Plan | None,
        seed: int,
        sample: int,
        planner: str,
        plan_status: str,
        eta: dict[str, float] | list[tuple[str, float]],
        events: list[tuple[float, str, str]],
        replans: Sequence[Plan] | None = None,  # followed after replanning, in time order
    ) -> None: ...

def footprint_contact(a: Footprint, b: Footprint) -> tuple[bool, float]: ...

Body = tuple[float, float, float, float, bool]  # x, y, heading, speed, crashed

class EpisodeTrace:
    vehicle_names: list[str]
    def __init__(
        self,
        scenario: Scenario,
        eta: list[float],
        ego_size: tuple[float, float],
        sizes: list[tuple[float, float]],
    ) -> None: ...
    def record(self, t: float, ego: Body, reference: tuple[float, float], vehicles: list[Body]) -> None: ...
    def __len__(self) -> int: ...
    def row(self, k: int) -> dict[str, Any]: ...
    def rows(self) -> list[dict[str, Any]]: ...
    def summary(self) -> dict[str, Any]: ...
    def violations(self) -> list[tuple[float, str]]: ...
    def columns(self) -> dict[str, npt.NDArray[np.float64]]: ...
