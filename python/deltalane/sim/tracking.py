"""The ego's reference trajectory and the two ways of following it.

A reference gives the planned centre ``position(t)`` [m] and the velocity of
the piece being driven ``velocity(t)`` [m/s] at absolute time ``t`` [s].

* ``ideal``: :class:`PlannedEgo` sets its position, heading and speed from
  the reference at every simulation step (the planner's own assumption);
* ``controller``: :class:`PlanController` computes highway-env
  ``ContinuousAction`` commands (acceleration, steering) for the kinematic
  bicycle of :class:`~deltalane.sim.vehicles.EgoVehicle`.

A plan that must not be followed (see :func:`fallback_reason`) is replaced by
:class:`LaneKeeping`: the ego's lane at its initial speed.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np
from highway_env.road.road import Road

from deltalane._core import Plan, planner_kinds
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


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class PlanController:
    """Lateral (heading and cross-track) and longitudinal (speed and along-track) feedback.

    With the reference position ``r``, velocity ``ṙ`` (speed ``v_r``, course
    ``ψ_r``) and the errors ``e_lon``, ``e_lat`` of the ego's centre along and
    across ``ṙ``:

    * acceleration [m/s²] ``a = k_v (v_r − v) − k_s e_lon``;
    * desired heading ``ψ_d = ψ_r − atan(k_y e_lat / max(v, 1))``, heading rate
      ``ω = k_ψ (ψ_d − ψ)``, and the steering angle [rad] that gives ``ω`` on
      highway-env's bicycle (``ω = v sin β / (L/2)``, ``tan β = tan(δ) / 2``).

    Gains in SI: ``speed_gain`` k_v [1/s], ``position_gain`` k_s [1/s²],
    ``lateral_gain`` k_y [1/s], ``heading_gain`` k_ψ [1/s].
    """

    def __init__(
        self,
        reference: Reference,
        speed_gain: float = 3.0,
        position_gain: float = 1.5,
        lateral_gain: float = 2.0,
        heading_gain: float = 8.0,
    ) -> None:
        self.reference = reference
        self.speed_gain = float(speed_gain)
        self.position_gain = float(position_gain)
        self.lateral_gain = float(lateral_gain)
        self.heading_gain = float(heading_gain)

    def errors(self, vehicle: Any, t: float) -> tuple[float, float]:
        """Along-track and cross-track errors [m] of the ego's centre at ``t`` [s]."""
        r1, r2 = self.reference.position(t)
        v1, v2 = self.reference.velocity(t)
        course = math.atan2(v2, v1)
        c, s = math.cos(course), math.sin(course)
        e1, e2 = float(vehicle.position[0]) - r1, float(vehicle.position[1]) - r2
        return c * e1 + s * e2, -s * e1 + c * e2

    def command(self, vehicle: Any, t: float) -> tuple[float, float]:
        """(acceleration [m/s²], steering angle [rad]) for ``vehicle`` at ``t`` [s]."""
        v1, v2 = self.reference.velocity(t)
        e_lon, e_lat = self.errors(vehicle, t)
        speed = float(vehicle.speed)
        acceleration = self.speed_gain * (math.hypot(v1, v2) - speed) - self.position_gain * e_lon
        heading_wanted = math.atan2(v2, v1) - math.atan(self.lateral_gain * e_lat / max(speed, 1.0))
        rate = self.heading_gain * _wrap(heading_wanted - float(vehicle.heading))
        sin_beta = min(1.0, max(-1.0, rate * vehicle.LENGTH / (2.0 * max(speed, 1.0))))
        steering = math.atan(2.0 * math.tan(math.asin(sin_beta)))
        return acceleration, steering

    def action(
        self,
        vehicle: Any,
        t: float,
        acceleration_range: tuple[float, float],
        steering_range: tuple[float, float],
    ) -> np.ndarray:
        """The normalised ``ContinuousAction`` [throttle, steering] ∈ [−1, 1]² for the command."""
        acceleration, steering = self.command(vehicle, t)

        def normalise(value: float, bounds: tuple[float, float]) -> float:
            lo, hi = float(bounds[0]), float(bounds[1])
            return min(1.0, max(-1.0, 2.0 * (value - lo) / (hi - lo) - 1.0))

        return np.array(
            [normalise(acceleration, acceleration_range), normalise(steering, steering_range)],
            dtype=np.float32,
        )
