"""Surrounding vehicles and the ego's base class: placing, resizing, scripting.

Conventions: x1 (highway-env's x) is longitudinal, x2 (highway-env's y) is
lateral, lengths in metres, speeds in m/s, headings in radians.

highway-env 1.12 computes ``RoadObject.diagonal`` once, in ``__init__``,
from the class's ``LENGTH`` and ``WIDTH``, and uses it in the circle
pre-check of ``_is_colliding``; a vehicle resized afterwards without updating
it can overlap another one unnoticed. :func:`resize` sets all three.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
from highway_env.road.road import Road
from highway_env.vehicle.kinematics import Vehicle

from deltalane._core import VehicleMotion

__all__ = [
    "BEHAVIOURS",
    "ContactRecorder",
    "EgoVehicle",
    "PlainSnapshots",
    "OwnSpeed",
    "ScriptedVehicle",
    "ego_class",
    "make_vehicle",
    "resize",
]

TRACK_STEPS = 64
"""Steps of a :class:`ScriptedVehicle`'s positions asked for at once (an episode of the shipped
scenarios has 60); more are asked for when a longer episode needs them."""

BEHAVIOURS = ("scripted", "idm")
"""Behaviours of the surrounding vehicles: the scenario model exactly, or highway-env's IDM/MOBIL."""


def resize(vehicle: Vehicle, length: float, width: float) -> Vehicle:
    """Gives ``vehicle`` a footprint of ``length`` × ``width`` [m], diagonal included."""
    vehicle.LENGTH = float(length)
    vehicle.WIDTH = float(width)
    vehicle.diagonal = math.sqrt(vehicle.LENGTH**2 + vehicle.WIDTH**2)
    return vehicle


def take_impact(vehicle: Vehicle) -> None:
    """What ``Vehicle.step`` does with an impact predicted by highway-env's swept test — the
    vehicle is ``crashed`` — without its change of velocity: for vehicles whose motion is given."""
    if vehicle.impact is not None:
        vehicle.crashed = True
        vehicle.impact = None


class PlainSnapshots:
    """Mixin for vehicles whose constructor is not ``Vehicle``'s: highway-env keeps a vehicle's
    recent states (``history``, drawn with ``show_trajectories``) as ``create_from`` copies, made
    with ``Vehicle``'s constructor arguments; such vehicles are copied as plain ``Vehicle``s."""

    @classmethod
    def create_from(cls, vehicle: Vehicle) -> Vehicle:
        return Vehicle.create_from(vehicle)


class ContactRecorder:
    """Mixin that remembers the first object that crashed this vehicle.

    highway-env's ``handle_collisions`` sets ``crashed`` when two footprints
    intersect (``contact_kind = "intersecting"``) and otherwise an ``impact``
    when its swept test says they will intersect within the step, which
    ``Vehicle.step`` turns into ``crashed`` on the next step (``"predicted"``;
    that test is conservative and also fires for near misses of a few cm).
    ``contact`` is the other object. Only calls where this vehicle is
    ``self`` are seen, so a recording vehicle must come first in ``road.vehicles``.
    """

    contact: Any = None
    contact_kind: str | None = None

    def handle_collisions(self, other: Any, dt: float = 0) -> None:
        crashed, impact = self.crashed, self.impact is not None
        super().handle_collisions(other, dt)
        if self.contact is None:
            if self.crashed and not crashed:
                self.contact, self.contact_kind = other, "intersecting"
            elif self.impact is not None and not impact:
                self.contact, self.contact_kind = other, "predicted"


class OwnSpeed:
    """Mixin giving a vehicle without target speeds the attributes highway-env's
    ``TimeToCollision`` observation reads from the observer (``target_speeds``, ``speed_index``,
    ``index_to_speed`` and ``route``, as an ``MDPVehicle`` has them): three speeds
    :data:`SPEED_STEP` apart around its current one, which is the middle one, and no route."""

    speed_index = 1
    route = None

    @property
    def target_speeds(self) -> np.ndarray:
        return float(self.speed) + SPEED_STEP * np.array([-1.0, 0.0, 1.0])

    def index_to_speed(self, index: int) -> float:
        return float(self.target_speeds[index])


SPEED_STEP = 5.0
"""[m/s] Between the speeds :class:`OwnSpeed` offers (``MDPVehicle``'s default step)."""


class EgoVehicle(OwnSpeed, ContactRecorder, Vehicle):
    """The ego under ``controller`` tracking with ``ContinuousAction``: highway-env's kinematic
    bicycle, contacts recorded."""

    name = "ego"


@functools.cache
def _ego_subclass(base: type[Vehicle]) -> type[Vehicle]:
    return type(f"Ego{base.__name__}", (ContactRecorder, base), {"name": "ego"})


def ego_class(vehicle_class: Any) -> Any:
    """The ego's class for an action type's ``vehicle_class`` (a class, or a ``functools.partial``
    of one, as ``DiscreteMetaAction`` gives ``MDPVehicle`` with its target speeds): the same
    class with contacts recorded; :class:`EgoVehicle` for highway-env's plain ``Vehicle``."""
    if isinstance(vehicle_class, functools.partial):
        return functools.partial(ego_class(vehicle_class.func), *vehicle_class.args, **vehicle_class.keywords)
    if vehicle_class is Vehicle:
        return EgoVehicle
    return _ego_subclass(vehicle_class)


class ScriptedVehicle(PlainSnapshots, Vehicle):
    """A vehicle that moves exactly as the scenario model says.

    Its centre after the n-th step of ``dt`` is ``motion``'s (a
    ``deltalane._core.VehicleMotion``, the scenario's vehicle model for the
    sample): ``(x1(t0) + speed · (n · dt), x2(t0) + lateral_speed · (n · dt))``, heading 0
    (the model's box stays axis-aligned, also for a cut-in),
    whatever happens: ``act`` is ignored and a crash only sets ``crashed`` (as
    ``Vehicle.step`` does for an impact) without displacing or braking it. The
    steps' positions are asked for all at once (:data:`TRACK_STEPS` at a time).
    """

    def __init__(self, road: Road, motion: VehicleMotion) -> None:
        x1, x2 = motion.centre(motion.t0)
        super().__init__(road, [x1, x2], heading=0.0, speed=motion.speed)
        self.name = motion.name
        self.motion = motion
        self.moves_laterally = motion.lateral_speed != 0.0
        self.steps_taken = 0
        self._track: tuple[list[float], list[float]] = ([], [])
        self._track_dt: float | None = None

    def act(self, action: dict | str | None = None) -> None:
        """Scripted: no decisions."""

    def step(self, dt: float) -> None:
        """Moves to the model's centre after the n-th step of ``dt`` [s]."""
        take_impact(self)
        n = self.steps_taken = self.steps_taken + 1
        if n >= len(self._track[0]) or dt != self._track_dt:
            self._track, self._track_dt = self.motion.track(dt, n + TRACK_STEPS), dt
        self.position = np.array([self._track[0][n], self._track[1][n]])
        self.heading = 0.0
        self.on_state_update()

    def on_state_update(self) -> None:
        """highway-env's update after a move; its search for the closest lane only for a vehicle
        that moves across lanes: the others keep the lane they were placed in (``x2`` constant,
        every lane one straight segment), found once by ``RoadObject.__init__``."""
        if self.moves_laterally and self.road is not None:
            self.lane_index = self.road.network.get_closest_lane_index(self.position, self.heading)
            self.lane = self.road.network.get_lane(self.lane_index)
        if self.road is not None and self.road.record_history:
            self.history.appendleft(self.create_from(self))


def make_vehicle(
    road: Road, spec: dict[str, Any], behaviour: str, idm_class: type[Vehicle], motion: VehicleMotion
) -> Vehicle:
    """A surrounding vehicle from one entry of ``Scenario.sample()["vehicles"]`` and its model motion.

    ``spec`` holds ``name``, ``x1``, ``x2`` (centre at t0 [m]), ``speed``
    [m/s], ``length`` and ``width`` [m]; ``motion`` is
    ``Scenario.vehicle_motion`` of the same vehicle and sample. ``behaviour`` is
    ``scripted`` (:class:`ScriptedVehicle`, driven by ``motion``) or ``idm``
    (``idm_class``, highway-env's ``IDMVehicle`` by default, with the sampled
    speed as initial and target speed).
    """
    x1, x2, speed = float(spec["x1"]), float(spec["x2"]), float(spec["speed"])
    if behaviour == "scripted":
        vehicle: Vehicle = ScriptedVehicle(road, motion)
    elif behaviour == "idm":
        vehicle = idm_class(road, [x1, x2], heading=0.0, speed=speed, target_speed=speed)
        vehicle.name = spec["name"]
    else:
        raise ValueError(f"unknown behaviour {behaviour!r}")
    return resize(vehicle, spec["length"], spec["width"])
