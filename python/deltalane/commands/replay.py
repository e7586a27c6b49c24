"""``deltalane replay LOG.mcap|RUN_DIR``: turn episode logs into Rerun recordings."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from deltalane.replay import read_episode, select_episodes

WEB_PORT = 9090


def add(sub) -> None:
    p = sub.add_parser(
        "replay",
        help="replay MCAP episode logs in Rerun (top view, risk vs Δ, clearances, events)",
        description="Replays one episode log, or from a run folder the episode --episode K (every "
        "planner's run of it in one recording, side by side), else every episode with a collision (else "
        "the first). Without --spawn or --serve-web the recording is saved as an .rrd beside each log "
        "(for --episode K of several planners: RUN/episode_K.rrd).",
    )
    p.add_argument("target", help="an episode .mcap file or a run folder")
    p.add_argument("--save", help="write the recording to this .rrd (several episodes: OUT-<episode>.rrd)")
    p.add_argument("--spawn", action="store_true", help="open a Rerun viewer and stream to it")
    p.add_argument(
        "--serve-web", action="store_true", help="serve a web viewer and keep serving until Ctrl-C"
    )
    p.add_argument(
        "--episode",
        type=int,
        metavar="K",
        help="replay the run's episode K (the number its file name ends with; one file per planner folder)",
    )
    p.set_defaults(func=run)


def _labels(logs: list[Path]) -> list[str]:
    """Distinct names of the logs: their paths below the folder they share, ``/`` as ``-``."""
    if len(logs) == 1:
        return [logs[0].stem]
    common = Path(os.path.commonpath([p.parent for p in logs]))
    return ["-".join(p.relative_to(common).with_suffix("").parts) for p in logs]


def _rrd_path(save: str | None, log: Path, label: str, several: bool) -> Path:
    if save is None:
        return log.with_suffix(".rrd")
    out = Path(save)
    return out.with_name(f"{out.stem}-{label}{out.suffix or '.rrd'}") if several else out


def _rerun_cli() -> str | None:
    """The ``rerun`` viewer installed beside this Python (a venv's bin), else ``None`` (PATH)."""
    here = Path(sys.executable).with_name("rerun")
    return str(here) if here.exists() else None


def _note(ep) -> str:
    """What the replay says of a log that is not ``ok`` (see ``deltalane logs check``)."""
    if ep.complete:
        return ""
    n = sum(ep.counts.values())
    if ep.status == "truncated":
        return f" (cut short: recovered {n} messages)"
    return f" ({ep.status}: {ep.error}; replayed the {n} messages read)"


def _recordings(target, episode: int | None, logs: list[Path], episodes: list) -> list[tuple]:
    """``(label, log beside which it is saved, [(prefix, episode), …])`` of each recording: with
    ``--episode K`` and several logs (one per planner folder), one recording of all of them, each
    below its folder's name; otherwise one recording per log."""
    if episode is not None and len(logs) > 1:
        common = Path(os.path.commonpath([p.parent for p in logs]))
        prefixes = [f"{'-'.join(p.parent.relative_to(common).parts) or p.stem}/" for p in logs]
        beside = Path(target) / f"episode_{episode}.mcap"
        return [(f"episode_{episode}", beside, list(zip(prefixes, episodes, strict=True)))]
    return [(label, log, [("", ep)]) for log, label, ep in zip(logs, _labels(logs), episodes, strict=True)]


def run(args) -> int:
    import rerun as rr

    from deltalane.replay import rerun_log

    logs = select_episodes(args.target, args.episode)
    # Every log is read (and refused if it is not an episode log) before any recording is made.
    episodes = [read_episode(log) for log in logs]
    groups = _recordings(args.target, args.episode, logs, episodes)
    several = len(groups) > 1
    save = args.save is not None or not (args.spawn or args.serve_web)
    server_uri = None
    saved = []
    recordings = []
    try:
        for label, log, members in groups:
            prefixes, eps = [p for p, _ in members], [e for _, e in members]
            bp = rerun_log.blueprint(eps, prefixes)
            rec = rerun_log.recording(eps[0], label)
            if args.spawn and not recordings:  # one viewer for every episode
                rr.spawn(connect=False, executable_path=_rerun_cli(), recording=rec)
            sinks = []
            if save:
                out = _rrd_path(args.save, log, label, several)
                out.parent.mkdir(parents=True, exist_ok=True)
                tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
                sinks.append(rr.FileSink(str(tmp)))
                saved.append((tmp, out))
            if args.spawn:
                sinks.append(rr.GrpcSink())
            if args.serve_web:
                if server_uri is None:  # one server for every episode
                    server = rr.GrpcServerSink()
                    server_uri = server.uri.replace("0.0.0.0", "127.0.0.1")
                    sinks.append(server)
                else:
                    sinks.append(rr.GrpcSink(server_uri))
            rec.set_sinks(*sinks, default_blueprint=bp)
            rec.send_recording_name(label)
            for prefix, ep in members:
                rerun_log.log_episode(rec, ep, prefix)
                where = f" as {prefix.rstrip('/')}" if prefix else ""
                print(f"replayed {ep.path}{where}: {len(ep.ego)} steps, {len(ep.events)} events{_note(ep)}")
            recordings.append(rec)
        for rec in recordings:
            rec.flush()
        for rec in recordings if not args.serve_web else []:
            rec.disconnect()
        for tmp, out in saved:
            tmp.replace(out)
            print(f"wrote {out}")
    finally:
        for tmp, _out in saved:  # left only if the recording failed
            tmp.unlink(missing_ok=True)
    if args.serve_web:
        rr.serve_web_viewer(web_port=WEB_PORT, connect_to=server_uri, open_browser=False)
        print(f"web viewer at http://127.0.0.1:{WEB_PORT} (data: {server_uri}); Ctrl-C to stop")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return 0
