"""The row recorder of a running campaign and its progress bar."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tqdm import tqdm

from deltalane._core import clopper_pearson_interval
from deltalane.atomic import write_text_atomic
from deltalane.campaign.output import JsonlAppender, dumps, write_json_atomic, write_parquet_atomic

__all__ = ["SUMMARY_EVERY_S", "Progress", "Recorder"]

SUMMARY_EVERY_S = 5.0
"""[s] how often ``summary.json`` is refreshed during a run (and always at the end)."""


class Progress:
    """The progress bar: episodes done; per planner the episodes with a collision (a footprint
    overlap at some instant) so far, and their rate with its interval."""

    def __init__(self, total: int, names: list[str], label: str, confidence: float, enabled: bool) -> None:
        self.names = names
        self.confidence = confidence
        self.n = dict.fromkeys(names, 0)
        self.hits = dict.fromkeys(names, 0)
        self.enabled = enabled
        self.bar = tqdm(
            total=total, desc=label, unit="ep", file=sys.stderr, disable=not enabled, dynamic_ncols=True
        )

    def update(self, row: dict[str, Any]) -> None:
        p = row["planner"]
        self.n[p] += 1
        self.hits[p] += bool(row["footprint_overlap_any"])
        if not self.enabled:  # no bar: skip the intervals too
            return
        parts = []
        for name in self.names:
            n, h = self.n[name], self.hits[name]
            if n:
                lo, hi = clopper_pearson_interval(h, n, self.confidence)
                parts.append(f"{name} {h} coll {h / n:.3f} [{lo:.3f},{hi:.3f}]")
        self.bar.set_postfix_str(" | ".join(parts), refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


class Recorder:
    """Keeps each finished row: appended (and flushed) to ``episodes.jsonl``, counted by the progress
    bar, and ``summary.json`` refreshed every :data:`SUMMARY_EVERY_S` seconds."""

    def __init__(self, run_dir: Path, summary_of: Callable[[list, bool], dict], progress: Progress) -> None:
        self.run_dir = run_dir
        self.rows: list[dict[str, Any]] = []
        self._lines: dict[int, str] = {}  # the line appended for each row (by id): not dumped twice
        self.summary_of = summary_of
        self.progress = progress
        self.out = JsonlAppender(run_dir / "episodes.jsonl")
        self.last_summary = time.perf_counter()

    def __call__(self, row: dict[str, Any]) -> None:
        self._lines[id(row)] = self.out.append(row)
        self.rows.append(row)
        self.progress.update(row)
        if time.perf_counter() - self.last_summary >= SUMMARY_EVERY_S:
            write_json_atomic(self.run_dir / "summary.json", self.summary_of(self.rows, False))
            self.last_summary = time.perf_counter()

    def finish(self, order: dict[str, int], interrupted: bool) -> tuple[list[dict[str, Any]], dict]:
        """Rewrites ``episodes.jsonl`` in (planner, k) order, writes the same rows to
        ``episodes.parquet`` and writes ``summary.json``."""
        self.out.close()
        self.progress.close()
        self.rows.sort(key=lambda r: (order[r["planner"]], r["k"]))
        lines = (self._lines.get(id(r)) or dumps(r) + "\n" for r in self.rows)  # rows of a resume: dumped
        write_text_atomic(self.run_dir / "episodes.jsonl", "".join(lines))
        write_parquet_atomic(self.run_dir / "episodes.parquet", self.rows)
        summary = self.summary_of(self.rows, interrupted)
        write_json_atomic(self.run_dir / "summary.json", summary)
        return self.rows, summary
