"""``LaneChangeEnv``: a scenario's highway, sampled vehicles and a planned ego in highway-env.

One gymnasium step is one highway-env simulation step (``simulation_frequency
== policy_frequency``, 15 Hz by default) so nothing happens unseen; the
episode lasts the scenario's horizon ``tf − t0`` [s]. ``reset(seed=s,
options={"sample": k})`` places the surrounding vehicles of sample k of seed s
(``Scenario.sample``, the validator's counter-based draw) and puts the sampled
η into ``info``. The ego follows the plan given at construction — the
environment never plans — with ``ideal`` or ``controller`` tracking, or keeps
its lane at constant speed when the plan must not be followed.

Without a ``scenario`` the environment plays the default one
(``scenarios/highway_lane_change.toml``, built into the package), so
``gymnasium.make("deltalane/LaneChange-v0")`` works as highway-env's
environments do. ``tracking`` defaults to ``ideal`` with a plan and to
``controller`` without one.

Actions: under ``ideal`` tracking the ego is set on its plan and ``step``
takes no action (``step(None)``; any other action is a ``DeltalaneError``,
never silently ignored). Under ``controller`` tracking the ego is made with
the vehicle class of the configured action type, as highway-env's own
environments make it: a kinematic bicycle (``Vehicle``) for
``ContinuousAction`` (throttle, steering ∈ [−1, 1], the default) and
``DiscreteAction``, an ``MDPVehicle`` for ``DiscreteMetaAction`` (its
``LANE_LEFT``, ``IDLE``, ``FASTER``, … meta-actions). ``step(None)`` then lets
the built-in plan controller drive, which needs ``ContinuousAction``; any
other action drives the ego directly. Every ego has ``target_speeds`` and
``speed_index``, so highway-env's ``TimeToCollision`` observation works for
all of them (a plan-driven ego offers its own speed and 5 m/s either side).

An ego whose centre leaves the road (outside the outer lanes' edges, or
beyond the road's ends) is *off road*: ``info["off_road"]`` is True from that
step on, ``info["off_road_time"]`` [s] is its first time, and the episode
terminates (``terminate_off_road``, default True).

``info`` holds, at every step: ``t`` [s], ``step``, ``seed``, ``sample``,
``eta``, ``fallback`` (and its reason), ``crashed`` (highway-env's flag for
the ego), ``collision_time`` [s], ``collision_vehicle`` and ``collision_kind``
(``intersecting`` or ``predicted`` by highway-env's swept test) of its first crash,
``ego`` (state, reference position, tracking error [m]), ``vehicles`` (state,
size, footprint overlap, clearance [m], model containment, per vehicle),
``off_road`` and ``off_road_time``,
``inside`` (obstacles whose model set contains the ego's centre) and
``violations`` (vehicles overlapped while the model says outside): the
current step of :attr:`LaneChangeEnv.trace`, the episode's
``deltalane._core.EpisodeTrace``, which records every step since ``reset``.
"""

from __future__ import annotations

import inspect
import math
from os import PathLike
from typing import Any

import gymnasium as gym
import numpy as np
from highway_env import utils
from highway_env.envs.common.abstract import AbstractEnv
from highway_env.envs.common.action import ContinuousAction, action_factory
from highway_env.road.lane import LineType, StraightLane
from highway_env.road.road import Road, RoadNetwork

from deltalane._core import DeltalaneError, EpisodeTrace, Plan, Scenario, planners
from deltalane._core import Road as ScenarioRoad
from deltalane.planning import as_scenario, default_scenario
from deltalane.sim.observation import SceneObservation
from deltalane.sim.replan import REPLAN_TIME_LIMIT_S, Replanner, check_replan_every
from deltalane.sim.tracking import (
    TRACKINGS,
    LaneKeeping,
    PlanController,
    PlannedEgo,
    PlanReference,
    fallback_reason,
)
from deltalane.sim.vehicles import BEHAVIOURS, ego_class, make_vehicle, resize

__all__ = ["LaneChangeEnv", "lane_network"]


_GAINS = frozenset(inspect.signature(PlanController).parameters) - {"reference", "dt", "heading_max"}
"""The gains ``config["controller"]`` may set (the parameters of :class:`PlanController`)."""


def lane_network(road: ScenarioRoad, start: float) -> RoadNetwork:
    """The scenario's straight lanes from x1 = ``start`` [m], ``road.length`` [m] long; lane k
    centred on ``road.lane_centre(k)`` (x2 = k·lane_width)."""
    net = RoadNetwork()
    lanes, length, width = road.lanes, road.length, road.lane_width
    for k in range(lanes):
        line_types = (
            LineType.CONTINUOUS_LINE if k == 0 else LineType.STRIPED,
            LineType.CONTINUOUS_LINE if k == lanes - 1 else LineType.NONE,
        )
        y = road.lane_centre(k)
        lane = StraightLane([start, y], [start + length, y], width=width, line_types=line_types)
        net.add_lane("0", "1", lane)
    return net


def _choice(name: str, value: Any, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        expected = ", ".join(repr(a) for a in allowed)
        raise DeltalaneError(f"{name}={value!r}: expected one of {expected}")
    return value


def _index(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 0:
        raise DeltalaneError(f"{name}={value!r}: expected a non-negative integer")
    return int(value)


class LaneChangeEnv(AbstractEnv):
    """A highway-env ``AbstractEnv`` playing one sampled episode of a deltalane scenario.

    :param scenario: a loaded :class:`deltalane.Scenario` or the path of its TOML file (needs
        ``[road]``); None: the default scenario (``deltalane.planning.default_scenario``).
    :param plan: the ego's plan (``deltalane.plan``), or None: the ego keeps its lane.
    :param vehicles: ``"scripted"`` or ``"idm"`` (see ``default_config``); None keeps the config's.
    :param tracking: ``"ideal"`` or ``"controller"``; None keeps the config's, and when that is None
        too: ``ideal`` with a plan, ``controller`` without one.
    :param config: highway-env configuration overrides.
    :param render_mode: ``None``, ``"human"`` or ``"rgb_array"``.
    """

    def __init__(
        self,
        scenario: Scenario | str | PathLike[str] | None = None,
        plan: Plan | None = None,
        vehicles: str | None = None,
        tracking: str | None = None,
        config: dict | None = None,
        render_mode: str | None = None,
    ) -> None:
        self.scenario = default_scenario() if scenario is None else as_scenario(scenario)
        road = self.scenario.road()
        if road is None:
            raise DeltalaneError(f"scenario {self.scenario.name!r}: the highway-env loop needs a [road]")
        ego = self.scenario.ego()
        if not (ego["length"] > 0 and ego["width"] > 0):
            raise DeltalaneError(
                f"scenario {self.scenario.name!r}: ego.length/width = {ego['length']}/{ego['width']}: "
                "the highway-env loop needs a positive ego footprint [m]"
            )
        if plan is not None and not isinstance(plan, Plan):
            raise DeltalaneError(f"plan={plan!r}: expected a deltalane.Plan or None")
        self.plan = plan
        self._road_spec, self._ego_spec = road, ego  # the scenario's, fixed: read once
        self._idm_classes: dict[str, type] = {}
        self._plan_reference: PlanReference | None = None  # made on first use, reused by every episode
        self.replanner: Replanner | None = None  # with replanning: made on first use, begun per episode
        self._t0 = self.scenario.t0
        self._seed = 0
        self._sample: int | None = None
        obstacles = self.scenario.obstacles()
        self.param_names = [p["name"] for p in self.scenario.params()]
        self.vehicle_count = sum(1 for o in obstacles if o.get("kind") == "vehicle")
        self.others: list = []
        merged = dict(config or {})
        if vehicles is not None:
            merged["vehicles"] = vehicles
        if tracking is not None:
            merged["tracking"] = tracking
        if merged.get("tracking") is None:
            merged["tracking"] = "ideal" if plan is not None else "controller"
        super().__init__(merged, render_mode)  # resets once (seed 0, sample 0) …
        self._sample = None  # … so that a first reset() without a seed is sample 0 again

    @classmethod
    def default_config(cls) -> dict:
        config = super().default_config()
        config.update(
            {
                "observation": {
                    "type": "Scene",  # SceneObservation: ego + vehicles, absolute SI kinematics and sizes
                },
                "action": {
                    "type": "ContinuousAction",  # [throttle, steering] in [-1, 1]
                    "acceleration_range": [-5.0, 5.0],  # [m/s²] mapped from throttle [-1, 1]
                    "steering_range": [-math.pi / 4, math.pi / 4],  # [rad] mapped from steering [-1, 1]
                },
                "simulation_frequency": 15,  # [Hz] simulation steps per second
                "policy_frequency": 15,  # [Hz] must equal simulation_frequency: one simulation step per step
                "duration": None,  # [s] episode length; None: the scenario horizon tf − t0
                "vehicles": "scripted",  # surrounding vehicles: "scripted" (the scenario model) or "idm"
                "tracking": None,  # ego: "ideal" (set on the plan), "controller" (actions); None: __init__
                "other_vehicles_type": "highway_env.vehicle.behavior.IDMVehicle",  # class for "idm"
                "road_start": -100.0,  # [m] x1 where the lanes begin (they are the road's length long)
                "controller": {
                    "speed_gain": 8.0,  # [1/s] acceleration per m/s of speed error
                    "position_gain": 4.0,  # [1/s] speed per m of along-track error (near 0)
                    "recovery_acceleration": 4.5,  # [m/s²] the along-track error closes at most at this
                    "lateral_gain": 5.0,  # [1/s] share of the cross-track error removed per second
                    "blend_acceleration": 4.5,  # [m/s²] look-ahead blends of the plan's velocity kinks
                },
                "baselines_need_certificate": False,  # [bool] also fall back for uncertified mean/grid plans
                "replan_every": None,  # [s] replanning period (deltalane.sim.replan); None: the scenario's
                "replan_time_limit": REPLAN_TIME_LIMIT_S,  # [s] wall-clock budget of one replan
                "terminate_on_crash": False,  # [bool] end at the ego's first crash (default: whole horizon)
                "terminate_off_road": True,  # [bool] end when the ego's centre leaves the road
                "collision_reward": -1.0,  # [-] reward of a step where the ego is crashed (0 otherwise)
                "screen_width": 1200,  # [px]
                "screen_height": 200,  # [px]
                "centering_position": [0.3, 0.5],  # [-] ego position on screen, fractions of its size
                "scaling": 5.5,  # [px/m]
                "show_trajectories": False,  # [bool] draw the vehicles' recent positions
                "render_agent": True,  # [bool] draw the ego
                "offscreen_rendering": None,  # [bool] None: offscreen unless render_mode == "human"
                "manual_control": False,  # [bool] drive the ego with the keyboard
                "real_time_rendering": False,  # [bool] render at wall-clock speed
                "neighbour_vehicles_connected_lanes": False,  # [bool] highway-env ≥ 1.12 neighbour search
            }
        )
        return config

    def define_spaces(self) -> None:
        """highway-env's spaces, with ``{"type": "Scene"}`` for :class:`SceneObservation`.

        highway-env calls this at every ``reset``; the spaces are remade only
        when the observation or action configuration has changed since.
        """
        key = repr((self.config["observation"], self.config["action"]))
        if key == getattr(self, "_spaces_key", None):
            return
        self._spaces_key = key
        if self.config["observation"].get("type") != "Scene":
            super().define_spaces()
            return
        self.observation_type = SceneObservation(self, **self.config["observation"])
        self.action_type = action_factory(self, self.config["action"])
        self.observation_space = self.observation_type.space()
        self.action_space = self.action_type.space()

    # --- episode --------------------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[Any, dict]:
        """Sample ``options["sample"]`` (default 0) of ``seed``; no seed: the next sample of the last seed."""
        self._choose_sample(seed, options)
        return super().reset(seed=seed, options=options)

    def begin(self, seed: int, sample: int) -> None:
        """Starts sample ``sample`` of ``seed`` as ``reset(seed=seed, options={"sample": sample})``
        does — the same seeding, road, vehicles and first step of :attr:`trace` — without the
        observation, ``info`` and action sample that only gymnasium users read; for loops that read
        the trace (:func:`deltalane.sim.play.play`), like :meth:`advance` for ``step``."""
        self._choose_sample(seed, {"sample": sample})
        gym.Env.reset(self, seed=seed)  # the seeding of AbstractEnv.reset …
        self.update_metadata()
        self.define_spaces()
        self.time = self.steps = 0
        self.done = False
        self._reset()  # … and its scene; its observation and info are left out
        self.road.neighbour_vehicles_connected_lanes = self.config["neighbour_vehicles_connected_lanes"]
        self.define_spaces()

    def _choose_sample(self, seed: int | None, options: dict | None) -> None:
        if seed is not None:
            self._seed = _index("seed", seed)
            self._sample = 0
        else:
            self._sample = 0 if self._sample is None else self._sample + 1
        if options and "sample" in options:
            self._sample = _index('options["sample"]', options["sample"])

    @property
    def t(self) -> float:
        """The simulated time [s]: ``t0 + steps / simulation_frequency``."""
        return self._t0 + self.steps * self.dt

    def _check_config(self) -> None:
        _choice("vehicles", self.config["vehicles"], BEHAVIOURS)
        _choice("tracking", self.config["tracking"], TRACKINGS)
        sim, policy = self.config["simulation_frequency"], self.config["policy_frequency"]
        if not (isinstance(sim, int) and sim > 0 and policy == sim):
            raise DeltalaneError(
                f"simulation_frequency={sim!r}, policy_frequency={policy!r}: "
                "expected equal positive integers [Hz] (one simulation step per environment step)"
            )
        duration = self.config["duration"]
        if duration is not None and not duration > 0:
            raise DeltalaneError(f"duration={duration!r}: expected a positive time [s] or None")
        unknown = set(self.config["controller"]) - _GAINS
        if unknown:
            raise DeltalaneError(
                f"controller: unknown gains {sorted(unknown)}; expected some of {sorted(_GAINS)}"
            )

    def _reset(self) -> None:
        self._check_config()
        sc, cfg = self.scenario, self.config
        self.dt = 1.0 / cfg["simulation_frequency"]
        duration = cfg["duration"] if cfg["duration"] is not None else sc.tf - sc.t0
        self.n_steps = max(1, round(duration * cfg["simulation_frequency"]))
        # read once per episode, not at every step
        self._controller_tracking = cfg["tracking"] == "controller"
        self._manual_control = bool(cfg["manual_control"])
        self._terminate_on_crash = bool(cfg["terminate_on_crash"])
        self._terminate_off_road = bool(cfg["terminate_off_road"])
        draw = sc.sample(self._seed, self._sample)
        self.eta = {name: float(v) for name, v in draw["eta"].items()}
        road = self._road_spec
        start = float(cfg["road_start"])
        # Off the road: beyond its ends, or beyond its lateral edges (the road's own rule).
        self._road_box = (start, start + road.length, *road.edges)
        self.off_road_time: float | None = None
        self.road = Road(
            network=lane_network(road, cfg["road_start"]),
            np_random=self.np_random,
            record_history=cfg["show_trajectories"],
        )
        ego = self._ego_spec
        self.fallback_reason = fallback_reason(self.plan, cfg["baselines_need_certificate"])
        if self.fallback_reason is None:
            if self._plan_reference is None:
                self._plan_reference = PlanReference(self.plan)
            self.reference = self._plan_reference
        else:
            self.reference = LaneKeeping(tuple(sc.start), ego["speed"], sc.t0)
        self.controller = PlanController(
            self.reference, dt=self.dt, heading_max=ego["heading_max"], **cfg["controller"]
        )
        self._begin_replanner()
        if cfg["tracking"] == "ideal":
            vehicle = PlannedEgo(self.road, self.reference, sc.t0)
        else:
            vehicle = ego_class(self.action_type.vehicle_class)(
                self.road, list(sc.start), heading=0.0, speed=ego["speed"]
            )
        resize(vehicle, ego["length"], ego["width"])
        self.road.vehicles.append(vehicle)  # first: its contacts are recorded (ContactRecorder)
        self.vehicle = vehicle
        type_path = cfg["other_vehicles_type"]
        if type_path not in self._idm_classes:
            self._idm_classes[type_path] = utils.class_from_path(type_path)
        idm_class = self._idm_classes[type_path]
        eta = [self.eta[name] for name in self.param_names]
        self.others = [
            make_vehicle(self.road, v, cfg["vehicles"], idm_class, sc.vehicle_motion(j, eta))
            for j, v in enumerate(draw["vehicles"])
        ]
        self.road.vehicles.extend(self.others)
        self.collision_time: float | None = None
        self.collision_vehicle: str | None = None
        self.collision_kind: str | None = None
        self.start_trace()

    def _begin_replanner(self) -> None:
        """With a replanning period (``replan_every``, else the scenario's) and a plan of a built-in
        planner, the episode's :class:`~deltalane.sim.replan.Replanner` (made once, begun here)."""
        cfg, plan = self.config, self.plan
        every = cfg["replan_every"] if cfg["replan_every"] is not None else self.scenario.replan_every
        if every is None or plan is None or plan.planner not in planners():
            self.replanner = None
            return
        every = check_replan_every("replan_every", every)
        if self.replanner is None or self.replanner.every != every:
            self.replanner = Replanner(
                self.scenario,
                plan.planner,
                plan.delta,
                every,
                cfg["baselines_need_certificate"],
                cfg["replan_time_limit"],
            )
        self.replanner.begin(self._seed, self._sample or 0)

    def start_trace(self) -> None:
        """A new :attr:`trace` for the episode's ego and vehicles (their sizes are fixed), with the
        step at t0 recorded; ``_reset`` calls it, and again whoever replaces the ego after it."""
        self._ego = self.vehicle
        self.trace = EpisodeTrace(
            self.scenario,
            [self.eta[name] for name in self.param_names],
            (self._ego.LENGTH, self._ego.WIDTH),
            [(v.LENGTH, v.WIDTH) for v in self.others],
        )
        self._record()

    def _record(self) -> None:
        """Measures the current step into :attr:`trace` (``deltalane._core.EpisodeTrace``: footprint
        overlap and clearance, model containment, the reference and the tracking error)."""
        t, ego = self._t0 + self.steps * self.dt, self._ego
        x, y = ego.position.tolist()
        self.trace.record(
            t,
            (x, y, ego.heading, ego.speed, ego.crashed),
            self.reference.position(t),
            [(*v.position.tolist(), v.heading, v.speed, v.crashed) for v in self.others],
        )

    def _simulate(self, action: Any = None) -> None:
        """One simulation step: the tracker's (or the given) action, highway-env's act and step."""
        ego = self._ego
        if action is None and self._controller_tracking:
            if not isinstance(self.action_type, ContinuousAction):
                raise DeltalaneError(
                    f"step(None): the plan controller drives with ContinuousAction, not "
                    f"{type(self.action_type).__name__}: give an action of the action space"
                )
            cfg = self.config["action"]
            action = self.controller.action(ego, self.t, cfg["acceleration_range"], cfg["steering_range"])
        if action is not None and not self._manual_control:
            self.action_type.act(action)
        self.road.act()
        self.road.step(self.dt)
        self.steps += 1
        if ego.crashed and self.collision_time is None:
            self.collision_time = self.t
            contact = ego.contact
            self.collision_vehicle = getattr(contact, "name", type(contact).__name__) if contact else None
            self.collision_kind = ego.contact_kind
        if self.off_road_time is None:
            x, y = ego.position
            x_lo, x_hi, y_lo, y_hi = self._road_box
            if not (y_lo <= y <= y_hi and x_lo <= x <= x_hi):
                self.off_road_time = self.t
        self._record()

    def advance(self) -> None:
        """One step as ``step(None)`` takes it — the same simulation step, recorded in :attr:`trace`
        — without the gymnasium bookkeeping (observation, reward, ``info``), for loops that read
        the trace (:func:`deltalane.sim.play.play`)."""
        if self.road is None or self.vehicle is None:
            raise DeltalaneError("advance() before reset()")
        self.time += self.dt  # 1 / policy_frequency, which equals simulation_frequency
        self._simulate(None)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        """highway-env's step; an action under ``ideal`` tracking is an error (the ego is set on
        its plan and could not follow it)."""
        if action is not None and not self._controller_tracking:
            raise DeltalaneError(f"step({action!r}): {self.NO_ACTION}")
        return super().step(action)

    NO_ACTION = (
        "under tracking='ideal' the ego is set on its plan and takes no action; step(None), or make "
        "the environment with tracking='controller' to drive it"
    )
    """Why ``step`` refuses an action when the ego is not driven by actions."""

    @property
    def episode_over(self) -> bool:
        """Whether the episode has ended (terminated or truncated)."""
        return self._is_terminated() or self._is_truncated()

    # --- gymnasium hooks ------------------------------------------------------------------------------

    def episode_labels(self) -> dict[str, Any]:
        """What drives the ego, for the episode summary (:func:`deltalane.sim.play.episode_summary`):
        ``tracking``, ``planner``, ``plan_status``, ``plan_length`` [m], ``planning_time`` [s]."""
        plan = self.plan
        return {
            "tracking": self.config["tracking"],
            "planner": plan.planner if plan is not None else None,
            "plan_status": plan.status if plan is not None else None,
            "plan_length": float(plan.length) if plan is not None else None,
            "planning_time": float(plan.solve_time_s) if plan is not None else None,
        }

    def _reward(self, action: Any) -> float:
        return float(self.config["collision_reward"]) * float(self.vehicle.crashed)

    def _is_terminated(self) -> bool:
        return bool(
            (self._terminate_on_crash and self._ego.crashed)
            or (self._terminate_off_road and self.off_road_time is not None)
        )

    def _is_truncated(self) -> bool:
        return self.steps >= self.n_steps

    def _info(self, obs: Any, action: Any = None) -> dict:
        return {
            "t": self.t,
            "step": self.steps,
            "seed": self._seed,
            "sample": self._sample,
            "eta": dict(self.eta),
            "fallback": self.fallback_reason is not None,
            "fallback_reason": self.fallback_reason,
            "crashed": bool(self.vehicle.crashed),
            "collision_time": self.collision_time,
            "collision_vehicle": self.collision_vehicle,
            "collision_kind": self.collision_kind,
            "off_road": self.off_road_time is not None,
            "off_road_time": self.off_road_time,
            **self.trace.row(-1),  # ego, vehicles, inside, violations (and t again)
        }
