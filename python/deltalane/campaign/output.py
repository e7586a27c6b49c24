"""A campaign's run folder: creating it without overwriting, atomic JSON writes, jsonl appends.

Layout of a run folder (see :mod:`deltalane.campaign` and ``docs/outputs.md``):
``run.json`` (the configuration and the plans, written at the start),
``episodes.jsonl`` (one row per finished episode, appended and flushed as it
finishes, rewritten in (planner, k) order at the end), ``episodes.parquet``
(the same rows at the end, with the nested fields flattened: :func:`flat_row`),
``summary.json`` (written atomically: a reader never sees half a file) and
``episodes/`` (one MCAP log per episode).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any, TextIO

from deltalane._core import DeltalaneError
from deltalane.atomic import write_bytes_atomic, write_text_atomic

__all__ = [
    "JsonlAppender",
    "FLATTENED",
    "dumps",
    "flat_row",
    "new_run_dir",
    "numbered_rows",
    "read_jsonl",
    "type_problem",
    "write_json_atomic",
    "write_jsonl_atomic",
    "write_parquet_atomic",
]

FLATTENED = ("eta", "min_clearance", "overlap_instants")
"""The row fields that are objects ({name: value}); the parquet file has one column
``<field>.<name>`` for each of their keys."""


def dumps(obj: Any, indent: int | None = None) -> str:
    """Strict JSON (no NaN or infinity: they are not JSON)."""
    return json.dumps(obj, allow_nan=False, indent=indent)


def new_run_dir(out: str | os.PathLike[str] | None, scenario_name: str, now: float | None = None) -> Path:
    """Creates and returns a fresh run folder, never reusing an existing path.

    ``out`` None: ``logs/<scenario_name>-<YYYYmmdd-HHMMSS>`` (local time of
    ``now``, seconds since the epoch, default the current time). If the folder
    (or any file of that name) exists, ``-2``, ``-3``, … is appended until a
    new one is created (``mkdir`` without ``exist_ok``, so two runs started at
    once cannot share one).
    """
    if out is None:
        stamp = time.strftime("%Y%m%d-%H%M%S", time.localtime(now))
        base = Path("logs") / f"{scenario_name}-{stamp}"
    else:
        base = Path(out)
        if not base.name:
            raise DeltalaneError(f"--out={str(out)!r}: expected a folder path")
    try:
        base.parent.mkdir(parents=True, exist_ok=True)
        for n in range(1, 10_000):
            path = base if n == 1 else base.with_name(f"{base.name}-{n}")
            try:
                path.mkdir()
            except FileExistsError:
                continue
            return path
    except OSError as e:  # a file on the way, no permission, a read-only disk
        raise DeltalaneError(
            f"--out={str(base)!r}: cannot make the run folder ({e}); expected a folder path"
        ) from None
    raise DeltalaneError(f"--out={str(base)!r}: 10 000 folders of that name exist already")


def write_json_atomic(path: str | os.PathLike[str], obj: Any) -> Path:
    """Writes ``obj`` as indented JSON to ``path`` through a temporary file and a rename."""
    return write_text_atomic(path, dumps(obj, indent=1) + "\n")


def write_jsonl_atomic(path: str | os.PathLike[str], rows: Iterable[dict[str, Any]]) -> Path:
    """Replaces ``path`` by one JSON line per row, atomically."""
    return write_text_atomic(path, "".join(dumps(r) + "\n" for r in rows))


def flat_row(row: dict[str, Any]) -> dict[str, Any]:
    """``row`` with each field of :data:`FLATTENED` replaced by one key ``<field>.<name>`` per key."""
    out: dict[str, Any] = {}
    for key, value in row.items():
        if key in FLATTENED and isinstance(value, dict):
            out.update((f"{key}.{name}", v) for name, v in value.items())
        else:
            out[key] = value
    return out


def write_parquet_atomic(path: str | os.PathLike[str], rows: Iterable[dict[str, Any]]) -> Path:
    """Replaces ``path`` by a parquet file of the rows, flattened (:func:`flat_row`), atomically.

    Column types are pyarrow's inference (integers, doubles, booleans, strings, lists of
    integers; a column with no value in any row is of type null)."""
    import pyarrow as pa  # imported when a run ends, not when the CLI starts
    import pyarrow.parquet as pq

    flat = [flat_row(r) for r in rows]
    columns: dict[str, None] = {}
    for r in flat:
        columns.update(dict.fromkeys(r))
    table = pa.Table.from_pylist(flat, schema=None) if flat else pa.table({})
    if flat:
        table = table.select(list(columns))
    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    return write_bytes_atomic(path, sink.getvalue().to_pybytes())


def type_problem(name: str, value: Any, types: tuple[type, ...]) -> str | None:
    """``name=value: expected …`` if ``value`` (read from JSON) is none of ``types``, else None.

    A JSON ``true`` is not a number here, though Python's ``bool`` is an ``int``."""
    if isinstance(value, types) and (bool in types or not isinstance(value, bool)):
        return None
    kinds = " or ".join("null" if t is type(None) else t.__name__ for t in types)
    return f"{name}={value!r}: expected {kinds}"


def read_jsonl(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The rows of a jsonl file (see :func:`numbered_rows`)."""
    return [row for _, row in numbered_rows(path)]


def numbered_rows(path: str | os.PathLike[str]) -> Iterator[tuple[int, dict[str, Any]]]:
    """(line number, row) for each JSON object of a jsonl file, one a line.

    A last line without its newline that is not JSON is skipped: the row a run killed in the middle
    of an append left (a row is written in one go, its newline last). Any other line that is not a
    JSON object (NaN and infinity are not JSON) is a :class:`~deltalane.DeltalaneError` naming the
    file and the line.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise DeltalaneError(
            f"{path}: not UTF-8 text (byte {e.start}); expected one JSON object per line"
        ) from None
    lines = text.split("\n")
    for i, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line, parse_constant=_not_json)
        except json.JSONDecodeError as e:
            if i == len(lines):  # after the last newline: cut short
                return
            raise DeltalaneError(
                f"{path}: line {i}: not JSON ({e.msg} at column {e.colno}); expected one JSON object per line"
            ) from None
        except _NotJson as e:
            raise DeltalaneError(f"{path}: line {i}: {e}; expected one JSON object per line") from None
        if not isinstance(row, dict):
            raise DeltalaneError(
                f"{path}: line {i}: a JSON {type(row).__name__}; expected one JSON object per line"
            )
        yield i, row


class _NotJson(ValueError):
    pass


def _not_json(name: str) -> Any:
    raise _NotJson(f"{name} is not a JSON number")


class JsonlAppender:
    """Appends JSON rows to a file, one line each, flushed after every row.

    A run stopped by Ctrl-C (or killed) keeps every row appended before; use
    it as a context manager or call :meth:`close`.
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self._file: TextIO | None = open(self.path, "a", encoding="utf-8")
        self.count = 0

    def append(self, row: dict[str, Any]) -> str:
        """Appends ``row`` as one line and flushes it; returns the line written."""
        if self._file is None:
            raise DeltalaneError(f"{self.path}: appending to a closed episodes file")
        line = dumps(row) + "\n"
        self._file.write(line)
        self._file.flush()
        self.count += 1
        return line

    def close(self) -> None:
        if self._file is not None:
            self._file.flush()
            os.fsync(self._file.fileno())
            self._file.close()
            self._file = None

    def __enter__(self) -> JsonlAppender:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
