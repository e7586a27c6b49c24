"""Verifying episode logs: every record read back, chunk CRCs checked, counts against the summary."""

from __future__ import annotations

import json
import os
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from mcap.reader import NonSeekingReader, SeekingReader

OK, TRUNCATED, UNREADABLE = "ok", "truncated", "unreadable"
MAGIC = b"\x89MCAP0\r\n"


@dataclass
class FileCheck:
    """What ``check_file`` found: ``status`` is ``ok`` (complete, CRCs and counts agree),
    ``truncated`` (cut short or damaged: ``counts`` are the messages recovered before the damage)
    or ``unreadable`` (no MCAP magic: not an MCAP file, or empty)."""

    path: Path
    status: str
    counts: Counter = field(default_factory=Counter)
    error: str | None = None

    @property
    def messages(self) -> int:
        return sum(self.counts.values())

    def to_json(self) -> dict:
        return {
            "path": str(self.path),
            "status": self.status,
            "messages": self.messages,
            "counts": dict(sorted(self.counts.items())),
            "error": self.error,
        }


def _describe(e: BaseException) -> str:
    return f"{type(e).__name__}: {e}" if str(e) else type(e).__name__


def _summary_counts(path: Path) -> dict[int, int] | None:
    """Message counts per channel id from the summary's statistics, if the file has them."""
    with open(path, "rb") as f:
        summary = SeekingReader(f).get_summary()
    if summary is None or summary.statistics is None:
        return None
    return dict(summary.statistics.channel_message_counts)


def check_file(path: str | Path) -> FileCheck:
    """Reads every record of ``path`` linearly (the ``mcap`` reader's way to recover a file
    without a summary): a file that ends early keeps the messages of its complete chunks."""
    path = Path(path)
    counts: Counter = Counter()
    by_id: Counter = Counter()
    try:
        f = open(path, "rb")
    except OSError as e:
        return FileCheck(path, UNREADABLE, error=_describe(e))
    with f:
        head = f.read(len(MAGIC))
        if head != MAGIC:
            what = "empty file" if not head else f"no MCAP magic (starts with {head!r})"
            return FileCheck(path, UNREADABLE, error=what)
        f.seek(0)
        messages = NonSeekingReader(f, validate_crcs=True).iter_messages(log_time_order=False)
        while True:
            try:
                _schema, channel, message = next(messages)
            except StopIteration:
                break
            except Exception as e:  # the reader stops at the first damaged or missing record
                return FileCheck(path, TRUNCATED, counts, error=_describe(e))
            counts[channel.topic] += 1
            by_id[message.channel_id] += 1
    try:
        expected = _summary_counts(path)
    except Exception as e:
        return FileCheck(path, TRUNCATED, counts, error=f"summary: {_describe(e)}")
    if expected is not None and expected != dict(by_id):
        return FileCheck(
            path, TRUNCATED, counts, error=f"the summary counts {expected}, the file holds {dict(by_id)}"
        )
    return FileCheck(path, OK, counts)


def find_logs(root: str | Path) -> list[Path]:
    """``root`` itself if it is a file, else every ``*.mcap`` below it, sorted."""
    root = Path(root)
    if root.is_file():
        return [root]
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: no such file or folder")
    return sorted(p for p in root.rglob("*.mcap") if p.is_file())


def write_report(checks: list[FileCheck], out: str | Path) -> Path:
    """Writes the checks as JSON to ``out`` atomically (temporary file, then rename)."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    doc = {
        "files": len(checks),
        "ok": sum(c.status == OK for c in checks),
        "checks": [c.to_json() for c in checks],
    }
    tmp.write_text(json.dumps(doc, indent=1))
    tmp.replace(out)
    return out
