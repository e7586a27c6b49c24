"""The report's content, as Markdown and as self-contained HTML (see :mod:`deltalane.report`)."""

from __future__ import annotations

import base64
import html
import json
import shlex
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from deltalane._core import DeltalaneError, Plan
from deltalane.atomic import write_text_atomic
from deltalane.campaign.output import read_jsonl

__all__ = ["REPORT_FIGURES", "WORST", "worst_episodes", "write_report"]

WORST = 5
"""How many of the worst episodes the report lists."""

SUMMARY_KEYS = ("verdict", "guarantee", "run_out_instants", "episode_collision", "goal_reached", "sim_crash")
"""What the report reads of each planner's summary."""

REPORT_FIGURES = {"frequency": "report-frequency.png", "plans": "plans.png", "calibration": "calibration.png"}
"""The figures' files in the run folder (``calibration.png`` is the sweep's, in its folder)."""


def _read_json(path: Path, what: str, key: str) -> dict[str, Any]:
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DeltalaneError(f"{path}: not found; expected {what} (is this a run folder?)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DeltalaneError(f"{path}: cannot be read ({e}); expected {what}") from None
    if not isinstance(doc, dict) or key not in doc:
        raise DeltalaneError(f"{path}: no {key!r}; expected {what}")
    return doc


def worst_episodes(rows: list[dict[str, Any]], count: int = WORST) -> list[dict[str, Any]]:
    """The ``count`` worst episodes: most instants with a footprint overlap first, then a
    highway-env crash, then the least clearance to any vehicle."""

    def least(r: dict[str, Any]) -> float:
        gaps = [c for c in r["min_clearance"].values() if c is not None]
        return min(gaps) if gaps else float("inf")

    return sorted(rows, key=lambda r: (-r["overlap_steps"], not r["sim_collision"], least(r)))[:count]


def replay_command(run_dir: Path, run: dict[str, Any], row: dict[str, Any]) -> str:
    """The command that replays ``row``'s episode: its log, or a one-planner re-run that logs it."""
    if row.get("log"):
        return f"deltalane replay {shlex.quote(str(run_dir / row['log']))} --spawn"
    out = run_dir / "replay" / f"{row['planner']}-{row['k']}"
    argv = [
        "deltalane", "run", run["scenario_path"], "--planner", row["planner"], "--seed", str(row["seed"]),
        "--delta", repr(row["delta"]), "--episodes", str(row["k"] + 1), "--vehicles", run["vehicles"],
        "--tracking", run["tracking"], "--run-out", repr(row["run_out"]), "--logs", "events",
        "--out", str(out),
    ]  # fmt: skip
    return f"{shlex.join(argv)} && deltalane replay {shlex.quote(str(out))} --episode {row['k']} --spawn"


def _rate(b: dict[str, Any]) -> str:
    if b["rate"] is None:
        return "-"
    lo, hi = b["ci"]
    return f"{b['rate']:.3f} [{lo:.3f}, {hi:.3f}]"


def verdict_table(summary: dict[str, Any]) -> tuple[list[str], list[list[str]]]:
    """The verdict table's header and rows, one per planner."""
    pct = f"{summary['confidence'] * 100:g} %"
    head = [
        "planner", "episodes", "verdict", "max per-instant freq.", f"simultaneous {pct} bounds", "at",
        "Δ", "episodes to decide", f"collision episodes [{pct}]", f"goal reached [{pct}]",
        f"goal lane in episode [{pct}]", "sim crashes (intersecting/predicted)", "plan status",
    ]  # fmt: skip
    body = []
    for name, s in summary["planners"].items():
        g = s["guarantee"]
        worst = g["max"]
        status = s["plan_status"] if isinstance(s["plan_status"], str) else "/".join(s["plan_status"])
        body.append(
            [
                name,
                str(s["episodes"]),
                s["verdict"],
                "-" if worst is None else f"{worst['frequency']:.4f}",
                "-" if worst is None else f"[{g['max_lower']:.4f}, {g['max_upper']:.4f}]",
                "-"
                if worst is None or worst["count"] == 0
                else f"t = {worst['t']:.2f} s, {worst['vehicle']}",
                f"{s['delta']:g}",
                "-" if g["episodes_to_decide"] is None else str(g["episodes_to_decide"]),
                _rate(s["episode_collision"]),
                _rate(s["goal_reached"]),
                _rate(s["goal_lane_reached"]),
                f"{s['sim_crash']['intersecting']}/{s['sim_crash']['predicted']}",
                status,
            ]
        )
    return head, body


def _worst_table(episodes: list[tuple[Path, dict[str, Any], dict[str, Any]]]) -> Table:
    """The five worst of ``episodes`` ((run folder, its run.json, row) each) with their replay commands."""
    head = ["planner", "Δ", "k", "overlap instants", "first overlap [s]", "sim crash", "least clearance [m]",
            "replay"]  # fmt: skip
    where = {id(r): (d, run) for d, run, r in episodes}
    body = []
    for r in worst_episodes([r for _, _, r in episodes]):
        gaps = [c for c in r["min_clearance"].values() if c is not None]
        crash = f"{r['sim_collision_kind']} at {r['sim_collision_time']:.2f} s" if r["sim_collision"] else "-"
        first = "-" if r["first_overlap_time"] is None else f"{r['first_overlap_time']:.2f}"
        body.append(
            [
                r["planner"], f"{r['delta']:g}", str(r["k"]), str(r["overlap_steps"]), first, crash,
                "-" if not gaps else f"{min(gaps):.2f}", replay_command(*where[id(r)], r),
            ]
        )  # fmt: skip
    return Table(head, body, "worst")


def _run_figures(run_dir: Path, summary: dict[str, Any], run: dict[str, Any]) -> list[Block]:
    """The figures of one run, made where missing: the per-instant frequency and the plans."""
    from deltalane.figures.plans import plan_figure
    from deltalane.planning import as_scenario
    from deltalane.report.figures import frequency_figure

    out = [Figure("Per-instant collision frequency against t", frequency_figure(
        summary, run_dir / REPORT_FIGURES["frequency"]))]  # fmt: skip
    plans_png = run_dir / REPORT_FIGURES["plans"]
    if not plans_png.exists() and run.get("plans"):
        plans = [Plan.from_json(json.dumps(p)) for p in run["plans"].values()]
        plan_figure(as_scenario(run["scenario_path"]), plans, plans_png)
    if plans_png.exists():
        out.append(Figure("Plans over the Δ-risk contours", plans_png))
    return out


def _calibration(folder: Path) -> list[Block]:
    """A sweep's calibration plot, if ``folder`` is a sweep's (``calibration.json`` beside it)."""
    calibration = folder / REPORT_FIGURES["calibration"]
    if calibration.exists() and (folder / "calibration.json").exists():
        return [Figure("Calibration of the Δ sweep", calibration)]
    return []


def _md_table(head: list[str], body: list[list[str]]) -> str:
    def cell(c: str) -> str:
        return c.replace("|", "\\|")

    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in body]
    return "\n".join(lines)


def _html_table(head: list[str], body: list[list[str]], cls: str) -> str:
    th = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    trs = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in body)
    return f'<table class="{cls}"><thead><tr>{th}</tr></thead><tbody>{trs}</tbody></table>'


INTRO = (
    "The verdict is the guarantee's own test: the per-instant footprint-overlap frequency of each "
    "vehicle at every simulation instant of [t0, tf], its maximum over t with simultaneous "
    "Clopper–Pearson bounds (Bonferroni over instants × vehicles), against Δ_j. PASS: every upper "
    "bound ≤ Δ_j; FAIL: some lower bound > Δ_j; INCONCLUSIVE otherwise, with the episodes that would "
    "decide if the largest frequency held. Collision episodes: a footprint overlap at some instant, "
    "run-out included (not bounded by Δ)."
)


@dataclass(frozen=True)
class Heading:
    text: str


@dataclass(frozen=True)
class Text:
    text: str


@dataclass(frozen=True)
class Table:
    head: list[str]
    body: list[list[str]]
    cls: str


@dataclass(frozen=True)
class Figure:
    title: str
    path: Path


Block = Heading | Text | Table | Figure


def _load_run(run_dir: Path) -> tuple[dict[str, Any], dict[str, Any], list[dict[str, Any]]]:
    summary = _read_json(
        run_dir / "summary.json", "the run's summary (written by `deltalane run`)", "planners"
    )
    for name, planner in summary["planners"].items():
        missing = [k for k in SUMMARY_KEYS if not isinstance(planner, dict) or k not in planner]
        if missing:
            raise DeltalaneError(
                f"{run_dir / 'summary.json'}: planners.{name} has no {', '.join(missing)}; expected the "
                "summary of a run with verdicts (an older run: run it again)"
            )
    run = _read_json(run_dir / "run.json", "the run's settings (written by `deltalane run`)", "scenario_path")
    rows = read_jsonl(run_dir / "episodes.jsonl") if (run_dir / "episodes.jsonl").exists() else []
    return summary, run, rows


def _facts(summary: dict[str, Any]) -> str:
    return (
        f"{summary['episodes_done']} of {summary['episodes_total']} episodes "
        f"({summary['episodes_per_planner']} per planner), seed {summary['seed']}, "
        f"{summary['vehicles']} vehicles, {summary['tracking']} tracking, run-out {summary['run_out']:g} s"
    )


def _run_blocks(run_dir: Path) -> tuple[str, list[Block]]:
    """The title and content of one run's report."""
    summary, run, rows = _load_run(run_dir)
    title = f"deltalane report: {summary['scenario']}, Δ = {summary['delta']:g}"
    blocks: list[Block] = [Text(_facts(summary)), Heading("Verdicts"), Text(INTRO)]
    blocks.append(Table(*verdict_table(summary), "verdicts"))
    blocks += _run_figures(run_dir, summary, run)
    blocks += _calibration(run_dir.parent.parent)  # a sweep's run is <sweep>/runs/delta-<Δ>/
    blocks += [Heading("The five worst episodes"), _worst_table([(run_dir, run, r) for r in rows])]
    return title, blocks


def _sweep_blocks(folder: Path, runs: list[Path]) -> tuple[str, list[Block]]:
    """The title and content of a sweep's report: its calibration plot, then each Δ's run."""
    blocks: list[Block] = [Heading("Verdicts"), Text(INTRO)]
    worst: list[tuple[Path, dict[str, Any], dict[str, Any]]] = []
    name = folder.name
    for run_dir in runs:
        summary, run, rows = _load_run(run_dir)
        name = summary["scenario"]
        blocks += [
            Text(f"Δ = {summary['delta']:g}: {_facts(summary)}"),
            Table(*verdict_table(summary), "verdicts"),
        ]
        worst += [(run_dir, run, r) for r in rows]
    blocks += _calibration(folder)
    for run_dir in runs:
        summary, run, _ = _load_run(run_dir)
        figure = _run_figures(run_dir, summary, run)[0]
        blocks.append(Figure(f"{figure.title}, Δ = {summary['delta']:g}", figure.path))
    blocks += [Heading("The five worst episodes"), _worst_table(worst)]
    return f"deltalane report: {name}, Δ sweep", blocks


def _markdown(title: str, blocks: list[Block], folder: Path) -> str:
    md = [f"# {title}", ""]
    for b in blocks:
        if isinstance(b, Heading):
            md += [f"## {b.text}", ""]
        elif isinstance(b, Text):
            md += [b.text, ""]
        elif isinstance(b, Table):
            md += [_md_table(b.head, b.body), ""]
        else:
            link = b.path.relative_to(folder) if b.path.is_relative_to(folder) else b.path
            md += [f"### {b.title}", "", f"![{b.title}]({link})", ""]
    return "\n".join(md)


def _html(title: str, blocks: list[Block]) -> str:
    body = [f"<h1>{html.escape(title)}</h1>"]
    for b in blocks:
        if isinstance(b, Heading):
            body.append(f"<h2>{html.escape(b.text)}</h2>")
        elif isinstance(b, Text):
            body.append(f"<p>{html.escape(b.text)}</p>")
        elif isinstance(b, Table):
            body.append(_html_table(b.head, b.body, b.cls))
        else:
            src = "data:image/png;base64," + base64.b64encode(b.path.read_bytes()).decode("ascii")
            alt = html.escape(b.title)
            body += [f"<h3>{alt}</h3>", f'<img class="figure" alt="{alt}" src="{src}">']
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>"
        "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
        "table{border-collapse:collapse;font-size:0.85em}td,th{border:1px solid #bbb;padding:3px 6px}"
        "th{background:#eee}img{max-width:100%}td{font-family:monospace}"
        "</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )


def write_report(folder: str | Path) -> tuple[Path, Path]:
    """Writes ``report.html`` and ``report.md`` (and the figures they show) into ``folder``, a run
    folder of ``deltalane run``, a sweep's folder (``deltalane sweep --sim``: its calibration plot
    and every Δ's run) or a bench's folder (``deltalane bench``: the leaderboard and the
    per-scenario table, :mod:`deltalane.report.bench`); returns their paths. A folder that is neither is a
    :class:`~deltalane.DeltalaneError` naming the file it lacks."""
    folder = Path(folder)
    runs = sorted(p.parent for p in (folder / "runs").glob("*/summary.json"))
    if (folder / "bench.json").exists():
        from deltalane.report.bench import bench_blocks

        title, blocks = bench_blocks(folder)
    elif not (folder / "summary.json").exists() and (folder / "calibration.json").exists() and runs:
        title, blocks = _sweep_blocks(folder, runs)
    else:
        title, blocks = _run_blocks(folder)
    md_path = write_text_atomic(folder / "report.md", _markdown(title, blocks, folder))
    html_path = write_text_atomic(folder / "report.html", _html(title, blocks))
    return html_path, md_path
