"""The ``mobil`` baseline: highway-env's own IDM/MOBIL driver as the ego, in the same loop.

What a highway-env user would use today instead of a planner: the ego is a
highway-env ``IDMVehicle`` (IDM longitudinally, MOBIL lane changes) routed to
the scenario's goal lane, with the scenario's initial speed as its target
speed [m/s]. MOBIL moves into the goal lane once the lane change imposes at
most ``LANE_CHANGE_MAX_BRAKING_IMPOSED`` (2 m/s²) of braking on the new
follower and on the ego itself, re-deciding every ``LANE_CHANGE_DELAY`` (1 s).
It sees the true (sampled) vehicles, not the distribution: it is a reactive
driver, not a plan made at t0; nothing bounds its risk.

Two deviations from a stock ``IDMVehicle``: contacts are recorded (as for the
other egos), and the ego's own target speed is not clipped to the lane's
``speed_limit`` (the lanes of :func:`deltalane.sim.env.lane_network` keep
highway-env's default of 20 m/s, below the highway scenario's 25 m/s). MOBIL
predicts the other vehicles with IDM from their ``target_speed``; scripted
vehicles get their own constant speed as one (without one, IDM would assume
they want to stop, and MOBIL would never find a lane change safe).

:class:`MobilLaneChangeEnv` is :class:`~deltalane.sim.env.LaneChangeEnv` with
that ego; :func:`run_mobil_episode` plays one episode and returns the same dict
as :func:`deltalane.sim.run_episode`, through the same
:func:`~deltalane.sim.play.play_episode`.
"""

from __future__ import annotations

from os import PathLike
from typing import Any

from highway_env import utils
from highway_env.vehicle.behavior import IDMVehicle

from deltalane._core import Scenario
from deltalane.planning import as_scenario
from deltalane.sim.env import LaneChangeEnv
from deltalane.sim.play import play_episode
from deltalane.sim.tracking import ONLINE, SelfDriven
from deltalane.sim.vehicles import ContactRecorder, OwnSpeed, resize

__all__ = [
    "MOBIL",
    "Mobil",
    "MOBIL_STATUS",
    "MobilEgo",
    "MobilLaneChangeEnv",
    "run_mobil_episode",
]

MOBIL = "mobil"
"""The baseline's planner name."""

MOBIL_STATUS = ONLINE
"""Its ``plan_status``: no plan is made at t0, MOBIL decides while driving."""


class MobilEgo(OwnSpeed, ContactRecorder, IDMVehicle):
    """highway-env's IDM/MOBIL vehicle as the ego (contacts recorded, no lane speed limit for itself,
    the attributes of the TimeToCollision observation)."""

    name = "ego"

    def acceleration(
        self, ego_vehicle: Any = None, front_vehicle: Any = None, rear_vehicle: Any = None
    ) -> float:
        """IDM acceleration [m/s²]; for the ego itself without clipping its target speed to the lane's."""
        if ego_vehicle is not self:
            return super().acceleration(ego_vehicle, front_vehicle, rear_vehicle)
        ratio = max(self.speed, 0.0) / abs(utils.not_zero(self.target_speed))
        a = self.COMFORT_ACC_MAX * (1.0 - ratio**self.DELTA)
        if front_vehicle:
            gap = self.desired_gap(self, front_vehicle) / utils.not_zero(self.lane_distance_to(front_vehicle))
            a -= self.COMFORT_ACC_MAX * gap**2
        return float(a)


class MobilLaneChangeEnv(LaneChangeEnv):
    """:class:`LaneChangeEnv` whose ego is a :class:`MobilEgo` (no plan; ``tracking`` does not apply).

    :param scenario: a loaded scenario or the path of its TOML file.
    :param vehicles: ``"scripted"`` or ``"idm"`` surrounding vehicles.
    :param config: further :class:`LaneChangeEnv` configuration.
    """

    def __init__(
        self,
        scenario: Scenario | str | PathLike[str],
        vehicles: str | None = None,
        config: dict | None = None,
        render_mode: str | None = None,
    ) -> None:
        super().__init__(
            scenario, plan=None, vehicles=vehicles, tracking="ideal", config=config, render_mode=render_mode
        )

    NO_ACTION = "the mobil ego drives itself and takes no action; step(None)"

    def episode_labels(self) -> dict[str, Any]:
        return {
            "tracking": MOBIL,
            "planner": MOBIL,
            "plan_status": MOBIL_STATUS,
            "plan_length": None,
            "planning_time": None,
        }

    def _reset(self) -> None:
        super()._reset()  # builds the road, the sampled vehicles and a lane-keeping ego …
        sc = self.scenario
        ego_spec = sc.ego()
        lane = sc.goal_lane()  # the goal lane, or the lane of a point goal (the env has a road)
        ego = MobilEgo(
            self.road, list(sc.start), heading=0.0, speed=ego_spec["speed"], target_speed=ego_spec["speed"]
        )
        ego.route = [("0", "1", lane)]
        resize(ego, ego_spec["length"], ego_spec["width"])
        index = self.road.vehicles.index(self.vehicle)  # … whose place (first: contacts) MOBIL takes
        self.road.vehicles[index] = ego
        self.vehicle = ego
        for other in self.others:  # MOBIL reads a vehicle's wish from target_speed (0 if absent) …
            if getattr(other, "target_speed", None) is None:
                other.target_speed = float(other.speed)  # … and a scripted vehicle keeps its speed
        self.fallback_reason = None
        self.reference = SelfDriven(ego)
        self.start_trace()


class Mobil:
    """The ``mobil`` baseline as a plugin (:mod:`deltalane.plugins`): an ego that drives itself."""

    name = MOBIL

    def make_env(self, scenario: Scenario, vehicles: str) -> MobilLaneChangeEnv:
        return MobilLaneChangeEnv(scenario, vehicles=vehicles)


def run_mobil_episode(
    scenario: Scenario | str | PathLike[str],
    seed: int,
    k: int,
    vehicles: str = "scripted",
    config: dict | None = None,
) -> dict[str, Any]:
    """Sample ``k`` of ``seed`` with the MOBIL ego; the dict of :func:`deltalane.sim.run_episode`.

    ``planner`` is ``"mobil"``, ``plan_status`` ``"Online"``, ``tracking``
    ``"mobil"``; ``plan_length`` and ``planning_time`` are None (no plan).
    """
    env = MobilLaneChangeEnv(as_scenario(scenario), vehicles=vehicles, config=config)
    try:
        return play_episode(env, seed, k)
    finally:
        env.close()
