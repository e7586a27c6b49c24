"""``deltalane.atomic.write_text_atomic``: the one way files are replaced (run.json, summaries,
calibration files, reports)."""

from __future__ import annotations

import pytest
from deltalane.atomic import write_text_atomic


def test_a_write_replaces_the_whole_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "out" / "summary.json"  # the folder is made
    assert write_text_atomic(path, "first\n") == path
    write_text_atomic(path, "second, longer than the first\n")
    assert path.read_text(encoding="utf-8") == "second, longer than the first\n"
    assert sorted(p.name for p in path.parent.iterdir()) == ["summary.json"]


def test_a_failed_write_keeps_the_old_file_and_removes_its_temporary(tmp_path):
    path = tmp_path / "summary.json"
    write_text_atomic(path, "old\n")
    with pytest.raises(UnicodeEncodeError):
        write_text_atomic(path, "half written \ud800")  # a lone surrogate cannot be UTF-8
    assert path.read_text(encoding="utf-8") == "old\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["summary.json"]
