"""A closed-loop policy as the ego: ``act(observation, info) -> action`` at every step.

:class:`PolicyLaneChangeEnv` is :class:`~deltalane.sim.env.LaneChangeEnv` under ``controller``
tracking with no plan: the ego is made with the vehicle class of the configured action type
(``ContinuousAction``: a kinematic bicycle; ``DiscreteMetaAction``: an ``MDPVehicle``) and only
the policy's actions drive it; the episode is recorded as any other (``planner`` is the policy's
name, ``plan_status`` ``"Online"``, ``tracking`` ``"policy"``). :func:`play_policy` plays one
episode through gymnasium's ``reset`` and ``step``, so the policy sees highway-env's
observations and the environment's ``info``.
"""

from __future__ import annotations

from os import PathLike
from typing import Any

import numpy as np
from gymnasium import spaces

from deltalane._core import DeltalaneError, EpisodeTrace, Scenario
from deltalane.planning import as_scenario
from deltalane.sim.env import LaneChangeEnv
from deltalane.sim.play import episode_summary
from deltalane.sim.tracking import ONLINE, SelfDriven

__all__ = ["POLICY_TRACKING", "PolicyLaneChangeEnv", "play_policy", "run_policy_episode"]

POLICY_TRACKING = "policy"
"""The ``tracking`` label of a policy-driven episode."""


class PolicyLaneChangeEnv(LaneChangeEnv):
    """:class:`LaneChangeEnv` whose ego only a policy's actions drive (named ``name``).

    :param scenario: a loaded scenario (None: the default one).
    :param name: the policy's name in the rows (``planner``).
    :param vehicles: ``"scripted"`` or ``"idm"`` surrounding vehicles.
    :param config: further :class:`LaneChangeEnv` configuration (the policy's ``config``:
        observation and action types).
    """

    def __init__(
        self,
        scenario: Scenario | None,
        name: str,
        vehicles: str | None = None,
        config: dict | None = None,
        render_mode: str | None = None,
    ) -> None:
        self.policy_name = name
        super().__init__(
            scenario,
            plan=None,
            vehicles=vehicles,
            tracking="controller",
            config=config,
            render_mode=render_mode,
        )

    def episode_labels(self) -> dict[str, Any]:
        return {
            "tracking": POLICY_TRACKING,
            "planner": self.policy_name,
            "plan_status": ONLINE,
            "plan_length": None,
            "planning_time": None,
        }

    def _reset(self) -> None:
        super()._reset()  # the road, the sampled vehicles and the action type's ego …
        self.fallback_reason = None  # … which no plan drives: nothing falls back
        self.reference = SelfDriven(self.vehicle)
        self.start_trace()


def _in_space(space: spaces.Space, action: Any) -> bool:
    """Whether ``action`` is one of ``space``'s; for a ``Box``, any finite values of its shape
    (highway-env clips continuous actions to their range)."""
    if isinstance(space, spaces.Box):
        try:
            values = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            return False
        return values.shape == space.shape and bool(np.all(np.isfinite(values)))
    return bool(space.contains(action))


def play_policy(env: PolicyLaneChangeEnv, policy: Any, seed: int, k: int) -> tuple[EpisodeTrace, dict]:
    """Plays sample ``k`` of ``seed`` with ``policy`` driving (its ``reset()`` first, when it has
    one): (the episode's trace, t0 included; the last ``info``). An ``act`` that raises, or an
    action outside the environment's action space (for ``ContinuousAction``: not finite, or of
    another shape; values beyond [−1, 1] are clipped by highway-env), is a ``DeltalaneError``
    naming the policy and the time."""
    obs, info = env.reset(seed=seed, options={"sample": k})
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset()
    done = False
    while not done:
        try:
            action = policy.act(obs, info)
        except Exception as e:
            raise DeltalaneError(
                f"policy {env.policy_name!r}: act(observation, info) failed at t = {env.t:g} s: "
                f"{type(e).__name__}: {e}"
            ) from e
        if not _in_space(env.action_space, action):
            raise DeltalaneError(
                f"policy {env.policy_name!r}: action {action!r} at t = {env.t:g} s is not in the action "
                f"space {env.action_space} of {type(env.action_type).__name__}"
            )
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
    return env.trace, info


def run_policy_episode(
    scenario: Scenario | str | PathLike[str] | None,
    policy: Any,
    seed: int,
    k: int,
    vehicles: str = "scripted",
    name: str | None = None,
) -> dict[str, Any]:
    """Sample ``k`` of ``seed`` with ``policy`` driving (its ``config`` applied); the dict of
    :func:`deltalane.sim.run_episode`, with ``planner`` = ``name`` (default: the policy's class
    name), ``plan_status`` ``"Online"`` and ``tracking`` ``"policy"``."""
    sc = None if scenario is None else as_scenario(scenario)
    label = name if name is not None else type(policy).__name__
    env = PolicyLaneChangeEnv(sc, label, vehicles=vehicles, config=getattr(policy, "config", None))
    try:
        trace, info = play_policy(env, policy, seed, k)
        return {**episode_summary(env, trace, info, seed, k), "trace": trace.rows()}
    finally:
        env.close()
