"""``run_episode``: one sampled episode of a scenario in highway-env, as a plain dict.

The dict is JSON-serialisable and deterministic: the same (scenario, plan,
seed, k, vehicles, tracking) give an identical dict. Times in seconds,
lengths in metres, speeds in m/s, headings in radians.
"""

from __future__ import annotations

from os import PathLike
from typing import Any

from deltalane._core import EpisodeTrace, Plan, Scenario
from deltalane.planning import as_scenario
from deltalane.sim.env import LaneChangeEnv

__all__ = ["episode_summary", "play", "play_episode", "run_episode"]


def run_episode(
    scenario: Scenario | str | PathLike[str],
    plan: Plan | None,
    seed: int,
    k: int,
    vehicles: str = "scripted",
    tracking: str = "ideal",
    config: dict | None = None,
) -> dict[str, Any]:
    """Plays sample ``k`` of ``seed`` with the ego on ``plan`` and summarises it.

    ``plan`` was made beforehand from the distribution only (``deltalane.plan``);
    None, or a plan that must not be followed, makes the ego keep its lane
    (``fallback``). ``vehicles``: ``scripted`` | ``idm``; ``tracking``:
    ``ideal`` | ``controller``; ``config``: further :class:`LaneChangeEnv`
    configuration. Keys of the result:

    ``scenario``, ``seed``, ``k``, ``eta`` ({name: value}), ``vehicles_mode``,
    ``tracking``, ``planner``, ``plan_status``, ``plan_length`` [m],
    ``planning_time`` [s], ``fallback``, ``fallback_reason``;
    ``sim_collision`` (highway-env's ``crashed`` for the ego),
    ``sim_collision_time`` [s], ``sim_collision_vehicle``, ``sim_collision_kind``
    (``intersecting``, or ``predicted`` by highway-env's conservative swept
    test, which also fires for near misses), ``sim_without_model`` (a
    simulator crash while the model never contained the ego: to be flagged);
    ``footprint_overlap_any``, ``overlap_steps`` (steps with some overlap),
    ``first_overlap_time`` [s], ``min_clearance`` ({vehicle: [m]});
    ``model_collision`` (the ego's centre inside some obstacle's model set at
    some step), ``model_collision_vehicle`` (the first such obstacle),
    ``model_collision_time`` [s] (its first step), ``model_collision_steps``,
    ``containment_violations`` (vehicle-steps with overlap outside the model
    set); ``max_tracking_error`` [m]; ``steps``
    (simulation steps; the trace has ``steps + 1`` rows, t0 included) and
    ``trace`` (per row: ``t``, ``ego`` {x, y, heading, speed, crashed,
    reference, tracking_error}, ``vehicles`` [{name, x, y, heading, speed,
    length, width, crashed, overlap, clearance, model_inside}], ``inside``,
    ``violations``).
    """
    env = LaneChangeEnv(as_scenario(scenario), plan=plan, vehicles=vehicles, tracking=tracking, config=config)
    try:
        return play_episode(env, seed, k)
    finally:
        env.close()


def play_episode(env: LaneChangeEnv, seed: int, k: int) -> dict[str, Any]:
    """Plays sample ``k`` of ``seed`` in ``env`` (any :class:`LaneChangeEnv`, reused from episode
    to episode as a campaign worker does) and summarises it: the dict of :func:`run_episode`.

    A reused environment gives the same dict as a fresh one: ``reset`` rebuilds
    the road and the vehicles, and reseeds.
    """
    trace, info = play(env, seed, k)
    return {**episode_summary(env, trace, info, seed, k), "trace": trace.rows()}


def play(env: LaneChangeEnv, seed: int, k: int) -> tuple[EpisodeTrace, dict[str, Any]]:
    """Plays sample ``k`` of ``seed`` in ``env`` to the end: (its trace, t0 included; the last ``info``).

    Starts with :meth:`LaneChangeEnv.begin` and steps with :meth:`LaneChangeEnv.advance`
    (``reset`` and ``step(None)`` without the observations, rewards and ``info`` nobody reads
    here).
    """
    env.begin(seed, k)
    while not env.episode_over:
        env.advance()
    return env.trace, env._info(None)


def episode_summary(
    env: LaneChangeEnv, trace: EpisodeTrace, info: dict[str, Any], seed: int, k: int
) -> dict[str, Any]:
    """The summary of an episode played in ``env`` (the keys of :func:`run_episode` but
    ``trace``), for any :class:`LaneChangeEnv`, whatever drives its ego."""
    s = trace.summary()
    crashed = info["collision_time"] is not None
    return {
        "scenario": env.scenario.name,
        "seed": int(seed),
        "k": int(k),
        "eta": dict(info["eta"]),
        "vehicles_mode": env.config["vehicles"],
        **env.episode_labels(),
        "fallback": info["fallback"],
        "fallback_reason": info["fallback_reason"],
        "sim_collision": crashed,
        "sim_collision_time": info["collision_time"],
        "sim_collision_vehicle": info["collision_vehicle"],
        "sim_collision_kind": info["collision_kind"],
        "sim_without_model": crashed and s["model_steps"] == 0,
        "footprint_overlap_any": s["overlap_steps"] > 0,
        "overlap_steps": s["overlap_steps"],
        "first_overlap_time": s["first_overlap_time"],
        "min_clearance": s["min_clearance"],
        "model_collision": s["model_steps"] > 0,
        "model_collision_vehicle": s["model_vehicle"],
        "model_collision_time": s["first_model_time"],
        "model_collision_steps": s["model_steps"],
        "containment_violations": s["violations"],
        "max_tracking_error": s["max_tracking_error"],
        "steps": len(trace) - 1,
    }
