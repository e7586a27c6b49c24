"""``deltalane logs check`` and ``deltalane replay`` on damaged and foreign files.

The logs are real: written by one ``deltalane run`` campaign in highway-env (3 sos episodes),
then damaged byte by byte. An episode log, as ``src/mcap_log/`` writes it, is: the magic, a
Header, a Metadata record, zstd chunks each followed by its message indexes, DataEnd (holding the
data section's CRC), the summary (schemas, channels, statistics, chunk and metadata indexes,
summary offsets), the Footer (holding the summary's CRC) and the magic again. Offsets below are
found from the footer and the summary's indexes, read with ``struct`` and the ``mcap`` reader.
"""

from __future__ import annotations

import json
import re
import shutil
import struct
import subprocess
import sys
import zlib
from collections import Counter
from pathlib import Path

import pytest
from deltalane.cli import main
from deltalane.replay import check_file
from mcap.opcode import Opcode
from mcap.reader import SeekingReader

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
MAGIC = b"\x89MCAP0\r\n"
FOOTER = 1 + 8 + 8 + 8 + 4  # opcode, length, summary_start, summary_offset_start, summary_crc


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("logs") / "run"
    argv = ["run", str(HIGHWAY), "--episodes", "3", "--planner", "sos", "--seed", "5"]
    assert main([*argv, "--out", str(out), "--no-progress"]) == 0
    return out


@pytest.fixture(scope="module")
def log(run_dir: Path) -> Path:
    """The first episode's log, intact."""
    return sorted(run_dir.rglob("*.mcap"))[0]


@pytest.fixture(scope="module")
def layout(log: Path) -> dict:
    """Where the parts of ``log`` are, and what it holds."""
    data = log.read_bytes()
    footer_start = len(data) - len(MAGIC) - FOOTER
    opcode, _length, summary_start, offsets, _crc = struct.unpack_from("<BQQQI", data, footer_start)
    assert opcode == Opcode.FOOTER and data.endswith(MAGIC)
    with open(log, "rb") as f:
        summary = SeekingReader(f).get_summary()
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    assert len(chunks) >= 3, "a log of several chunks"
    groups = {}  # the summary offset records: opcode of each group -> where it starts
    for at in range(offsets, footer_start, 26):
        opcode, _length, group, start, _group_length = struct.unpack_from("<BQBQQ", data, at)
        assert opcode == Opcode.SUMMARY_OFFSET
        groups[group] = start
    return {
        "size": len(data),
        "summary_start": summary_start,
        "footer_start": footer_start,
        "data_end": summary_start - 13,  # opcode, length 4, data_section_crc
        "statistics": groups[Opcode.STATISTICS],
        # each chunk's start, and its compressed records: the last bytes of its record
        "chunks": [
            (
                c.chunk_start_offset,
                c.chunk_start_offset + c.chunk_length - c.compressed_size,
                c.chunk_start_offset + c.chunk_length,
            )
            for c in chunks
        ],
        "messages": summary.statistics.message_count,
    }


def check(capsys, path: Path) -> tuple[int, str, str]:
    """``deltalane logs check PATH`` for one file: the exit code, the file's status and what is said of it."""
    code = main(["logs", "check", str(path)])
    out = capsys.readouterr().out
    m = re.search(rf"^(\w+) +{re.escape(str(path))}  (.*)$", out, re.M)
    assert m, out
    return code, m[1], m[2]


def damaged(tmp_path: Path, log: Path, name: str, at: int, mask: int = 0xFF) -> Path:
    """A copy of ``log`` with the byte at ``at`` XORed with ``mask``."""
    data = bytearray(log.read_bytes())
    data[at] ^= mask
    out = tmp_path / name
    out.write_bytes(data)
    return out


def test_an_intact_log_is_ok(capsys, log, layout):
    assert check(capsys, log) == (0, "ok", f"{layout['messages']} messages")


def test_a_flipped_byte_in_the_summary_is_corrupt(tmp_path, capsys, log, layout):
    # Used to report "ok": the summary's CRC was not checked.
    at = (layout["summary_start"] + layout["footer_start"]) // 2
    code, status, said = check(capsys, damaged(tmp_path, log, "summary.mcap", at))
    assert (code, status) == (1, "corrupt") and said.startswith("summary CRC mismatch")


@pytest.mark.parametrize(
    "field, offset",
    [("summary_start", 9), ("summary_offset_start", 17), ("summary_crc", 25), ("closing magic", FOOTER + 3)],
)
def test_a_flipped_byte_in_the_footer_is_corrupt(tmp_path, capsys, log, layout, field, offset):
    # A flip in summary_crc used to report "ok".
    at = layout["footer_start"] + offset
    code, status, said = check(capsys, damaged(tmp_path, log, "footer.mcap", at, mask=0x01))
    assert (code, status) == (1, "corrupt"), said


@pytest.mark.parametrize("k", [0, 1, -1])
def test_a_flipped_byte_in_a_chunks_records_is_corrupt(tmp_path, capsys, log, layout, k):
    # Used to report "truncated", as if the file had been cut there.
    chunk, start, end = layout["chunks"][k]
    code, status, said = check(capsys, damaged(tmp_path, log, "chunk.mcap", (start + end) // 2))
    assert (code, status) == (1, "corrupt")
    assert said.endswith(f"(in the record at byte {chunk})"), said


@pytest.mark.parametrize("offset, mask", [(0, 0x80), (1, 0x04), (1, 0x01), (8, 0x01)])
def test_the_data_end_record_between_the_two_crcs_is_checked(tmp_path, capsys, log, layout, offset, mask):
    # Neither CRC covers DataEnd's opcode and length: its length 4 flipped to 0 reads exactly as
    # before, and a flipped opcode hides the record (and with it the data section's CRC).
    at = layout["data_end"] + offset
    code, status, said = check(capsys, damaged(tmp_path, log, "data_end.mcap", at, mask))
    assert (code, status) == (1, "corrupt"), said


def test_a_file_appended_to_itself_is_corrupt(tmp_path, capsys, log, layout):
    # Used to report "ok": reading stopped at the first closing magic.
    twice = tmp_path / "twice.mcap"
    twice.write_bytes(log.read_bytes() * 2)
    code, status, said = check(capsys, twice)
    assert (code, status) == (1, "corrupt")
    assert said.startswith(f"{layout['size']} bytes follow the closing magic")


def test_a_summary_that_disagrees_with_the_records_is_corrupt(tmp_path, capsys, log, layout):
    # The statistics' message count raised by one and the summary's CRC recomputed, as a writer
    # that miscounts would leave it.
    data = bytearray(log.read_bytes())
    at = layout["statistics"] + 9  # after opcode and length: message_count
    struct.pack_into("<Q", data, at, struct.unpack_from("<Q", data, at)[0] + 1)
    crc_at = layout["footer_start"] + FOOTER - 4
    struct.pack_into("<I", data, crc_at, zlib.crc32(data[layout["summary_start"] : crc_at]))
    (bad := tmp_path / "miscounted.mcap").write_bytes(data)
    code, status, said = check(capsys, bad)
    n = layout["messages"]
    assert (code, status) == (1, "corrupt")
    assert said == f"the summary disagrees with the records: messages {n + 1} (read {n})"


@pytest.mark.parametrize(
    "where", ["leading magic", "header", "chunk", "data end", "summary", "footer", "closing magic"]
)
def test_a_file_cut_short_is_truncated_with_what_it_holds(tmp_path, capsys, log, layout, where):
    second_chunk = layout["chunks"][1][0]
    cut = {
        "leading magic": 8,
        "header": 12,
        "chunk": second_chunk + 100,
        "data end": layout["data_end"] + 5,
        "summary": layout["statistics"] + 20,
        "footer": layout["footer_start"] + 10,
        "closing magic": layout["size"] - 3,
    }[where]
    part = tmp_path / "cut.mcap"
    part.write_bytes(log.read_bytes()[:cut])
    code, status, said = check(capsys, part)
    assert (code, status) == (1, "truncated"), said
    recovered = int(re.match(r"recovered (\d+) messages", said)[1])
    assert recovered <= layout["messages"]
    if cut > layout["data_end"]:  # every chunk is complete
        assert recovered == layout["messages"]


def test_a_run_folder_reports_each_file_and_counts_the_kinds(tmp_path, capsys, run_dir, log):
    run = tmp_path / "run"
    shutil.copytree(run_dir, run)
    data = log.read_bytes()
    (run / "cut.mcap").write_bytes(data[: len(data) // 2])
    (run / "twice.mcap").write_bytes(data * 2)
    (run / "empty.mcap").write_bytes(b"")
    report = tmp_path / "check.json"
    assert main(["logs", "check", str(run), "--json", str(report)]) == 1
    out = capsys.readouterr().out
    # The run's episode logs and its run-level log are ok.
    assert (run / "run_log.mcap").is_file()
    assert "7 files: 4 ok, 3 not ok (1 corrupt, 1 truncated, 1 unreadable)" in out
    doc = json.loads(report.read_text())
    assert Counter(c["status"] for c in doc["checks"]) == {
        "ok": 4,
        "corrupt": 1,
        "truncated": 1,
        "unreadable": 1,
    }


def test_a_path_that_does_not_exist_exits_2(tmp_path, capsys):
    assert main(["logs", "check", str(tmp_path / "nowhere")]) == 2
    assert "nowhere: no such file or folder" in capsys.readouterr().err


FOREIGN = {
    "empty": (b"", "unreadable", "empty file"),
    "text": (b"episode 0 done\n" * 20, "unreadable", "no MCAP magic"),
    "random": (bytes(range(256)) * 7, "unreadable", "no MCAP magic"),
    "magic then random": (
        MAGIC + bytes((i * 131 + 7) % 256 for i in range(2000)),
        "corrupt",
        "in the record at byte 8",
    ),
}


@pytest.mark.parametrize("kind", FOREIGN)
def test_a_file_that_is_not_a_log_is_reported_as_such(tmp_path, capsys, kind):
    data, expected, said_part = FOREIGN[kind]
    (path := tmp_path / f"{kind.replace(' ', '_')}.mcap").write_bytes(data)
    code, status, said = check(capsys, path)
    assert (code, status) == (1, expected) and said_part in said, said


def test_no_single_byte_flip_is_ok(tmp_path, log, layout):
    # Every byte of a log is covered: the data section (from the leading magic to DataEnd) by its
    # CRC, chunk records also by each chunk's CRC, DataEnd's opcode and length by the framing
    # check, its CRC field by what it is compared with, the summary and the footer up to
    # summary_crc by the summary's CRC, summary_crc by what it is compared with, and the closing
    # magic by itself. So no flip, at every 97th byte, may read as "ok"; a flip in the leading
    # magic makes the file "unreadable", any other "corrupt" (the file still ends with the magic,
    # so it does not pass for one cut short).
    # (``check_file`` is what ``logs check`` prints, without the command line's start-up.)
    data = log.read_bytes()
    flipped = tmp_path / "flipped.mcap"
    seen: Counter = Counter()
    for at in range(0, len(data), 97):
        b = bytearray(data)
        b[at] ^= 0xFF
        flipped.write_bytes(b)
        status = check_file(flipped).status
        assert status == ("unreadable" if at < len(MAGIC) else "corrupt"), (at, status)
        seen[status] += 1
    assert seen["corrupt"] == len(range(0, len(data), 97)) - 1 and seen["corrupt"] > 500


def replay(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "deltalane.cli", "replay", *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize("kind", FOREIGN)
def test_replay_refuses_a_file_that_is_not_a_log(tmp_path, kind):
    # Used to write an empty recording and exit 0.
    data, _status, said_part = FOREIGN[kind]
    (path := tmp_path / "not_a_log.mcap").write_bytes(data)
    r = replay(str(path), "--save", str(tmp_path / "out.rrd"))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    what = "no episode messages" if kind == "magic then random" else said_part
    assert r.stderr.startswith(f"deltalane replay: {path}: ") and what in r.stderr, r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["not_a_log.mcap"]  # no recording, no temporary


def test_replay_of_a_run_folder_refuses_a_file_that_is_not_a_log(tmp_path, run_dir):
    run = tmp_path / "run"
    shutil.copytree(run_dir, run)
    junk = run / "episodes" / "sos" / "episode_000009.mcap"
    junk.write_bytes(b"")
    before = sorted(run.rglob("*"))
    r = replay(str(run))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip() == f"deltalane replay: {junk}: empty file"
    assert sorted(run.rglob("*")) == before  # no recording beside any log
