"""Verifying episode logs: one linear pass over every record of a file, with every checksum MCAP
has and the summary's counts compared with what the pass read.

The ``mcap`` package's ``StreamReader`` (``validate_crcs=True``) checks the magic at the start,
each chunk's CRC (of its uncompressed records) and the data section's CRC (``DataEnd``), and reads
the footer and the closing magic. What it does not check is done here: the summary section's CRC
(``Footer.summary_crc``, over the summary and the footer up to that field), that nothing follows
the closing magic, the framing of the ``DataEnd`` record (covered by neither CRC) and where the
summary starts, and the summary's statistics and chunk indexes against the records read.
"""

from __future__ import annotations

import json
import os
import struct
import zlib
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from mcap.opcode import Opcode
from mcap.records import (
    Attachment,
    Channel,
    Chunk,
    ChunkIndex,
    DataEnd,
    Footer,
    Message,
    Metadata,
    Schema,
    Statistics,
)
from mcap.stream_reader import StreamReader, breakup_chunk

OK, TRUNCATED, CORRUPT, UNREADABLE = "ok", "truncated", "corrupt", "unreadable"
MAGIC = b"\x89MCAP0\r\n"
FOOTER_BYTES = 1 + 8 + 8 + 8 + 4  # opcode, length, summary_start, summary_offset_start, summary_crc
# A chunk's uncompressed size is read from the file before it is decompressed into a buffer of
# that size: refuse sizes far above the writer's chunks (64 KiB, closed at step boundaries).
MAX_CHUNK_BYTES = 256 * 2**20
_OPCODES = {int(o) for o in Opcode}


class LogDamage(Exception):
    """A disagreement found while reading a log (reported as ``corrupt``)."""


@dataclass
class FileCheck:
    """What ``check_file`` found. ``status`` is one of

    - ``ok``: complete; every CRC, the framing and the summary's counts agree with the records;
    - ``truncated``: the file ends early (e.g. the episode in progress when a run was killed) and
      what it holds is intact: ``counts`` are the messages of its complete chunks;
    - ``corrupt``: a CRC mismatch, bytes after the closing magic, a summary that disagrees with the
      records, or a record that does not parse; ``counts`` are the messages read before it;
    - ``unreadable``: not an MCAP file (empty, no MCAP magic) or not readable at all.

    ``error`` says what is wrong (``None`` when ok)."""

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


class _Pass:
    """The records of one linear pass, and what the summary is checked against."""

    def __init__(self, on_message: Callable[[Channel, Message], None] | None):
        self.on_message = on_message
        self.schemas: set[int] = set()
        self.channels: dict[int, Channel] = {}
        self.by_id: Counter = Counter()
        self.counts: Counter = Counter()  # by topic
        self.times: list[int] = []  # [first, last] log time
        self.chunks = 0
        self.chunk_indexes = 0
        self.metadata = 0
        self.attachments = 0
        self.statistics: Statistics | None = None
        self.data_end: tuple[int, int] | None = None  # where the DataEnd record starts and ends
        self.footer: tuple[Footer, int] | None = None  # the footer and where it starts

    def add(self, record, start: int, end: int) -> None:
        in_summary = self.data_end is not None
        if isinstance(record, Chunk):
            if record.uncompressed_size > MAX_CHUNK_BYTES:
                raise LogDamage(
                    f"a chunk claims {record.uncompressed_size} uncompressed bytes "
                    f"(at most {MAX_CHUNK_BYTES} are read)"
                )
            for r in breakup_chunk(record, validate_crc=True):
                self.add(r, start, end)
            self.chunks += 1
        elif isinstance(record, Schema) and not in_summary:
            self.schemas.add(record.id)
        elif isinstance(record, Channel) and not in_summary:
            if record.schema_id != 0 and record.schema_id not in self.schemas:
                raise LogDamage(
                    f"channel {record.topic} names schema {record.schema_id}, not defined before it"
                )
            self.channels[record.id] = record
        elif isinstance(record, Message):
            channel = self.channels.get(record.channel_id)
            if channel is None:
                raise LogDamage(f"a message on channel {record.channel_id}, not defined before it")
            self.by_id[record.channel_id] += 1
            self.counts[channel.topic] += 1
            t = record.log_time
            self.times = [min(t, self.times[0]), max(t, self.times[1])] if self.times else [t, t]
            if self.on_message is not None:
                self.on_message(channel, record)
        elif isinstance(record, DataEnd):
            if in_summary:
                raise LogDamage(f"a second DataEnd record at byte {start}")
            self.data_end = (start, end)
        elif isinstance(record, Metadata) and not in_summary:
            self.metadata += 1
        elif isinstance(record, Attachment) and not in_summary:
            self.attachments += 1
        elif isinstance(record, Statistics) and in_summary:
            self.statistics = record
        elif isinstance(record, ChunkIndex) and in_summary:
            self.chunk_indexes += 1
        elif isinstance(record, Footer):
            self.footer = (record, start)


def _read_at(f, offset: int, n: int) -> bytes:
    f.seek(offset)
    return f.read(n)


def _cut_inside(f, start: int, size: int, p: _Pass) -> bool:
    """Whether the file ends inside the record that starts at ``start``, as a file being written
    does when its writer is killed: a record of a known kind (the first one a Header) that runs
    past the end (while it is written, a chunk's length is ``2**64 - 1``), or, after the footer,
    the first bytes of the closing magic."""
    rest = _read_at(f, start, 9)
    if p.footer is not None:
        return len(rest) < len(MAGIC) and MAGIC.startswith(rest)
    if len(rest) < 9:
        return len(rest) == 0 or _known(rest[0], start)
    return _known(rest[0], start) and start + 9 + struct.unpack_from("<Q", rest, 1)[0] > size


def _known(opcode: int, start: int) -> bool:
    if start == len(MAGIC):
        return opcode == Opcode.HEADER
    return opcode in _OPCODES


def _check_tail(f, size: int, p: _Pass) -> None:
    """What the reader leaves unchecked once it has read the closing magic (see the module)."""
    end = f.tell()
    if end != size:
        raise LogDamage(f"{size - end} bytes follow the closing magic at byte {end - len(MAGIC)}")
    if p.data_end is None:
        raise LogDamage("no DataEnd record")
    footer, footer_start = p.footer
    # The DataEnd record lies between the two CRCs: its framing is checked here. (``start`` is
    # where the record read before it ended: the writer puts a message index there.)
    start, stop = p.data_end
    opcode, length = struct.unpack("<BQ", _read_at(f, start, 9))
    if opcode != Opcode.DATA_END or length < 4 or 9 + length != stop - start:
        raise LogDamage(f"the DataEnd record at byte {start} has opcode {opcode:#04x} and length {length}")
    summary_start = footer.summary_start or footer_start
    if summary_start != stop:
        raise LogDamage(
            f"the footer puts the summary at byte {summary_start}, the data section ends at {stop}"
        )
    if footer.summary_crc != 0:
        crc = zlib.crc32(_read_at(f, summary_start, footer_start + FOOTER_BYTES - 4 - summary_start))
        if crc != footer.summary_crc:
            raise LogDamage(
                f"summary CRC mismatch: the footer says {footer.summary_crc}, the summary has {crc}"
            )
    s = p.statistics
    if s is None:
        return
    read = {
        "messages": sum(p.by_id.values()),
        "chunks": p.chunks,
        "channels": len(p.channels),
        "schemas": len(p.schemas),
        "chunk indexes": p.chunk_indexes,
        "metadata records": p.metadata,
        "attachments": p.attachments,
    }
    claimed = {
        "messages": s.message_count,
        "chunks": s.chunk_count,
        "channels": s.channel_count,
        "schemas": s.schema_count,
        "chunk indexes": s.chunk_count,
        "metadata records": s.metadata_count,
        "attachments": s.attachment_count,
    }
    if p.times and s.message_count:
        read["first and last log times"] = p.times
        claimed["first and last log times"] = [s.message_start_time, s.message_end_time]
    per_channel = {k: n for k, n in s.channel_message_counts.items() if n}
    if per_channel != dict(p.by_id):
        read["messages per channel"], claimed["messages per channel"] = (
            dict(sorted(p.by_id.items())),
            per_channel,
        )
    wrong = [f"{what} {claimed[what]} (read {read[what]})" for what in read if read[what] != claimed[what]]
    if wrong:
        raise LogDamage("the summary disagrees with the records: " + "; ".join(wrong))


def check_file(path: str | Path, on_message: Callable[[Channel, Message], None] | None = None) -> FileCheck:
    """Reads every record of ``path`` in one linear pass (the ``mcap`` reader's way to recover a
    file without a summary), checking as it goes (see the module), and calls
    ``on_message(channel, message)`` for each message read. A file that ends early without damage
    is ``truncated`` and keeps the messages of its complete chunks; a check that fails is
    ``corrupt``, and says what and at which byte."""
    path = Path(path)
    try:
        f = open(path, "rb")
    except OSError as e:
        return FileCheck(path, UNREADABLE, error=_describe(e))
    with f:
        size = os.fstat(f.fileno()).st_size
        head = f.read(len(MAGIC))
        if head != MAGIC:
            what = "empty file" if not head else f"no MCAP magic (starts with {head!r}): not an MCAP file"
            return FileCheck(path, UNREADABLE, error=what)
        # A file that ends with the magic says it is complete: if it ends early, it is damaged.
        ends_closed = size >= 2 * len(MAGIC) + FOOTER_BYTES and _read_at(f, size - len(MAGIC), 8) == MAGIC
        f.seek(0)
        p = _Pass(on_message)
        # No record can be longer than the file: a damaged length fails before it is read.
        records = StreamReader(f, emit_chunks=True, validate_crcs=True, record_size_limit=size).records
        start = len(MAGIC)  # where the record being read starts
        try:
            for record in records:
                p.add(record, start, f.tell())
                start = f.tell()
            _check_tail(f, size, p)
        except Exception as e:  # the reader's errors (CRC, parsing, end of file) and LogDamage
            if not ends_closed and _cut_inside(f, start, size, p):
                inside = f", inside the record at byte {start}" if start < size else ""
                return FileCheck(path, TRUNCATED, p.counts, f"cut short at byte {size}{inside}")
            what = str(e) if isinstance(e, LogDamage) else f"{_describe(e)} (in the record at byte {start})"
            return FileCheck(path, CORRUPT, p.counts, what)
    return FileCheck(path, OK, p.counts)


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
