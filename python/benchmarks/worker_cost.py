"""The constants of the local executor's cost model (:mod:`deltalane.campaign.cost_model`).

Usage: ``.venv/bin/python python/benchmarks/worker_cost.py [--episodes 100 600] [--repeats 3]
[--logs none all]``

Each ``deltalane run`` of the highway scenario (``sos``, seed 0) runs as its own process, as a
user runs it (so every 2-worker run pays for its fork server), with ``--workers 1`` and
``--workers 2`` at each episode count, interleaved; the best wall time of ``--repeats`` is kept.
Per worker count a line ``wall = a + b·n`` is fitted through the two episode counts:

* ``b₁`` is an episode's cost ``c`` in one process, ``b₂ = c / (2 e)`` gives the parallel
  efficiency ``e``;
* ``a₂ − a₁`` is the pool's start-up ``s`` (planning and the run's files are in both).

It then prints the model's predicted and the measured walls side by side, and the measured
and predicted crossover (the episode count from which 2 workers win).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from deltalane.campaign.cost_model import PARALLEL_EFFICIENCY, WORKER_START_S, predicted_wall

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "highway_lane_change.toml"
CLI = [sys.executable, "-m", "deltalane.cli"]


def wall(episodes: int, workers: int, logs: str, out: Path) -> float:
    """The wall time [s] of one ``deltalane run`` process."""
    log_flag = ["--no-logs"] if logs == "none" else ["--logs", logs]
    argv = [*CLI, "run", str(SCENARIO), "--episodes", str(episodes), "--planner", "sos", "--seed", "0"]
    argv += ["--workers", str(workers), "--out", str(out), "--no-progress", *log_flag]
    started = time.perf_counter()
    subprocess.run(argv, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - started


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, nargs=2, default=[100, 600])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--logs", nargs="+", default=["none", "all"])
    a = ap.parse_args()
    n1, n2 = a.episodes
    print(f"model: start-up {WORKER_START_S} s, efficiency {PARALLEL_EFFICIENCY}")
    with tempfile.TemporaryDirectory() as tmp:
        for logs in a.logs:
            best: dict[tuple[int, int], float] = {}
            for r in range(a.repeats):
                for n in (n1, n2):
                    for w in (1, 2):
                        t = wall(n, w, logs, Path(tmp) / f"{logs}-{n}-{w}-{r}")
                        best[n, w] = min(best.get((n, w), t), t)
            b1 = (best[n2, 1] - best[n1, 1]) / (n2 - n1)
            b2 = (best[n2, 2] - best[n1, 2]) / (n2 - n1)
            a1, a2 = best[n1, 1] - b1 * n1, best[n1, 2] - b2 * n1
            eff, start = b1 / (2 * b2), a2 - a1
            print(
                f"\nlogs={logs}: episode {b1 * 1e3:.2f} ms, efficiency {eff:.2f}, pool start-up {start:.2f} s"
            )
            print("episodes | 1 worker | 2 workers | ratio 2/1 | model 2/1")
            for n in (n1, n2):
                model = predicted_wall(2, n, b1) / predicted_wall(1, n, b1)
                one, two = best[n, 1], best[n, 2]
                print(f"{n:8} | {one:7.2f} s | {two:8.2f} s | {two / one:9.2f} | {model:9.2f}")
            measured = start / (b1 - b2) if b1 > b2 else float("inf")
            model_crossover = WORKER_START_S / (b1 - b1 / (2 * PARALLEL_EFFICIENCY))
            print(f"crossover: measured {measured:.0f} episodes, model {model_crossover:.0f}")


if __name__ == "__main__":
    main()
