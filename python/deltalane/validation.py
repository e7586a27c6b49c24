"""``deltalane.validate``: Monte Carlo validation of a trajectory (the Rust validator).

The uncertain parameters η of the scenario are sampled (sample ``k`` of a
seed is always the same sample) and each sample is tested exactly against
every obstacle along the piecewise-linear trajectory. The result holds

- the trajectory-level risk ``Prob(x(t) ∈ some obstacle at some t)``, overall
  and per obstacle,
- the pointwise risk curve ``t ↦ Prob(x(t) ∈ obstacle_j)`` on a time grid,
  which a certified plan bounds by Δ_j at every instant, with its maximum,
- the Cantelli bound the planner certifies, on the same grid,

every probability with a two-sided Clopper–Pearson interval.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Sequence
from dataclasses import dataclass
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from deltalane._core import DEFAULT_TIME_LIMIT_S, DeltalaneError, Plan, Scenario, validate_json
from deltalane.planning import as_scenario

__all__ = [
    "DEFAULT_TIME_LIMIT_S",
    "NO_TRAJECTORY",
    "Estimate",
    "ObstacleRisk",
    "ValidationResult",
    "load_plan",
    "validate",
]

#: Plan statuses that carry no trajectory to validate.
NO_TRAJECTORY = ("Infeasible", "SolverError")


@dataclass(frozen=True)
class Estimate:
    """``hits`` in ``n`` samples: ``p = hits / n`` and its Clopper–Pearson interval ``[lo, hi]``."""

    hits: int
    n: int
    p: float
    lo: float
    hi: float
    confidence: float

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Estimate:
        return cls(
            int(d["hits"]), int(d["n"]), float(d["p"]), float(d["lo"]), float(d["hi"]), d["confidence"]
        )

    def __str__(self) -> str:
        return f"{self.p:.5f} [{self.lo:.5f}, {self.hi:.5f}]"


@dataclass(frozen=True)
class ObstacleRisk:
    """The risks of one obstacle along the trajectory.

    ``pointwise_max`` is the largest pointwise risk over the grid times; its
    interval holds for that grid time alone. ``cantelli_max`` is the largest
    Cantelli bound over the same grid.
    """

    name: str
    delta: float
    trajectory_risk: Estimate
    pointwise_max: Estimate
    pointwise_max_time: float
    cantelli_max: float
    cantelli_max_time: float

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ObstacleRisk:
        return cls(
            name=d["name"],
            delta=float(d["delta"]),
            trajectory_risk=Estimate.from_dict(d["trajectory_risk"]),
            pointwise_max=Estimate.from_dict(d["pointwise_max"]),
            pointwise_max_time=float(d["pointwise_max_time"]),
            cantelli_max=float(d["cantelli_max"]),
            cantelli_max_time=float(d["cantelli_max_time"]),
        )

    @property
    def verdict(self) -> str:
        """``ok`` when the pointwise upper confidence bound is ≤ Δ at every grid time,
        ``violated`` when the lower bound exceeds Δ somewhere, else ``inconclusive``."""
        if self.pointwise_max.hi <= self.delta:
            return "ok"
        if self.pointwise_max.lo > self.delta:
            return "violated"
        return "inconclusive"


class ValidationResult:
    """A validation report with attribute access.

    Attributes: ``samples``, ``trajectory_risk`` (:class:`Estimate`, any
    obstacle), ``per_obstacle`` (tuple of :class:`ObstacleRisk`),
    ``grid_times`` (array), ``pointwise``, ``pointwise_lo``, ``pointwise_hi``
    and ``cantelli`` (arrays of shape obstacles × grid times), ``stopped_by``
    (``max_samples``, ``below_target``, ``half_width`` or ``time_limit``), ``settings``,
    ``scenario`` (its name) and ``plan`` (planner, status, Δ and length of
    the validated plan, or ``None`` for bare waypoints).
    """

    def __init__(self, report: dict[str, Any], scenario: str = "", plan: dict[str, Any] | None = None):
        self._report = copy.deepcopy(report)
        self.scenario = scenario
        self.plan = copy.deepcopy(plan)
        r = self._report
        self.settings: dict[str, Any] = r["settings"]
        self.samples: int = int(r["samples"])
        self.trajectory_risk = Estimate.from_dict(r["trajectory_risk"])
        self.per_obstacle = tuple(ObstacleRisk.from_dict(o) for o in r["per_obstacle"])
        self.grid_times = np.asarray(r["grid_times"], dtype=float)
        shape = (len(self.per_obstacle), len(self.grid_times))
        self.pointwise = np.asarray(r["pointwise"], dtype=float).reshape(shape)
        self.pointwise_lo = np.asarray(r["pointwise_lo"], dtype=float).reshape(shape)
        self.pointwise_hi = np.asarray(r["pointwise_hi"], dtype=float).reshape(shape)
        self.cantelli = np.asarray(r["cantelli"], dtype=float).reshape(shape)
        self.stopped_by: str = r["stopped_by"]

    def __getattr__(self, name: str) -> Any:
        # Fields the report gains later stay reachable as attributes.
        if not name.startswith("_"):
            report = self.__dict__.get("_report", {})
            if name in report:
                return report[name]
        raise AttributeError(f"ValidationResult has no attribute {name!r}")

    def obstacle(self, name: str) -> ObstacleRisk:
        """The risks of the obstacle called ``name``."""
        for o in self.per_obstacle:
            if o.name == name:
                return o
        names = ", ".join(o.name for o in self.per_obstacle)
        raise DeltalaneError(f"no obstacle named {name!r}: the scenario has {names}")

    @property
    def ok(self) -> bool:
        """Whether every obstacle's pointwise upper confidence bound is ≤ its Δ."""
        return all(o.verdict == "ok" for o in self.per_obstacle)

    def to_dict(self) -> dict[str, Any]:
        """The report as plain data (a copy), with ``scenario`` and ``plan``."""
        d = copy.deepcopy(self._report)
        d["scenario"] = self.scenario
        d["plan"] = copy.deepcopy(self.plan)
        return d

    def to_json(self, indent: int | None = 1) -> str:
        """The report as JSON (floats written exactly, so equal runs give equal text)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> ValidationResult:
        """The inverse of :meth:`to_dict`."""
        report = {k: v for k, v in d.items() if k not in ("scenario", "plan")}
        return cls(report, scenario=d.get("scenario", ""), plan=d.get("plan"))

    def __repr__(self) -> str:
        return (
            f"ValidationResult(scenario={self.scenario!r}, samples={self.samples}, "
            f"trajectory_risk={self.trajectory_risk})"
        )


# ---------------------------------------------------------------------------
# Where the trajectory comes from


def load_plan(path: str | PathLike[str], planner: str | None = None) -> dict[str, Any]:
    """Reads a plan file written by ``deltalane plan --json``.

    A file holding several plans (``--planner all``) needs ``planner`` to
    pick one. A hand-written file needs ``waypoints`` only (``times``
    optional).
    """
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DeltalaneError(f"{path}: not a readable plan JSON file ({e})") from None
    plans = doc if isinstance(doc, list) else [doc]
    if not plans or not all(isinstance(p, dict) for p in plans):
        raise DeltalaneError(f"{path}: expected a plan object or a list of plan objects")
    if planner is not None:
        chosen = [p for p in plans if p.get("planner") == planner]
        if not chosen:
            have = ", ".join(str(p.get("planner")) for p in plans)
            raise DeltalaneError(f"{path}: no plan of planner {planner!r} (the file has: {have})")
        plans = chosen
    if len(plans) > 1:
        have = ", ".join(str(p.get("planner")) for p in plans)
        raise DeltalaneError(f"{path}: holds {len(plans)} plans ({have}); choose one with planner=...")
    plan = dict(plans[0])
    plan.setdefault("source", str(path))
    return plan


def _plan_dict(source: Any) -> dict[str, Any] | None:
    """The plan behind ``source`` as plain data, or ``None`` for bare waypoints."""
    if isinstance(source, Plan):
        return json.loads(source.to_json())
    if isinstance(source, (str, PathLike)):
        return load_plan(source)
    if isinstance(source, dict):
        return source
    return None


def _as_waypoints(waypoints: Any, what: str = "waypoints") -> np.ndarray:
    try:
        w = np.asarray(waypoints, dtype=float)
    except (TypeError, ValueError):
        raise DeltalaneError(f"{what}: expected a list of [x1, x2] pairs") from None
    if w.ndim != 2 or w.shape[1] != 2:
        raise DeltalaneError(f"{what}: expected a list of [x1, x2] pairs, got an array of shape {w.shape}")
    if len(w) < 2:
        raise DeltalaneError(f"{what}: a trajectory needs at least 2 waypoints, got {len(w)}")
    if not np.all(np.isfinite(w)):
        raise DeltalaneError(f"{what}: every coordinate must be a finite number")
    return w


def _as_times(times: Any, count: int, scenario: Scenario) -> np.ndarray:
    if times is None:
        return np.linspace(scenario.t0, scenario.tf, count)
    try:
        t = np.asarray(times, dtype=float)
    except (TypeError, ValueError):
        raise DeltalaneError("times: expected a list of numbers, one per waypoint") from None
    if t.ndim != 1 or len(t) != count:
        got = t.size if t.ndim else 1
        raise DeltalaneError(f"times: {got} values for {count} waypoints; expected one time per waypoint")
    if not np.all(np.isfinite(t)):
        raise DeltalaneError("times: every time must be a finite number")
    if np.any(np.diff(t) <= 0):
        raise DeltalaneError("times: must be strictly increasing")
    return t


def _check_plan(plan: dict[str, Any], scenario: Scenario) -> None:
    status = plan.get("status")
    if status in NO_TRAJECTORY:
        msg = plan.get("message", "")
        raise DeltalaneError(f"the plan is {status}: it holds no trajectory to validate ({msg})")
    if "waypoints" not in plan:
        raise DeltalaneError("plan: no 'waypoints' field")
    names = [o["name"] for o in scenario.obstacles()]
    planned = [o.get("name") for o in plan.get("obstacles") or []]
    if planned and planned != names:
        raise DeltalaneError(
            f"plan: made for the obstacles {planned}, but scenario '{scenario.name}' has {names}"
        )


def _summary(plan: dict[str, Any]) -> dict[str, Any]:
    keys = ("planner", "status", "delta", "length", "allocation", "source")
    return {k: plan[k] for k in keys if k in plan}


# ---------------------------------------------------------------------------


def validate(
    plan_or_waypoints: Plan | dict[str, Any] | str | PathLike[str] | Sequence[Sequence[float]],
    scenario: Scenario | str | PathLike[str],
    samples: int = 200_000,
    seed: int = 0,
    confidence: float = 0.95,
    grid: int = 101,
    stop_below: float | None = None,
    half_width: float | None = None,
    times: Sequence[float] | None = None,
    time_limit: float | None = DEFAULT_TIME_LIMIT_S,
) -> ValidationResult:
    """Monte Carlo validation of a trajectory in ``scenario``.

    ``plan_or_waypoints`` is a :class:`deltalane.Plan`, a plan JSON file
    (``deltalane plan --json``) or its parsed content, or a list of
    ``[x1, x2]`` waypoints; bare waypoints take ``times`` (default: equal
    pieces over the scenario's horizon). A plan's Δ per obstacle is what the
    result is compared with; bare waypoints are compared with the scenario's.

    ``samples`` is the largest number of samples; ``stop_below`` (stop once
    the trajectory-level upper confidence bound is below it) and
    ``half_width`` (stop once the trajectory-level interval is narrower than
    twice it) may end the run earlier. Every interval is a two-sided
    Clopper–Pearson interval at ``confidence``; ``grid`` is the number of
    equally spaced times of the pointwise curves. The same inputs and seed
    give the same result, bit for bit.

    ``time_limit`` is the wall-clock budget in seconds (default
    :data:`DEFAULT_TIME_LIMIT_S`, 600 s; ``None``: no limit). A run that
    spends it stops with the samples drawn so far: ``stopped_by`` is then
    ``time_limit``, ``samples`` is below the number asked for, and every
    interval is that of the samples drawn (such a result depends on the
    machine's speed).

    A bad setting raises :class:`DeltalaneError` naming it (a wrong type,
    :class:`ArgumentTypeError`, also a ``TypeError``).
    """
    sc = as_scenario(scenario)
    plan = _plan_dict(plan_or_waypoints)
    if plan is not None:
        if times is not None:
            raise DeltalaneError("times: a plan brings its own times; pass times only with bare waypoints")
        _check_plan(plan, sc)
        w = _as_waypoints(plan["waypoints"], "plan.waypoints")
        t = _as_times(plan.get("times"), len(w), sc)
    else:
        w = _as_waypoints(plan_or_waypoints)
        t = _as_times(times, len(w), sc)
    text = validate_json(
        sc,
        [tuple(p) for p in w.tolist()],
        t.tolist(),
        samples=samples,
        seed=seed,
        confidence=confidence,
        grid=grid,
        stop_below=stop_below,
        half_width=half_width,
        time_limit=time_limit,
    )
    report = json.loads(text)
    if plan is not None:
        planned = {o["name"]: o["delta"] for o in plan.get("obstacles") or [] if "delta" in o}
        for o in report["per_obstacle"]:
            o["delta"] = planned.get(o["name"], o["delta"])
    return ValidationResult(report, scenario=sc.name, plan=None if plan is None else _summary(plan))
