"""Processes by id, read from /proc: the tests end and wait for only the processes they started.

A process is known by (pid, start time): a pid that comes back for another process after
its own ended is not taken for it.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

Process = tuple[int, int]
"""(pid, start time in clock ticks since boot)."""


def _stat(pid: int) -> tuple[int, int, int] | None:
    """(parent pid, session id, start time) of ``pid``, or None when it is gone (a zombie counts as gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    if fields[0] in ("Z", "X"):
        return None
    return int(fields[1]), int(fields[3]), int(fields[19])


def _everyone() -> dict[int, tuple[int, int, int]]:
    """:func:`_stat` of every living process."""
    found = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            stat = _stat(int(entry))
            if stat is not None:
                found[int(entry)] = stat
    return found


def process(pid: int) -> Process | None:
    """``pid`` as a :data:`Process`, or None when it is gone."""
    stat = _stat(pid)
    return None if stat is None else (pid, stat[2])


def descendants(pid: int) -> set[Process]:
    """The living descendants of ``pid`` (children, their children, …), by their parent links now."""
    children: dict[int, list[Process]] = {}
    for child, (parent, _, start) in _everyone().items():
        children.setdefault(parent, []).append((child, start))
    found: set[Process] = set()
    todo = [pid]
    while todo:
        for child in children.get(todo.pop(), []):
            if child not in found:
                found.add(child)
                todo.append(child[0])
    return found


def session(sid: int) -> set[Process]:
    """The living processes of session ``sid`` (a process started in it keeps it when its parent ends)."""
    return {(pid, start) for pid, (_, s, start) in _everyone().items() if s == sid}


def alive(p: Process) -> bool:
    """Whether ``p`` is still running (its pid alive, with its start time)."""
    return process(p[0]) == p


def wait_gone(processes: set[Process], timeout: float) -> set[Process]:
    """Waits until every one of ``processes`` has ended, at most ``timeout`` seconds; those still alive."""
    deadline = time.monotonic() + timeout
    left = {p for p in processes if alive(p)}
    while left and time.monotonic() < deadline:
        time.sleep(0.05)
        left = {p for p in left if alive(p)}
    return left


def kill(processes: set[Process], sig: int = signal.SIGKILL) -> None:
    """Sends ``sig`` to each of ``processes`` that is still the process it was."""
    for p in processes:
        if alive(p):
            try:
                os.kill(p[0], sig)
            except ProcessLookupError:
                pass
