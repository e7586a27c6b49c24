"""Receding-horizon replanning during an episode (``--replan-every``, ``[planner] replan_every``).

Every ``every`` seconds — at the simulation step nearest to ``t0 + i · every``, i = 1, 2,
…, over the horizon and the run-out — the ego:

1. **observes** each vehicle: its true centre ``x1`` and speed plus the scenario's ``[sensor]``
   noise, drawn from a generator keyed by (seed, sample k, replan index) alone
   (:meth:`Scenario.observe`), so the rows are the same whatever the executor and worker count;
2. builds the **replanned scenario** from the observations and its own state
   (:meth:`Scenario.replanned`: never the sampled truth);
3. **plans** with the campaign's planner and Δ, warm-started from the reference it is driving
   (the previous plan, resampled at the new knot times);
4. **acts**, recording one of :data:`ACTIONS`:

   * ``adopted``: the replan is followed when the campaign's rule would follow it
     (:func:`~deltalane.sim.tracking.fallback_reason`: ``Certified`` for ``sos``, accepted by its
     own planner for ``mean`` and ``grid``);
   * ``kept_previous``: otherwise the last followed plan is kept while ``t`` is inside its horizon;
   * ``fallback``: past it (or without one), the ego brakes in its lane (:class:`Braking`).

A replan whose scenario cannot be built (say the ego is outside ``limits.x2``) has the status
``Invalid`` and is handled as a failed one. With replanning, a plan's reference is driven past its
``tf`` only until the next replan, so the run-out needs no "keep lane" rule of its own.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from deltalane._core import DeltalaneError, Observation, Plan, Scenario, plan_scenario, planners
from deltalane.sim.tracking import PlannedEgo, PlanReference, fallback_reason

__all__ = [
    "ACTIONS",
    "BRAKE_DECELERATION",
    "MAX_REPLANS",
    "REPLAN_TIME_LIMIT_S",
    "Braking",
    "ReplanRecord",
    "Replanner",
    "check_replan_every",
    "replan_summary",
]

ACTIONS = ("adopted", "kept_previous", "fallback")
"""What a replan led to (see the module docstring)."""

REPLAN_TIME_LIMIT_S = 1.0
"""[s] The wall-clock budget of one replan (a replan that runs out has the status ``TimeLimit``)."""

MAX_REPLANS = 2000
"""At most this many replans per episode: an episode's work stays bounded."""

BRAKE_DECELERATION = 3.0
"""[m/s²] The fallback's deceleration when the scenario has no ``limits.velocity_change_max``."""

MAX_REPLAN_EVERY = 60.0
"""[s] The longest replanning period (the scenario's own limit, ``MAX_REPLAN_EVERY`` in Rust)."""


def check_replan_every(name: str, value: object) -> float:
    """``value`` as a replanning period [s]: a finite number in (0, 60], or a
    :class:`~deltalane.DeltalaneError` naming ``name``."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or not 0.0 < value <= MAX_REPLAN_EVERY:
        raise DeltalaneError(f"{name}={value!r}: expected a period in (0, {MAX_REPLAN_EVERY:g}] s")
    return float(value)


class Braking:
    """The fallback reference: from ``start`` [m] at ``t0`` [s] with speed ``speed`` [m/s] along
    x1, decelerate at ``deceleration`` [m/s²] to ``floor`` [m/s], then hold it; x2 is kept."""

    def __init__(
        self, start: tuple[float, float], speed: float, t0: float, deceleration: float, floor: float
    ) -> None:
        self.start = (float(start[0]), float(start[1]))
        self.speed = float(speed)
        self.t0 = float(t0)
        self.deceleration = float(deceleration)
        self.floor = min(float(floor), self.speed)
        self.t_stop = (self.speed - self.floor) / self.deceleration

    def velocity(self, t: float) -> tuple[float, float]:
        tau = max(0.0, t - self.t0)
        return max(self.floor, self.speed - self.deceleration * tau), 0.0

    def position(self, t: float) -> tuple[float, float]:
        tau = max(0.0, t - self.t0)
        b = min(tau, self.t_stop)
        x = self.speed * b - 0.5 * self.deceleration * b * b + self.floor * (tau - b)
        return self.start[0] + x, self.start[1]


@dataclass(frozen=True)
class ReplanRecord:
    """One replan: its time ``t`` [s], the plan's ``status``, its largest bound over the
    obstacles ``max_bound`` (None without a trajectory), ``planning_time`` [s] (the planner's
    ``solve_time_s``, building the scenario excluded) and the ``action`` taken (:data:`ACTIONS`)."""

    t: float
    status: str
    max_bound: float | None
    planning_time: float
    action: str


def _max_bound(plan: Plan) -> float | None:
    bounds = [o.max_bound for o in plan.obstacles]
    finite = [b for b in bounds if b is not None and math.isfinite(b)]
    return max(finite) if finite else None


def chosen_deltas(plan: Plan | None) -> tuple[float, ...] | None:
    """Every obstacle's Δ_j in a plan under ``allocation = "total"`` (chosen by iterative risk
    allocation, or the even split); None under ``per_obstacle``."""
    if plan is None or plan.allocation != "total" or not plan.obstacles:
        return None
    return tuple(float(o.delta) for o in plan.obstacles)


class Replanner:
    """Replans the ego of a :class:`~deltalane.sim.env.LaneChangeEnv` every ``every`` seconds
    with ``planner`` at ``delta`` (see the module docstring); one per environment, restarted by
    :meth:`begin` for each episode."""

    def __init__(
        self,
        scenario: Scenario,
        planner: str,
        delta: float,
        every: float,
        baselines_need_certificate: bool = False,
        time_limit: float = REPLAN_TIME_LIMIT_S,
    ) -> None:
        if planner not in planners():
            raise DeltalaneError(f"replanning: planner {planner!r} is not a built-in planner")
        self.scenario = scenario
        self.planner = planner
        self.delta = float(delta)
        self.every = check_replan_every("replan_every", every)
        self.strict = bool(baselines_need_certificate)
        self.time_limit = float(time_limit)
        limits = scenario.limits()
        h = (scenario.tf - scenario.t0) / scenario.segments
        dv = limits.velocity_change_max
        self.deceleration = dv / h if dv else BRAKE_DECELERATION
        self.floor = limits.x1_speed_min or 0.0
        self.records: list[ReplanRecord] = []
        self.plans: list[Plan] = []
        self._next = 1

    def begin(self, seed: int, k: int) -> None:
        """A new episode: sample ``k`` of ``seed``."""
        self.seed, self.k = int(seed), int(k)
        self.records = []
        self.plans = []
        self._next = 1

    def due(self, t: float, dt: float) -> bool:
        """Whether a replan is due at simulation time ``t`` [s] (steps of ``dt``)."""
        return (
            len(self.records) < MAX_REPLANS
            and t >= self.scenario.t0 + self._next * self.every - 0.5 * dt + 1e-12
        )

    def replan(self, env: Any) -> ReplanRecord:
        """Observes, plans and swaps the ego's reference in ``env`` at its current time."""
        t = env.t
        index = len(self.records)
        while self.scenario.t0 + self._next * self.every - 0.5 * env.dt + 1e-12 <= t:
            self._next += 1
        truth = [
            Observation(v.name, (float(v.position[0]), float(v.position[1])), float(v.velocity[0]))
            for v in env.others
        ]
        seen = self.scenario.observe(self.seed, self.k, index, truth)
        ego = env.vehicle
        position = (float(ego.position[0]), float(ego.position[1]))
        velocity = (float(ego.velocity[0]), float(ego.velocity[1]))
        warm = env.reference.plan if isinstance(env.reference, PlanReference) else None
        plan: Plan | None = None
        try:
            sc = self.scenario.replanned(t, position, velocity, seen)
            plan = plan_scenario(
                sc,
                delta=self.delta,
                planner=self.planner,
                time_limit=self.time_limit,
                warm_start=warm,
                reallocate=False,
            )
        except DeltalaneError:
            plan = None
        if plan is not None and fallback_reason(plan, self.strict) is None:
            action = "adopted"
            self._drive(env, PlanReference(plan))
            self.plans.append(plan)
        elif isinstance(env.reference, PlanReference) and t <= env.reference.tf:
            action = "kept_previous"
        else:
            action = "fallback"
            if not isinstance(env.reference, Braking):
                v1 = env.reference.velocity(t)[0]
                self._drive(env, Braking(env.reference.position(t), v1, t, self.deceleration, self.floor))
        record = ReplanRecord(
            t=float(t),
            status=plan.status if plan is not None else "Invalid",
            max_bound=_max_bound(plan) if plan is not None else None,
            planning_time=float(plan.solve_time_s) if plan is not None else 0.0,
            action=action,
        )
        self.records.append(record)
        return record

    @staticmethod
    def _drive(env: Any, reference: Any) -> None:
        env.reference = reference
        env.controller.reference = reference
        if isinstance(env.vehicle, PlannedEgo):
            env.vehicle.reference = reference


def _percentile(values: list[float], q: float) -> float | None:
    """The ``q``-quantile of ``values`` by linear interpolation (numpy's default), None if empty."""
    if not values:
        return None
    v = sorted(values)
    pos = q * (len(v) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def replan_summary(replanner: Replanner | None) -> dict[str, Any]:
    """The replanning fields of an episode's row: ``replans``, ``replans_certified`` (the share
    ``Certified``, None without replans), ``replan_time_p50``/``p95``/``max`` [s] and
    ``replan_records`` (one dict per replan, the fields of :class:`ReplanRecord`)."""
    records = replanner.records if replanner is not None else []
    times = [r.planning_time for r in records]
    return {
        "replans": len(records),
        "replans_certified": (
            sum(r.status == "Certified" for r in records) / len(records) if records else None
        ),
        "replan_time_p50": _percentile(times, 0.5),
        "replan_time_p95": _percentile(times, 0.95),
        "replan_time_max": max(times) if times else None,
        "replan_records": [asdict(r) for r in records],
    }
