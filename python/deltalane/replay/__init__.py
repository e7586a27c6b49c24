"""Episode logs: reading the MCAP files written by ``deltalane._core.EpisodeWriter``, checking
them, and replaying them into Rerun.

One MCAP file per episode (standard schemas: ``foxglove.SceneUpdate`` vehicle cubes and lines,
``foxglove.FrameTransform`` world → ego, ``foxglove.PointCloud`` outlines, plan, paths and contours
in the frame ``world``; ``std_msgs/msg/Float64MultiArray`` scalar series; ``foxglove.Log`` events;
the ROS 2 ``deltalane_msgs/msg/EpisodeMeta`` on ``/episode/meta``), so ``rerun LOG.mcap``, Foxglove
(with ``docs/foxglove-layout.json``) and the ``mcap`` packages' standard decoders read them as
they are.
"""

from __future__ import annotations

from pathlib import Path

from deltalane.campaign.episode_log import RUN_LOG
from deltalane.replay.check import FileCheck, check_file, find_logs, write_report
from deltalane.replay.episode import (
    Episode,
    Event,
    Footprint,
    Series,
    has_collision,
    read_episode,
    read_events,
)

__all__ = [
    "Episode",
    "Event",
    "FileCheck",
    "Footprint",
    "Series",
    "check_file",
    "find_logs",
    "read_episode",
    "read_events",
    "has_collision",
    "select_episodes",
    "write_report",
]


def _episode_number(path: Path) -> int | None:
    """The number the file name ends with (``episode_0007.mcap`` → 7), if any."""
    digits = ""
    for c in reversed(path.stem):
        if not c.isdigit():
            break
        digits = c + digits
    return int(digits) if digits else None


def select_episodes(target: str | Path, episode: int | None = None) -> list[Path]:
    """The logs to replay from ``target`` (a log file or a run folder): with ``episode = K`` the files
    whose names end with the number K (one per planner subfolder of a run: pass the planner's folder
    for just one); otherwise every episode whose events mention a collision, or the first episode
    when none does."""
    logs = [p for p in find_logs(target) if p.name != RUN_LOG]
    if not logs:
        raise FileNotFoundError(f"{target}: no .mcap episode logs found")
    if episode is not None:
        chosen = [p for p in logs if _episode_number(p) == episode]
        if not chosen:
            have = sorted({n for n in map(_episode_number, logs) if n is not None})
            raise FileNotFoundError(f"{target}: no episode log numbered {episode} (have {have})")
        return chosen
    if len(logs) == 1:
        return logs
    collisions = [p for p in logs if has_collision(read_events(p))]
    return collisions or logs[:1]
