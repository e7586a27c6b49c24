"""``deltalane run --executor ray --address``: joining a Ray cluster started apart, as a user does.

In a module of its own: ``ray stop`` ends every Ray process of the machine, so no other Ray
runtime of the tests may be alive around it.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from deltalane.cli import main
from deltalane.harness import read_jsonl

pytest.importorskip("ray")

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
RAY = Path(sys.executable).with_name("ray")
IGNORE = {"wall_time", "planning_time", "log"}  # wall-clock fields, and the log paths (runs differ)


def run_args(out: Path, *extra: str) -> list[str]:
    return [
        "run", str(HIGHWAY), "--seed", "3", "--episodes", "6", "--planner", "sos", "mean",
        "--out", str(out), "--no-progress", *extra,
    ]  # fmt: skip


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster() -> Iterator[str]:
    """A one-node Ray cluster started with ``ray start --head``; its GCS address."""
    port = free_port()
    temp = tempfile.mkdtemp(prefix="dlray", dir="/tmp")  # short: Ray's socket paths must fit
    start = [
        str(RAY), "start", "--head", f"--port={port}", "--num-cpus=2", "--include-dashboard=false",
        "--disable-usage-stats", f"--temp-dir={temp}",
    ]  # fmt: skip
    r = subprocess.run(start, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    try:
        yield f"127.0.0.1:{port}"
    finally:
        subprocess.run([str(RAY), "stop", "--force"], capture_output=True, timeout=120)
        shutil.rmtree(temp, ignore_errors=True)


def test_a_run_joins_a_cluster_and_gives_the_local_rows(tmp_path: Path, cluster: str) -> None:
    local = tmp_path / "local"
    assert main(run_args(local, "--workers", "1", "--no-logs")) == 0
    joined = tmp_path / "joined"
    env = {**os.environ, "RAY_AUTH_MODE": "token"}  # what a cluster started by `ray start` asks for
    cmd = [
        sys.executable,
        "-m",
        "deltalane.cli",
        *run_args(joined, "--executor", "ray", "--address", cluster),
    ]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "Connected to Ray cluster" in r.stderr  # it joined rather than starting its own runtime
    mine, theirs = read_jsonl(joined / "episodes.jsonl"), read_jsonl(local / "episodes.jsonl")
    assert len(mine) == 12
    strip = [{k: v for k, v in row.items() if k not in IGNORE} for row in mine]
    assert strip == [{k: v for k, v in row.items() if k not in IGNORE} for row in theirs]
    assert all((joined / row["log"]).is_file() for row in mine)  # the cluster's workers wrote the logs


def test_a_cluster_that_refuses_the_run_is_a_named_error(tmp_path: Path, cluster: str) -> None:
    """Without RAY_AUTH_MODE=token, Ray's default token authentication refuses an explicit address."""
    env = {k: v for k, v in os.environ.items() if k != "RAY_AUTH_MODE"}
    out = tmp_path / "refused"
    cmd = [sys.executable, "-m", "deltalane.cli", *run_args(out, "--executor", "ray", "--address", cluster)]
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 2, r.stderr
    assert f"--address {cluster}: no Ray cluster could be joined there" in r.stderr
    assert "RAY_AUTH_MODE=token" in r.stderr and "Traceback" not in r.stderr
