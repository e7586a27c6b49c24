"""``deltalane run --executor ray --address``: joining a Ray cluster started apart, as a user does.

The module starts its own one-node cluster (``ray start --head --block`` in a session of its
own) with token authentication and a token made for it, in a HOME of its own, and stops exactly
that cluster at the end, by process id: it needs no ``~/.ray/auth_token`` and leaves none, and
no other Ray process of the machine is touched. (It used to rely on a token left in ``~/.ray``
by an earlier run, so it failed on a fresh machine, and stopped the cluster with Ray's own stop
command, which ends every Ray process of the machine.) Each run is a subprocess with a HOME of its own too:
what a user has in theirs does not count.
"""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
from deltalane.campaign import read_jsonl
from deltalane.cli import main
from processes import descendants, kill, process, session, wait_gone

pytest.importorskip("ray")

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
RAY = Path(sys.executable).with_name("ray")
IGNORE = {"wall_time", "planning_time", "log"}  # wall-clock fields, and the log paths (runs differ)
START_WITHIN_S = 120.0
STOP_WITHIN_S = 30.0  # `ray start --block` drains for up to 30 s on SIGTERM


def run_args(out: Path, *extra: str) -> list[str]:
    return [
        "run", str(HIGHWAY), "--seed", "3", "--episodes", "6", "--planner", "sos", "mean",
        "--out", str(out), "--no-progress", *extra,
    ]  # fmt: skip


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def clean_env(home: Path, **extra: str) -> dict[str, str]:
    """This process's environment without Ray's authentication variables, with ``home`` as HOME."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_AUTH")}
    return {**env, "HOME": str(home), **extra}


@dataclass
class Cluster:
    address: str
    token: str


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Cluster]:
    """A one-node Ray cluster with token authentication; its GCS address and token."""
    port, token = free_port(), secrets.token_hex(32)  # a token as `ray get-auth-token --generate` makes
    home = tmp_path_factory.mktemp("cluster-home")
    temp = tempfile.mkdtemp(prefix="dlray", dir="/tmp")  # short: Ray's socket paths must fit
    log = tmp_path_factory.mktemp("cluster-log") / "ray-start.log"
    start = [
        str(RAY), "start", "--head", "--block", f"--port={port}", "--num-cpus=2",
        "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp}",
    ]  # fmt: skip
    env = clean_env(home, RAY_AUTH_MODE="token", RAY_AUTH_TOKEN=token)
    with open(log, "w") as out:
        head = subprocess.Popen(start, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + START_WITHIN_S
        while "Ray runtime started" not in log.read_text():
            assert head.poll() is None and time.monotonic() < deadline, log.read_text()
            time.sleep(0.2)
        yield Cluster(f"127.0.0.1:{port}", token)
    finally:
        # everything `ray start` started: its descendants, and whatever of its session outlived its parent
        started = descendants(head.pid) | session(head.pid) | {process(head.pid)} - {None}
        stopped = time.monotonic()
        head.send_signal(signal.SIGTERM)  # `ray start --block` stops its processes
        left = wait_gone(started, STOP_WITHIN_S)
        kill(left)  # what did not stop by then, by pid
        left = wait_gone(started, 10)
        head.wait(10)
        print(f"\nthe cluster's {len(started)} processes stopped in {time.monotonic() - stopped:.1f} s")
        shutil.rmtree(temp, ignore_errors=True)
        assert left == set(), f"processes of the cluster still alive: {left}"


def join(out: Path, home: Path, **env: str) -> subprocess.CompletedProcess:
    """``deltalane run … --executor ray --address <cluster>`` by a user whose HOME is ``home``."""
    cmd = [
        sys.executable,
        "-m",
        "deltalane.cli",
        *run_args(out, "--executor", "ray", "--address", env.pop("address")),
    ]
    return subprocess.run(cmd, capture_output=True, text=True, env=clean_env(home, **env), timeout=600)


@pytest.mark.parametrize("where", ["~/.ray/auth_token", "RAY_AUTH_TOKEN"])
def test_a_run_joins_a_cluster_with_its_token_and_gives_the_local_rows(
    tmp_path: Path, cluster: Cluster, where: str
) -> None:
    """With the cluster's token in the user's ``~/.ray/auth_token`` or in ``RAY_AUTH_TOKEN``, and
    no RAY_AUTH_MODE: the run sets it (Ray does so by itself only for a cluster it finds)."""
    local = tmp_path / "local"
    assert main(run_args(local, "--workers", "1", "--no-logs")) == 0
    home = tmp_path / "home"
    if where == "RAY_AUTH_TOKEN":
        home.mkdir()
        extra = {"RAY_AUTH_TOKEN": cluster.token}
    else:
        (home / ".ray").mkdir(parents=True)
        (home / ".ray" / "auth_token").write_text(cluster.token)
        extra = {}
    joined = tmp_path / "joined"
    r = join(joined, home, address=cluster.address, **extra)
    assert r.returncode == 0, r.stderr
    assert "Connected to Ray cluster" in r.stderr  # it joined rather than starting its own runtime
    mine, theirs = read_jsonl(joined / "episodes.jsonl"), read_jsonl(local / "episodes.jsonl")
    assert len(mine) == 12
    strip = [{k: v for k, v in row.items() if k not in IGNORE} for row in mine]
    assert strip == [{k: v for k, v in row.items() if k not in IGNORE} for row in theirs]
    assert all((joined / row["log"]).is_file() for row in mine)  # the cluster's workers wrote the logs


@pytest.mark.parametrize(
    "user",
    [
        "no token anywhere",  # Ray retries for about 20 s, then gives up
        "RAY_AUTH_MODE=token without a token",  # Ray's AuthenticationError, which used to be a traceback
    ],
)
def test_a_cluster_that_refuses_the_run_is_a_named_error(tmp_path: Path, cluster: Cluster, user: str) -> None:
    home = tmp_path / "home"
    home.mkdir()
    extra = {
        "no token anywhere": {},
        "RAY_AUTH_MODE=token without a token": {"RAY_AUTH_MODE": "token"},
    }[user]
    r = join(tmp_path / "refused", home, address=cluster.address, **extra)
    assert r.returncode == 2, r.stderr
    assert f"--address {cluster.address}: no Ray cluster could be joined there" in r.stderr
    assert "RAY_AUTH_TOKEN or in ~/.ray/auth_token" in r.stderr and "RAY_AUTH_MODE=token" in r.stderr
    assert "Traceback" not in r.stderr
    assert not (home / ".ray").exists()  # no token was made for the user
