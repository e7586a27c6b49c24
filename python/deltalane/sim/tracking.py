"""The ego's reference trajectory and the two ways of following it.

A reference gives the planned centre ``position(t)`` [m] and the velocity of
the piece being driven ``velocity(t)`` [m/s] at absolute time ``t`` [s].

* ``ideal``: :class:`PlannedEgo` sets its position, heading and speed from
  the reference at every simulation step (the planner's own assumption);
* ``controller``: :class:`~deltalane.sim.controller.PlanController` computes
  highway-env ``ContinuousAction`` commands (acceleration, steering) for the
  kinematic bicycle of :class:`~deltalane.sim.vehicles.EgoVehicle`.

A plan that must not be followed (see :func:`fallback_reason`) is replaced by
:class:`LaneKeeping`: the ego's lane at its initial speed.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np
from highway_env.road.road import Road

from deltalane._core import Plan, planner_kinds
from deltalane.sim.controller import PlanController
from deltalane.sim.vehicles import EgoVehicle, PlainSnapshots, take_impact

__all__ = [
    "TRACKINGS",
    "CERTIFYING_PLANNERS",
    "Reference",
    "PlanReference",
    "LaneKeeping",
    "ONLINE",
    "SelfDriven",
    "fallback_reason",
    "PlannedEgo",
    "PlanController",
    "EgoVehicle",
]

TRACKINGS = ("ideal", "controller")
"""How the ego follows its reference."""

CERTIFYING_PLANNERS = frozenset(k.name for k in planner_kinds() if k.certifies)
"""Planners whose output is only followed when ``Certified`` (``PlannerKind.certifies``)."""


class Reference(Protocol):
    """A trajectory: ``position(t)`` [m] and ``velocity(t)`` [m/s] at absolute time ``t`` [s]."""

    def position(self, t: float) -> tuple[float, float]: ...
    def velocity(self, t: float) -> tuple[float, float]: ...


class PlanReference:
    """A plan's piecewise-linear trajectory.

    Inside the horizon ``position`` is exactly ``plan.position(t)``; before
    ``t0`` the start is held, after ``tf`` the last piece is extended at its
    velocity (so a longer simulation keeps driving). ``velocity(t)`` is
    ``plan.velocity(t)``: that of the piece that starts at or before ``t`` (the last piece from ``tf``).
    Both are remembered by ``t``, since an environment reused from episode to episode asks for
    the same step times (at most a few hundred per reference).
    """

    def __init__(self, plan: Plan) -> None:
        self.plan = plan
        times = plan.knot_times
        if len(times) < 2 or len(times) != len(plan.waypoints):
            raise ValueError("plan: expected at least two waypoints with one time each")
        self.t0, self.tf = float(times[0]), float(times[-1])
        self.end = tuple(float(a) for a in plan.waypoints[-1])
        self._positions: dict[float, tuple[float, float]] = {}
        self._velocities: dict[float, tuple[float, float]] = {}

    def piece(self, t: float) -> int:
        """Index of the piece driven at ``t`` [s] (``plan.piece``)."""
        return self.plan.piece(t)

    def velocity(self, t: float) -> tuple[float, float]:
        v = self._velocities.get(t)
        if v is None:
            v1, v2 = self.plan.velocity(t)
            v = self._velocities[t] = (v1, v2)
        return v

    def position(self, t: float) -> tuple[float, float]:
        """The position at ``t`` [s]."""
        p = self._positions.get(t)
        if p is None:
            p = self._positions[t] = self._position(t)
        return p

    def _position(self, t: float) -> tuple[float, float]:
        if t <= self.tf:
            p = self.plan.position(max(t, self.t0))
            return float(p[0]), float(p[1])
        (x1, x2), (v1, v2) = self.end, self.velocity(self.tf)
        return x1 + v1 * (t - self.tf), x2 + v2 * (t - self.tf)


ONLINE = "Online"
"""The ``plan_status`` of an ego that decides while driving (``mobil``, a policy): no plan at t0."""


class SelfDriven:
    """The reference of an ego that drives itself: where it is (its tracking error is 0)."""

    def __init__(self, vehicle: Any) -> None:
        self.vehicle = vehicle

    def position(self, t: float) -> tuple[float, float]:
        return float(self.vehicle.position[0]), float(self.vehicle.position[1])

    def velocity(self, t: float) -> tuple[float, float]:
        v = self.vehicle.velocity
        return float(v[0]), float(v[1])


class LaneKeeping:
    """The fallback: constant ``speed`` [m/s] along x1 from ``start`` [m] at ``t0`` [s]."""

    def __init__(self, start: tuple[float, float], speed: float, t0: float) -> None:
        self.start = (float(start[0]), float(start[1]))
        self.speed = float(speed)
        self.t0 = float(t0)

    def velocity(self, t: float) -> tuple[float, float]:
        return self.speed, 0.0

    def position(self, t: float) -> tuple[float, float]:
        return self.start[0] + self.speed * (t - self.t0), self.start[1]


def fallback_reason(plan: Plan | None, baselines_need_certificate: bool = False) -> str | None:
    """Why ``plan`` is not followed (the ego then keeps its lane), or None to follow it.

    No plan; a plan of a certifying planner (:data:`CERTIFYING_PLANNERS`)
    that is not ``Certified``; a baseline plan (``mean``, ``grid``) its own
    planner did not accept — or, with ``baselines_need_certificate``, that is
    not ``Certified`` either (baselines rarely are: that is their point).
    """
    if plan is None:
        return "no plan"
    if plan.planner in CERTIFYING_PLANNERS or baselines_need_certificate:
        return None if plan.certified else f"{plan.planner} plan not certified: {plan.status}"
    return None if plan.accepted_by_planner else f"{plan.planner} plan rejected: {plan.status}"


class PlannedEgo(PlainSnapshots, EgoVehicle):
    """The ego under ``ideal`` tracking: its state is the reference's at every step.

    After the n-th step of ``dt`` [s] the centre is ``reference.position(t0 +
    n·dt)``, the heading the direction ``atan2(v2, v1)`` of the piece driven
    and the speed its norm. A crash only sets ``crashed`` (as ``Vehicle.step``
    does for an impact): the trajectory is not altered.
    """

    def __init__(self, road: Road, reference: Reference, t0: float) -> None:
        self.reference = reference
        self.t0 = float(t0)
        self.steps_taken = 0
        x, heading, speed = self._state(self.t0)
        super().__init__(road, x, heading, speed)

    def _state(self, t: float) -> tuple[list[float], float, float]:
        v1, v2 = self.reference.velocity(t)
        return list(self.reference.position(t)), math.atan2(v2, v1), math.hypot(v1, v2)

    def act(self, action: dict | str | None = None) -> None:
        """Ideal tracking: actions are ignored."""

    def step(self, dt: float) -> None:
        take_impact(self)
        self.steps_taken += 1
        x, self.heading, self.speed = self._state(self.t0 + self.steps_taken * dt)
        self.position = np.array(x, dtype=np.float64)
        self.on_state_update()
