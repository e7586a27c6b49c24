"""The plan controller: highway-env's kinematic bicycle driven along a look-ahead reference.

highway-env 1.12's ``Vehicle.step`` moves the centre by ``v·dt·(cos(h+β), sin(h+β))``
with ``β = atan(tan(δ)/2)``, then turns the heading by ``v sin β/(L/2)·dt`` and changes the
speed by ``a·dt``. So within one step the **course** ``h + β`` is set directly by the
steering angle δ, and only the speed lags (by the acceleration limit). The controller
therefore inverts the model one step at a time:

* **course**: the lateral velocity ``v sin(h+β)`` that brings the centre's x2 to the
  look-ahead reference's at the step's end, with a decay ``lateral_gain`` on the present
  error; β is clipped to the steering range and so that the next heading keeps
  ``|h| ≤ heading_max`` (the bound the vehicle obstacles' containment assumes);
* **speed**: feedforward of the look-ahead reference's change of speed plus proportional
  feedback on the speed (``speed_gain``) and on the along-track error
  (``position_gain``), clipped to the acceleration range.

A plan is piecewise linear: its velocity jumps at the knots (eq. (6)), which no bounded
acceleration follows. The look-ahead reference (:class:`Blended`) replaces each kink
``Δv`` at ``t_i`` by a constant acceleration ``blend_acceleration`` over ``[t_i − τ_i,
t_i + τ_i]``, ``τ_i = |Δv|/(2·blend_acceleration)``: the ego starts to change speed
before the knot. The blended path leaves the plan by at most ``|Δv|²/(8·blend_acceleration)``
at the knot (0.18 m for the 2.7 m/s steps of the highway plans at 5 m/s²), which is the
least any motion with that acceleration can achieve; the trace measures the error
against the plan itself, never against the blend.
"""

from __future__ import annotations

import math
from typing import Any, Protocol

import numpy as np

__all__ = ["Blended", "PlanController"]


class _Reference(Protocol):
    def position(self, t: float) -> tuple[float, float]: ...
    def velocity(self, t: float) -> tuple[float, float]: ...


class Blended:
    """A reference whose velocity kinks are blended by constant accelerations (LSPB).

    With the reference's pieces ``r(t) = w_0 + v_0 (t − t_0) + Σ_i Δv_i (t − t_i)_+`` (a plan,
    whose ``plan`` attribute gives knots and waypoints), each ramp ``(t − t_i)_+`` becomes
    ``(t − t_i + τ_i)²/(4τ_i)`` on ``|t − t_i| ≤ τ_i``; a reference without a plan (lane
    keeping, a self-driving ego) is kept as it is.
    """

    def __init__(self, reference: _Reference, acceleration: float) -> None:
        self.reference = reference
        self.kinks: list[tuple[float, float, float, float]] = []  # (t_i, τ_i, Δv1, Δv2)
        plan = getattr(reference, "plan", None)
        if plan is None or not acceleration > 0:
            return
        times = [float(t) for t in plan.knot_times]
        points = [(float(a), float(b)) for a, b in plan.waypoints]
        v = [
            (
                (points[i + 1][0] - points[i][0]) / (times[i + 1] - times[i]),
                (points[i + 1][1] - points[i][1]) / (times[i + 1] - times[i]),
            )
            for i in range(len(times) - 1)
        ]
        for i in range(1, len(v)):
            d1, d2 = v[i][0] - v[i - 1][0], v[i][1] - v[i - 1][1]
            size = math.hypot(d1, d2)
            if size > 0.0:
                self.kinks.append((times[i], size / (2.0 * acceleration), d1, d2))

    def state(self, t: float) -> tuple[float, float, float, float]:
        """(x1, x2 [m], v1, v2 [m/s]) of the blended reference at ``t`` [s]."""
        x1, x2 = self.reference.position(t)
        v1, v2 = self.reference.velocity(t)
        for ti, tau, d1, d2 in self.kinks:
            s = t - ti
            if -tau < s < tau:
                ramp, slope = (s + tau) ** 2 / (4.0 * tau), (s + tau) / (2.0 * tau)
                dr, dv = ramp - max(s, 0.0), slope - (1.0 if s >= 0.0 else 0.0)
                x1, x2, v1, v2 = x1 + d1 * dr, x2 + d2 * dr, v1 + d1 * dv, v2 + d2 * dv
        return x1, x2, v1, v2


def _clip(value: float, lo: float, hi: float) -> float:
    return min(hi, max(lo, value))


def _sqrt_shaped(error: float, gain: float, acceleration: float) -> float:
    """The speed [m/s] that closes a position ``error`` [m]: ``gain·error`` near zero and, beyond
    ``acceleration/gain²``, the speed from which ``acceleration`` stops exactly at zero error
    (``√(2·acceleration·(|e| − acceleration/(2·gain²)))``, continuous with the linear part)."""
    size = abs(error)
    linear = acceleration / gain**2
    if size <= linear:
        return gain * error
    return math.copysign(math.sqrt(2.0 * acceleration * (size - 0.5 * linear)), error)


class PlanController:
    """Commands (acceleration, steering) that make highway-env's bicycle follow ``reference``.

    See the module docstring for the law. ``dt`` [s] is the simulation step; ``heading_max``
    [rad] the ego's heading bound (the scenario's ``[ego] heading_max``). Gains in SI:
    ``speed_gain`` [1/s], ``position_gain`` [1/s²], ``lateral_gain`` [1/s] (the share of
    the cross-track error removed per second), ``blend_acceleration`` [m/s²] (the look-ahead
    blends; keep it below the acceleration range, which the feedback also needs).
    Setting :attr:`reference` (the run-out's lane keeping, a new plan) makes its blends anew.
    """

    def __init__(
        self,
        reference: _Reference,
        dt: float = 1.0 / 15.0,
        heading_max: float = math.pi / 2,
        speed_gain: float = 8.0,
        position_gain: float = 4.0,
        lateral_gain: float = 5.0,
        blend_acceleration: float = 4.5,
        recovery_acceleration: float = 4.5,
    ) -> None:
        self.dt = float(dt)
        self.heading_max = float(heading_max)
        self.speed_gain = float(speed_gain)
        self.position_gain = float(position_gain)
        self.lateral_gain = float(lateral_gain)
        self.blend_acceleration = float(blend_acceleration)
        self.recovery_acceleration = float(recovery_acceleration)
        self.reference = reference

    @property
    def reference(self) -> _Reference:
        """The trajectory followed (the plan's, whose error the trace records)."""
        return self._reference

    @reference.setter
    def reference(self, reference: _Reference) -> None:
        self._reference = reference
        self.preview = Blended(reference, self.blend_acceleration)

    def errors(self, vehicle: Any, t: float) -> tuple[float, float]:
        """Along-track and cross-track errors [m] of the ego's centre from the plan at ``t`` [s]
        (along and across the plan's velocity there)."""
        r1, r2 = self.reference.position(t)
        v1, v2 = self.reference.velocity(t)
        course = math.atan2(v2, v1)
        c, s = math.cos(course), math.sin(course)
        e1, e2 = float(vehicle.position[0]) - r1, float(vehicle.position[1]) - r2
        return c * e1 + s * e2, -s * e1 + c * e2

    def command(
        self,
        vehicle: Any,
        t: float,
        acceleration_range: tuple[float, float] = (-5.0, 5.0),
        steering_range: tuple[float, float] = (-math.pi / 4, math.pi / 4),
    ) -> tuple[float, float]:
        """(acceleration [m/s²], steering angle [rad]) for ``vehicle`` at ``t`` [s], within the ranges."""
        dt, half_length = self.dt, vehicle.LENGTH / 2.0
        x1, x2 = float(vehicle.position[0]), float(vehicle.position[1])
        heading, speed = float(vehicle.heading), float(vehicle.speed)
        p1, p2, w1, w2 = self.preview.state(t)
        q1, q2, _, _ = self.preview.state(t + dt)
        # Course: reach the blended x2 at t + dt, less the share of the present error kept.
        keep = math.exp(-self.lateral_gain * dt)
        lateral = (q2 - p2) / dt + (1.0 - keep) * (p2 - x2) / dt
        moving = max(abs(speed), 1e-3)
        course = math.asin(_clip(lateral / moving, -0.99, 0.99))
        beta_max = math.atan(0.5 * math.tan(max(abs(steering_range[0]), abs(steering_range[1]))))
        beta = _clip(course - heading, -beta_max, beta_max)
        # … and the next heading within ±heading_max.
        turn = speed / half_length * dt
        if turn > 0.0:
            lo = (-self.heading_max - heading) / turn
            hi = (self.heading_max - heading) / turn
            sin_beta = _clip(math.sin(beta), max(lo, -1.0), min(hi, 1.0)) if lo <= hi else 0.0
            beta = math.asin(_clip(sin_beta, -1.0, 1.0))
        steering = _clip(math.atan(2.0 * math.tan(beta)), *sorted(steering_range))
        # Speed: the position moves with the present speed, so the speed of the step after
        # this one should be the blended one half a step later.
        s_now = math.hypot(*self.preview.state(t + 0.5 * dt)[2:])
        s_next = math.hypot(*self.preview.state(t + 1.5 * dt)[2:])
        norm = math.hypot(w1, w2)
        along = ((p1 - x1) * w1 + (p2 - x2) * w2) / norm if norm > 0.0 else 0.0
        lo, hi = sorted(acceleration_range)
        wanted = s_now + _sqrt_shaped(along, self.position_gain, self.recovery_acceleration)
        acceleration = (s_next - s_now) / dt + self.speed_gain * (wanted - speed)
        return _clip(acceleration, lo, hi), steering

    def action(
        self,
        vehicle: Any,
        t: float,
        acceleration_range: tuple[float, float],
        steering_range: tuple[float, float],
    ) -> np.ndarray:
        """The normalised ``ContinuousAction`` [throttle, steering] ∈ [−1, 1]² for the command."""
        acceleration, steering = self.command(vehicle, t, acceleration_range, steering_range)

        def normalise(value: float, bounds: tuple[float, float]) -> float:
            lo, hi = float(bounds[0]), float(bounds[1])
            return min(1.0, max(-1.0, 2.0 * (value - lo) / (hi - lo) - 1.0))

        return np.array(
            [normalise(acceleration, acceleration_range), normalise(steering, steering_range)],
            dtype=np.float32,
        )
