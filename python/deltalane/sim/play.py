"""``run_episode``: one sampled episode of a scenario in highway-env, as a plain dict.

The dict is JSON-serialisable and deterministic: the same (scenario, plan,
seed, k, vehicles, tracking, run-out) give an identical dict. Times in
seconds, lengths in metres, speeds in m/s, headings in radians.

An episode plays the horizon [t0, tf] and then a **run-out** of
``run_out`` seconds (default :data:`RUN_OUT_S`): an ego on a plan keeps its
lane from tf on, at its final speed (:func:`keep_lane`), so that a collision
just after the manoeuvre is seen and counted; a self-driving ego (``mobil``)
keeps driving itself. The goal, the final lane and the progress are read at
tf, the end of the horizon; contacts, time-to-collision and the comfort
measures over the whole episode. With replanning (:mod:`deltalane.sim.replan`) the replans keep
driving the ego through the run-out instead of the keep-lane rule.
"""

from __future__ import annotations

import math
from os import PathLike
from typing import Any

from deltalane._core import DeltalaneError, EpisodeTrace, Plan, Scenario
from deltalane.planning import as_scenario
from deltalane.sim.env import LaneChangeEnv
from deltalane.sim.replan import Replanner, replan_summary
from deltalane.sim.tracking import LaneKeeping, PlannedEgo, PlanReference

__all__ = [
    "MAX_RUN_OUT_S",
    "RUN_OUT_S",
    "check_run_out",
    "episode_summary",
    "keep_lane",
    "play",
    "play_episode",
    "run_episode",
    "tube_summary",
]

RUN_OUT_S = 3.0
"""[s] How long an episode goes on after tf by default (the run-out)."""

MAX_RUN_OUT_S = 60.0
"""[s] The longest run-out (an episode's work stays bounded)."""


def check_run_out(name: str, value: object) -> float:
    """``value`` as a run-out [s], a finite number in [0, :data:`MAX_RUN_OUT_S`], or a
    :class:`~deltalane.DeltalaneError` naming ``name``."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if not ok or not 0.0 <= value <= MAX_RUN_OUT_S:
        raise DeltalaneError(f"{name}={value!r}: expected a time in [0, {MAX_RUN_OUT_S:g}] s")
    return float(value)


def run_episode(
    scenario: Scenario | str | PathLike[str],
    plan: Plan | None,
    seed: int,
    k: int,
    vehicles: str = "scripted",
    tracking: str = "ideal",
    config: dict | None = None,
    run_out: float = RUN_OUT_S,
) -> dict[str, Any]:
    """Plays sample ``k`` of ``seed`` with the ego on ``plan``, then ``run_out`` seconds more
    (see the module docstring), and summarises it.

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
    set); ``max_tracking_error`` [m]; ``horizon_tracking_error`` [m], ``tracking_margin`` [m],
    ``tube_exceeded``, ``tube_exceeded_steps`` (:func:`tube_summary`); ``run_out`` [s] (played
    after tf: 0 when the episode terminated before), ``horizon_instants`` (the instants of
    [t0, tf]), ``dt`` [s];
    ``overlap_instants`` ({vehicle: trace rows with footprint overlap});
    ``final_lane``, ``goal_reached``, ``x1_progress`` [m] (at tf), ``goal_lane_time`` [s];
    ``min_ttc`` [s], ``min_ttc_vehicle``, ``min_ttc_time`` [s];
    ``max_lateral_acceleration`` [m/s²], ``max_lateral_jerk`` [m/s³]; ``off_road``,
    ``off_road_time`` [s]; ``steps``
    (simulation steps; the trace has ``steps + 1`` rows, t0 included) and
    ``trace`` (per row: ``t``, ``ego`` {x, y, heading, speed, crashed,
    reference, tracking_error}, ``vehicles`` [{name, x, y, heading, speed,
    length, width, crashed, overlap, clearance, model_inside}], ``inside``,
    ``violations``).
    """
    run_out = check_run_out("run_out", run_out)
    env = LaneChangeEnv(as_scenario(scenario), plan=plan, vehicles=vehicles, tracking=tracking, config=config)
    try:
        return play_episode(env, seed, k, run_out)
    finally:
        env.close()


def play_episode(env: LaneChangeEnv, seed: int, k: int, run_out: float = RUN_OUT_S) -> dict[str, Any]:
    """Plays sample ``k`` of ``seed`` in ``env`` (any :class:`LaneChangeEnv`, reused from episode
    to episode as a campaign worker does) and summarises it: the dict of :func:`run_episode`.

    A reused environment gives the same dict as a fresh one: ``reset`` rebuilds
    the road and the vehicles, and reseeds.
    """
    trace, info = play(env, seed, k, run_out)
    return {**episode_summary(env, trace, info, seed, k, run_out), "trace": trace.rows()}


def play(
    env: LaneChangeEnv, seed: int, k: int, run_out: float = RUN_OUT_S
) -> tuple[EpisodeTrace, dict[str, Any]]:
    """Plays sample ``k`` of ``seed`` in ``env`` to the end of the horizon and then ``run_out``
    seconds more: (its trace, t0 included; the last ``info``).

    Starts with :meth:`LaneChangeEnv.begin` and steps with :meth:`LaneChangeEnv.advance`
    (``reset`` and ``step(None)`` without the observations, rewards and ``info`` nobody reads
    here). An episode that terminated before tf (``terminate_on_crash``) has no run-out.
    """
    env.begin(seed, k)
    replanner = getattr(env, "replanner", None)
    while not env.episode_over:
        _advance(env, replanner)
    if run_out > 0.0 and not env._is_terminated():
        if replanner is None:
            keep_lane(env)
        for _ in range(round(run_out * env.config["simulation_frequency"])):
            _advance(env, replanner)
    return env.trace, env._info(None)


def _advance(env: LaneChangeEnv, replanner: Replanner | None) -> None:
    """One step of ``env``, after the replan due at its current time, if any."""
    if replanner is not None and replanner.due(env.t, env.dt):
        replanner.replan(env)
    env.advance()


def keep_lane(env: LaneChangeEnv) -> None:
    """From now on, the ego of ``env`` keeps its lane at its current speed: a plan's reference
    is replaced by :class:`~deltalane.sim.tracking.LaneKeeping` from the reference's position
    now, at the ego's speed, for the tracker and the trace. A fallback already keeps its
    lane; a self-driving ego (no plan reference) is left to drive itself."""
    if not isinstance(env.reference, PlanReference):
        return
    t = env.t
    hold = LaneKeeping(env.reference.position(t), float(env.vehicle.speed), t)
    env.reference = hold
    env.controller.reference = hold
    if isinstance(env.vehicle, PlannedEgo):
        env.vehicle.reference = hold


def tube_summary(env: LaneChangeEnv, trace: EpisodeTrace, horizon: int) -> dict[str, Any]:
    """The tracking tube over the horizon's first ``horizon`` rows (the certificate's [t0, tf]):
    ``horizon_tracking_error`` [m] (the largest tracking error there), ``tracking_margin`` [m]
    (the scenario's ``[ego] tracking_margin``), ``tube_exceeded_steps`` (rows whose
    ``tracking_error`` is above it) and ``tube_exceeded``. Under ``ideal``
    tracking the error is 0 by construction, so the rows are not read."""
    margin = float(env.scenario.ego()["tracking_margin"])
    errors = [0.0]
    if env.config["tracking"] == "controller":
        errors = [trace.row(k)["ego"]["tracking_error"] for k in range(horizon)]
    steps = sum(e > margin for e in errors)
    return {
        "horizon_tracking_error": max(errors),
        "tracking_margin": margin,
        "tube_exceeded": steps > 0,
        "tube_exceeded_steps": steps,
    }


def episode_summary(
    env: LaneChangeEnv,
    trace: EpisodeTrace,
    info: dict[str, Any],
    seed: int,
    k: int,
    run_out: float = RUN_OUT_S,
) -> dict[str, Any]:
    """The summary of an episode played in ``env`` with a run-out of ``run_out`` [s] (the keys of
    :func:`run_episode` but ``trace``), for any :class:`LaneChangeEnv`, whatever drives its ego."""
    s = trace.summary()
    crashed = info["collision_time"] is not None
    horizon = env.n_steps + 1  # the instants of [t0, tf]; fewer rows when it terminated before tf
    start, end = trace.row(0)["ego"], trace.row(min(len(trace), horizon) - 1)["ego"]
    sc = env.scenario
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
        **tube_summary(env, trace, min(len(trace), horizon)),
        "run_out": float(run_out) if len(trace) > horizon else 0.0,
        "horizon_instants": horizon,
        "dt": env.dt,
        "overlap_instants": s["overlap_instants"],
        "final_lane": sc.lane_of(end["y"]),
        "goal_reached": sc.goal_reached((end["x"], end["y"])),
        "x1_progress": end["x"] - start["x"],
        "goal_lane_time": s["goal_lane_time"],
        "min_ttc": s["min_ttc"],
        "min_ttc_vehicle": s["min_ttc_vehicle"],
        "min_ttc_time": s["min_ttc_time"],
        "max_lateral_acceleration": s["max_lateral_acceleration"],
        "max_lateral_jerk": s["max_lateral_jerk"],
        "off_road": s["off_road_steps"] > 0,
        "off_road_time": s["first_off_road_time"],
        "steps": len(trace) - 1,
        **replan_summary(getattr(env, "replanner", None)),
    }
