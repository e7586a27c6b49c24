"""A campaign killed with SIGKILL leaves no process behind, and its rows can still be resumed.

SIGKILL of the ``deltalane run`` process alone (not its process group) used to leave its
fork server, the resource tracker and both workers alive (about 380 MB) for a minute and more:
a worker is a child of the fork server and waited on its task queue forever, and the fork server
and the resource tracker live as long as a worker holds their pipes.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from deltalane.campaign import read_jsonl
from deltalane.cli import main
from processes import descendants, kill, wait_gone

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
EPISODES = 400  # about a second with 2 workers on an idle machine: still running when it is killed
GONE_WITHIN_S = 10.0


def test_killing_the_run_ends_its_workers_and_keeps_its_rows(tmp_path: Path) -> None:
    out = tmp_path / "run"
    cmd = [
        sys.executable, "-m", "deltalane.cli", "run", str(HIGHWAY), "--episodes", str(EPISODES),
        "--workers", "2", "--no-logs", "--no-progress", "--out", str(out),
    ]  # fmt: skip
    run = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    episodes = out / "episodes.jsonl"
    deadline = time.monotonic() + 120
    family: set = set()
    try:
        # the workers are running once rows come in: the fork server, the resource tracker, 2 workers
        while time.monotonic() < deadline and run.poll() is None:
            family = descendants(run.pid)
            if len(family) >= 4 and episodes.exists() and len(episodes.read_text().splitlines()) >= 5:
                break
            time.sleep(0.05)
        assert run.poll() is None, f"the run ended before it could be killed: {run.stderr.read()}"
        assert len(family) >= 4, family
        os.kill(run.pid, signal.SIGKILL)
        killed = time.monotonic()
        run.wait(10)
        left = wait_gone(family, GONE_WITHIN_S)
        took = time.monotonic() - killed
    finally:
        kill(family)  # only if the test failed: what it started, by pid
        if run.poll() is None:
            run.kill()
        run.wait()
        run.stderr.close()
    assert left == set(), f"still alive {GONE_WITHIN_S} s after the kill: {left}"
    print(f"\nall {len(family)} processes of the killed run gone {took:.2f} s after SIGKILL")

    kept = read_jsonl(episodes)  # a last line cut short by the kill is dropped
    assert 5 <= len(kept) < EPISODES
    assert main(["run", "--resume", str(out), "--no-progress", "--workers", "2"]) == 0
    rows = read_jsonl(episodes)
    assert [(r["planner"], r["k"]) for r in rows] == [("sos", k) for k in range(EPISODES)]
    assert all(r in rows for r in kept)  # the rows written before the kill were kept as they were
    assert json.loads((out / "summary.json").read_text())["complete"]
