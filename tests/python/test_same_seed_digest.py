"""The same seed gives the same episode rows and byte-identical MCAP logs.

A fixed small campaign through the real CLI (the default highway scenario,
seed 3, 4 episodes of each of sos, mean and mobil, with logs) is reduced to
two SHA-256 digests: one of its episode rows without their wall-clock fields,
serialised canonically, and one of the bytes of every MCAP log, in the order
of the rows. The only wall clock in the logs is the run's start, their time
origin (log times are the run's start plus the simulation time); the runs
here fix it with ``SOURCE_DATE_EPOCH``, so two identical runs give
``cmp``-identical files, digested as written.

The rows' expected digest below was computed on ``main``; it may change
only with a deliberate change of behaviour (a new row field, a different
plan, ...), which then recomputes it, and its commit says why. The logs are
compared between a 1-worker and a 2-worker run of the same seed instead of
with a stored digest: the same code wrote other log bytes on an AMD EPYC
than on an Intel Xeon (with the same rows), most likely through the last bit
of the C library's trigonometry in the contours and footprints (glibc picks
an FMA variant where the CPU has one), while on one machine every run writes
the same bytes.
To recompute the rows' digest::

    .venv/bin/python tests/python/test_same_seed_digest.py

which runs the same campaign and prints both digests.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

from deltalane.campaign import read_jsonl
from deltalane.cli import main

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
SEED, EPISODES, PLANNERS = 3, 4, ["sos", "mean", "mobil"]
WALL_CLOCK = {"wall_time", "planning_time"}  # the row fields that differ between identical runs

ROWS_SHA256 = "f4f0d0e12f9968761792735941df7d40733409093ebdd33c57539698a44db637"


#: The runs' start [s since the Unix epoch], the logs' time origin.
SOURCE_DATE_EPOCH = "1781000000"


def run(out: Path, workers: int) -> None:
    os.environ["SOURCE_DATE_EPOCH"] = SOURCE_DATE_EPOCH
    argv = ["run", str(HIGHWAY), "--seed", str(SEED), "--episodes", str(EPISODES), "--planner", *PLANNERS]
    try:
        assert main([*argv, "--workers", str(workers), "--out", str(out), "--no-progress"]) == 0
    finally:
        del os.environ["SOURCE_DATE_EPOCH"]


def digests(out: Path) -> tuple[str, str]:
    """(rows, logs) digests of the run in ``out``.

    Rows: each row without its wall-clock fields, as JSON with sorted keys,
    no spaces and Python's shortest round-trip float repr, one per line in
    the file's order. Logs: the bytes of the run-level log (``run_log.mcap``,
    what every episode shares), then of each row's MCAP, in the same order.
    """
    rows = read_jsonl(out / "episodes.jsonl")
    assert len(rows) == EPISODES * len(PLANNERS)
    rows_hash, logs_hash = hashlib.sha256(), hashlib.sha256()
    logs_hash.update((out / "run_log.mcap").read_bytes())
    for row in rows:
        kept = {f: v for f, v in row.items() if f not in WALL_CLOCK}
        rows_hash.update(json.dumps(kept, sort_keys=True, separators=(",", ":")).encode() + b"\n")
        assert row["log"] is not None, "every episode of this run is logged"
        logs_hash.update((out / row["log"]).read_bytes())
    return rows_hash.hexdigest(), logs_hash.hexdigest()


def test_the_same_seed_gives_the_same_rows_and_logs(tmp_path: Path) -> None:
    run(tmp_path / "one", 1)
    run(tmp_path / "two", 2)
    (rows_1, logs_1), (rows_2, logs_2) = digests(tmp_path / "one"), digests(tmp_path / "two")
    assert rows_1 == rows_2 == ROWS_SHA256, "the episode rows changed"
    assert logs_1 == logs_2, "the MCAP logs depend on the worker count"


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        run(Path(tmp) / "run", 1)
        rows, logs = digests(Path(tmp) / "run")
    print(f'ROWS_SHA256 = "{rows}"\nLOGS_SHA256 = "{logs}"')
