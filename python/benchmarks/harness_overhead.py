"""The harness's overhead: ``deltalane run`` against bare highway-env stepping of the same episodes.

Usage: ``.venv/bin/python python/benchmarks/harness_overhead.py [--episodes 100] [--repeats 3]
[--marginal] [--profile]``

Measured in one process, the best wall and CPU times of ``--repeats`` interleaved runs
each [s] (CPU time includes the worker processes):

* ``bare``: for each episode k, the same vehicles as ``deltalane run`` creates
  (``Scenario.sample(seed, k)``: highway-env ``Road`` on the scenario's lanes,
  the scripted surrounding vehicles, the ego on the already-made plan, whose
  reference is kept from episode to episode as an environment keeps it) stepped
  with ``road.act(); road.step(dt)`` for the horizon — no planning, no
  measurements, no bookkeeping, no logging;
* ``episodes``: :func:`deltalane.sim.play.play` and
  :func:`~deltalane.sim.play.episode_summary` for the same episodes in one
  reused environment, as a campaign worker plays them (the environment, its
  per-step measurements and the summary; no planning, no files);
* ``deltalane run``: the whole command (planning, episodes, rows, summary),
  ``--workers 1``, without MCAP logs, with those of the episodes with events,
  and with all of them; and with ``--workers 2``.

Ratios are against ``bare``. A whole run also pays once for planning, process
start-up and its final files; ``--marginal`` separates that from what each
episode costs: every row is also measured at twice the episodes, and the
ratio of the differences (the marginal cost of an episode) is printed.
``--profile`` prints where ``deltalane run --no-logs --workers 1`` spends its
time (cProfile, top functions by own time).
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import io
import os
import pstats
import tempfile
import time
from multiprocessing import forkserver
from pathlib import Path

import deltalane
from deltalane.cli import main
from deltalane.sim.env import LaneChangeEnv, lane_network
from deltalane.sim.play import RUN_OUT_S, episode_summary, play
from deltalane.sim.tracking import LaneKeeping, PlannedEgo, PlanReference
from deltalane.sim.vehicles import ScriptedVehicle, resize
from highway_env.road.road import Road

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "highway_lane_change.toml"


def bare_episodes(scenario: deltalane.Scenario, plan: deltalane.Plan, seed: int, episodes: int) -> None:
    """highway-env stepping only, for episodes k = 0 … episodes − 1 of ``seed``."""
    cfg = LaneChangeEnv.default_config()
    road_spec, ego_spec = scenario.road(), scenario.ego()
    dt = 1.0 / cfg["simulation_frequency"]
    steps = round((scenario.tf - scenario.t0) * cfg["simulation_frequency"])
    run_out = round(RUN_OUT_S * cfg["simulation_frequency"])
    reference = PlanReference(plan)  # one for all episodes, as an environment keeps it
    for k in range(episodes):
        draw = scenario.sample(seed, k)
        network = lane_network(road_spec, cfg["road_start"])
        road = Road(network=network, record_history=False)
        ego = resize(PlannedEgo(road, reference, scenario.t0), ego_spec["length"], ego_spec["width"])
        road.vehicles.append(ego)
        eta = list(draw["eta"].values())
        for j, v in enumerate(draw["vehicles"]):
            other = ScriptedVehicle(road, scenario.vehicle_motion(j, eta))
            road.vehicles.append(resize(other, v["length"], v["width"]))
        for _ in range(steps):
            road.act()
            road.step(dt)
        t = scenario.t0 + steps * dt
        ego.reference = LaneKeeping(reference.position(t), float(ego.speed), t)
        for _ in range(run_out):
            road.act()
            road.step(dt)


def episodes_only(scenario: deltalane.Scenario, plan: deltalane.Plan, seed: int, episodes: int) -> None:
    env = LaneChangeEnv(scenario, plan=plan)
    for k in range(episodes):
        trace, info = play(env, seed, k)
        episode_summary(env, trace, info, seed, k)


def harness(episodes: int, seed: int, *extra: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        argv = ["run", str(SCENARIO), "--episodes", str(episodes), "--seed", str(seed), "--planner", "sos"]
        try:
            code = main([*argv, "--out", str(Path(tmp) / "run"), "--no-progress", *extra])
        finally:
            stop_fork_server()
        if code != 0:
            raise SystemExit(f"deltalane run exited with {code}")


def stop_fork_server() -> None:
    """Stops the fork server that starts a run's worker processes, and waits for it: its children's
    CPU time then counts in ours (``os.times``), and every run starts a fresh one, as a command
    line run does. (``multiprocessing`` keeps it for the life of the process otherwise.)"""
    forkserver._forkserver._stop()


def cpu_seconds() -> float:
    """CPU time [s] of this process and of its finished children (worker processes once joined)."""
    children = os.times()  # 10 ms ticks: fine for worker processes that run for seconds
    return time.process_time() + children.children_user + children.children_system


def measure(repeats: int, runs: dict[str, tuple]) -> dict[str, tuple[float, float]]:
    """(best wall time, best CPU time) [s] of each ``fn(*args)``; the runs are interleaved
    round-robin, so that a change of the machine's load affects all of them alike. CPU time is
    what the work cost whatever else runs on the machine; wall time also counts waiting."""
    walls: dict[str, list[float]] = {name: [] for name in runs}
    cpus: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, (fn, *args) in runs.items():
            start, cpu = time.perf_counter(), cpu_seconds()
            fn(*args)
            walls[name].append(time.perf_counter() - start)
            cpus[name].append(cpu_seconds() - cpu)
    return {name: (min(walls[name]), min(cpus[name])) for name in runs}


def quiet(fn, *args) -> None:
    """Runs ``fn`` with the command's own printing swallowed."""
    with contextlib.redirect_stdout(io.StringIO()):
        fn(*args)


def main_benchmark() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--marginal", action="store_true", help="also measure at twice the episodes")
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    sc = deltalane.load_scenario(SCENARIO)
    plan = deltalane.plan(sc, planner="sos")
    n, seed, r = args.episodes, args.seed, args.repeats
    quiet(harness, 2, seed, "--workers", "1", "--no-logs")  # warm up imports and caches

    def rows(n: int) -> dict[str, tuple]:
        return {
            "bare highway-env stepping": (bare_episodes, sc, plan, seed, n),
            "episodes (env, measurements, summary)": (episodes_only, sc, plan, seed, n),
            "deltalane run --workers 1 --no-logs": (quiet, harness, n, seed, "--workers", "1", "--no-logs"),
            "deltalane run --workers 1 --logs events": (
                quiet,
                harness,
                n,
                seed,
                "--workers",
                "1",
                "--logs",
                "events",
            ),
            "deltalane run --workers 1 (MCAP logs)": (quiet, harness, n, seed, "--workers", "1"),
            "deltalane run --workers 2 (MCAP logs)": (quiet, harness, n, seed, "--workers", "2"),
        }

    runs = rows(n)
    if args.marginal:
        runs |= {f"{name} ×2": run for name, run in rows(2 * n).items()}
    results = measure(r, runs)
    bare_wall, bare_cpu = results["bare highway-env stepping"]
    print(f"{n} episodes of {SCENARIO.name}, seed {seed}, sos planning {plan.solve_time_s * 1e3:.0f} ms")
    print(f"best of {r}: {'':26} {'wall [s]':>9} {'ratio':>6} {'CPU [s]':>8} {'ratio':>6}")
    for name, (wall, cpu) in results.items():
        if not name.endswith("×2"):
            print(f"{name:40} {wall:9.3f} {wall / bare_wall:6.2f} {cpu:8.3f} {cpu / bare_cpu:6.2f}")
    if args.marginal:
        print(f"marginal cost of an episode (episodes {n} → {2 * n}), from the best CPU times:")
        bare_slope = (results["bare highway-env stepping ×2"][1] - bare_cpu) / n
        for name, (_, cpu) in results.items():
            if not name.endswith("×2"):
                slope = (results[f"{name} ×2"][1] - cpu) / n
                print(f"{name:40} {slope * 1e3:9.3f} ms {slope / bare_slope:6.2f}")
    if args.profile:
        profile = cProfile.Profile()
        profile.enable()
        quiet(harness, n, seed, "--workers", "1", "--no-logs")
        profile.disable()
        text = io.StringIO()
        pstats.Stats(profile, stream=text).sort_stats("tottime").print_stats(20)
        print(text.getvalue())


if __name__ == "__main__":
    main_benchmark()
