"""``deltalane report``: the HTML opened in a real headless browser (Debian's chromium)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from deltalane.cli import main

HIGHWAY = Path(__file__).resolve().parents[2] / "scenarios" / "highway_lane_change.toml"
CHROMIUM = shutil.which("chromium")


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("report") / "run"
    argv = [
        "run",
        str(HIGHWAY),
        "--episodes",
        "6",
        "--seed",
        "1",
        "--planner",
        "sos",
        "mean",
        "--workers",
        "1",
    ]
    assert main([*argv, "--logs", "events", "--no-progress", "--out", str(out)]) == 0
    assert main(["report", str(out)]) == 0
    return out


def test_the_markdown_report_has_the_verdicts_and_the_worst_episodes(run: Path) -> None:
    md = (run / "report.md").read_text()
    assert re.search(r"^\| sos \| 6 \| (PASS|INCONCLUSIVE) \|", md, re.M)
    assert re.search(r"^\| mean \| 6 \| (FAIL|INCONCLUSIVE) \|", md, re.M)
    worst = md.split("## The five worst episodes", 1)[1]
    assert worst.count("deltalane replay ") == 5
    for png in ("report-frequency.png", "plans.png"):
        assert f"]({png})" in md and (run / png).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed (make setup installs it)")
def test_the_html_report_renders_its_tables_and_figures_in_chromium(run: Path, tmp_path: Path) -> None:
    page = run / "report.html"
    assert 'src="data:image/png;base64,' in page.read_text() and '<img src="http' not in page.read_text()
    # the DOM after the browser has loaded the page, and a screenshot of it
    argv = [
        CHROMIUM,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        f"--user-data-dir={tmp_path / 'profile'}",
    ]
    dom = subprocess.run(
        [*argv, "--dump-dom", page.as_uri()], capture_output=True, text=True, timeout=120, check=True
    ).stdout
    assert dom.count('<table class="verdicts">') == 1 and dom.count('<table class="worst">') == 1
    rows = re.findall(r"<tr><td>(sos|mean)</td><td>6</td><td>(\w+)</td>", dom)
    assert [p for p, _ in rows] == ["sos", "mean"] and rows[0][1] != "FAIL"
    assert len(re.findall(r'<img class="figure"[^>]*src="data:image/png;base64,', dom)) == 2
    # every image decoded: the browser knows its natural size only once it has
    js = "document.title = Array.from(document.images).map(i => i.complete && i.naturalWidth > 0).join(',')"
    probe = tmp_path / "probe.html"
    probe.write_text(
        page.read_text().replace("</body>", f"<script>window.onload=()=>{{{js}}}</script></body>")
    )
    dom = subprocess.run(
        [*argv, "--dump-dom", "--virtual-time-budget=5000", probe.as_uri()],
        capture_output=True, text=True, timeout=120, check=True,
    ).stdout  # fmt: skip
    assert re.search(r"<title>true,true</title>", dom), dom[:300]


def test_a_folder_that_is_not_a_run_is_named(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert (
        f"{tmp_path / 'summary.json'}: not found; expected the run's summary" in err
        and "Traceback" not in err
    )


def test_a_sweeps_report_shows_its_calibration_and_every_delta(tmp_path: Path) -> None:
    out = tmp_path / "sweep"
    argv = ["sweep", str(HIGHWAY), "--sim", "--deltas", "0.05,0.2", "--planner", "sos", "--episodes", "4"]
    assert main([*argv, "--workers", "1", "--out", str(out)]) == 0
    assert main(["report", str(out)]) == 0
    md = (out / "report.md").read_text()
    assert "![Calibration of the Δ sweep](calibration.png)" in md
    assert md.count("| sos | 4 | ") == 2 and "Δ = 0.05:" in md and "Δ = 0.2:" in md
    assert main(["report", str(out / "runs" / "delta-0.2")]) == 0  # one of its runs: the plot too
    one = (out / "runs" / "delta-0.2" / "report.md").read_text()
    assert f"]({out / 'calibration.png'})" in one and "| sos | 4 | " in one


def test_the_summary_of_an_older_run_is_named(run: Path, tmp_path: Path, capsys) -> None:
    old = tmp_path / "old"
    old.mkdir()
    for name in ("run.json", "episodes.jsonl"):
        (old / name).write_bytes((run / name).read_bytes())
    summary = json.loads((run / "summary.json").read_text())
    del summary["planners"]["mean"]["guarantee"]
    (old / "summary.json").write_text(json.dumps(summary))
    assert main(["report", str(old)]) == 2
    assert "summary.json: planners.mean has no guarantee; expected the summary of a run with verdicts" in (
        capsys.readouterr().err
    )
