"""A bench: one campaign of ``deltalane run`` per scenario of a suite, then rows and a leaderboard.

The bench folder (``--out``; default ``logs/bench-<suite>-<YYYYmmdd-HHMMSS>``) holds:

* ``bench.json``: the settings (suite, its hash, planners, episodes, seed, run options);
* ``scenarios/<suite>-<index>.toml``: each scenario as a normal scenario file;
* ``runs/<suite>-<index>/``: its campaign's run folder (``deltalane run``'s files), planned once
  per planner and played through the same executors (local, worker processes, Ray), with the
  bench's seed: episode k of every scenario is sample k of that seed;
* ``rows.jsonl`` / ``rows.parquet``: one row per scenario and planner (:mod:`deltalane.bench.rows`),
  rewritten as each scenario finishes; ``leaderboard.json`` (:mod:`deltalane.bench.leaderboard`);
  ``report.html`` / ``report.md`` at the end.

Resuming: run the same bench again with ``--out`` at its folder (or ``--resume DIR``). A finished
scenario's run is read, not run again; an interrupted one is completed by ``deltalane run
--resume``'s machinery (its finished episodes kept); the others run. The settings must be those
of ``bench.json`` (the suite's hash too); ``--workers``, ``--executor`` and ``--address`` may
change. Rows are the same whatever the executor and worker count (apart from ``planning_time``).
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from deltalane._core import DeltalaneError, __version__
from deltalane.atomic import write_text_atomic
from deltalane.bench.leaderboard import leaderboard
from deltalane.bench.rows import scenario_rows
from deltalane.campaign.output import new_run_dir, write_json_atomic, write_jsonl_atomic, write_parquet_atomic
from deltalane.campaign.spec import Campaign, check_campaign
from deltalane.sim.play import RUN_OUT_S, check_run_out
from deltalane.suite import Generated, generate_all, load_suite

__all__ = ["Bench", "BenchResult", "RunOptions", "run_bench"]


@dataclass(frozen=True)
class RunOptions:
    """The options of ``deltalane run`` a bench passes to every scenario's campaign unchanged
    (a new run option is added here and in :meth:`Bench.campaign`)."""

    delta: float | None = None
    replan_every: float | None = None
    vehicles: str = "scripted"
    tracking: str = "ideal"
    logs: str = "none"
    run_out: float = RUN_OUT_S
    confidence: float = 0.95


@dataclass
class Bench:
    """What a bench runs (the arguments of ``deltalane bench``)."""

    suite: str | os.PathLike[str]
    planners: list[str] = field(default_factory=lambda: ["sos"])
    episodes: int = 20
    seed: int = 0
    options: RunOptions = field(default_factory=RunOptions)
    workers: int | None = None
    executor: str = "local"
    address: str | None = None
    out: str | os.PathLike[str] | None = None
    progress: bool = True

    def campaign(self, scenario_path: Path, run_dir: Path) -> Campaign:
        """The campaign of one scenario: the one place the bench's settings become ``deltalane run``'s."""
        o = self.options
        return Campaign(
            scenario=scenario_path,
            episodes=self.episodes,
            delta=o.delta,
            planners=self.planners,
            vehicles=o.vehicles,
            tracking=o.tracking,
            replan_every=o.replan_every,
            seed=self.seed,
            workers=self.workers,
            out=run_dir,
            logs=o.logs,
            confidence=o.confidence,
            progress=False,
            executor=self.executor,
            address=self.address,
        )


@dataclass
class BenchResult:
    """A finished (or interrupted) bench."""

    bench_dir: Path
    rows: list[dict[str, Any]]
    leaderboard: dict[str, Any]
    scenarios_done: int
    scenarios_total: int
    interrupted: bool = False
    wall_time_s: float = 0.0


SETTINGS = ("suite_hash", "planners", "episodes", "seed", "options")
"""The ``bench.json`` settings a resumed bench must share."""


def _settings(b: Bench, suite_hash: str) -> dict[str, Any]:
    return {
        "suite_hash": suite_hash,
        "planners": list(b.planners),
        "episodes": b.episodes,
        "seed": b.seed,
        "options": dataclasses.asdict(b.options),
    }


def bench_from_doc(bench_dir: Path, **changes: Any) -> Bench:
    """The :class:`Bench` of ``bench_dir/bench.json`` (``deltalane bench --resume``), with ``changes``
    (``workers``, ``executor``, ``address``, ``progress``) applied."""
    doc = read_bench_doc(bench_dir)
    b = Bench(
        suite=doc["suite_path"],
        planners=doc["planners"],
        episodes=doc["episodes"],
        seed=doc["seed"],
        options=RunOptions(**doc["options"]),
        out=bench_dir,
    )
    return dataclasses.replace(b, **{k: v for k, v in changes.items() if v is not None})


def read_bench_doc(bench_dir: Path) -> dict[str, Any]:
    path = bench_dir / "bench.json"
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise DeltalaneError(f"{path}: not found (not a bench folder of `deltalane bench`)") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DeltalaneError(f"{path}: cannot be read ({e}); expected a bench's settings") from None
    missing = [k for k in ("suite_path", *SETTINGS) if not isinstance(doc, dict) or k not in doc]
    if missing:
        raise DeltalaneError(f"{path}: no {', '.join(missing)}; expected a bench's settings")
    try:
        RunOptions(**doc["options"])
    except TypeError as e:
        raise DeltalaneError(f"{path}: options: {e}") from None
    return doc


def _bench_dir(b: Bench, suite_name: str, settings: dict[str, Any]) -> tuple[Path, bool]:
    """The bench folder and whether it is resumed (an existing ``--out`` with the same settings)."""
    if b.out is not None and (Path(b.out) / "bench.json").exists():
        bench_dir = Path(b.out)
        doc = read_bench_doc(bench_dir)
        for key in SETTINGS:
            if doc[key] != settings[key]:
                raise DeltalaneError(
                    f"{bench_dir / 'bench.json'}: {key} is {doc[key]!r}, this bench's {settings[key]!r}; "
                    "resume a bench with its own settings (or give another --out)"
                )
        return bench_dir, True
    if b.out is not None and Path(b.out).exists() and any(Path(b.out).iterdir()):
        raise DeltalaneError(
            f"--out={str(b.out)!r}: a folder that is not a bench's (no bench.json); expected a new folder"
        )
    if b.out is not None and Path(b.out).exists():
        return Path(b.out), False
    return new_run_dir(b.out, f"bench-{suite_name}"), False


def _scenario_file(bench_dir: Path, g: Generated) -> Path:
    """``scenarios/<name>.toml``, written once; an existing one must hold the same text."""
    path = bench_dir / "scenarios" / g.file_name
    if path.exists():
        if path.read_text(encoding="utf-8") != g.text:
            raise DeltalaneError(
                f"{path}: differs from scenario {g.id} of the suite; the bench folder was changed"
            )
        return path
    return write_text_atomic(path, g.text)


def _finished(run_dir: Path) -> dict[str, Any] | None:
    """The run's summary if it is complete, else None."""
    path = run_dir / "summary.json"
    if not path.exists():
        return None
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    return summary if summary.get("complete") and not summary.get("interrupted") else None


def _run_scenario(b: Bench, scenario: Path, run_dir: Path) -> tuple[dict[str, Any] | None, bool]:
    """``(summary, interrupted)`` of one scenario's campaign: read when finished, resumed when
    started, else run; the summary is None when it was interrupted."""
    from deltalane.campaign.resume import resume_campaign
    from deltalane.campaign.run import run_campaign

    done = _finished(run_dir)
    if done is not None:
        return done, False
    quiet: Callable[[str], Any] = lambda _text: None  # noqa: E731 - the bench has its own progress
    if (run_dir / "run.json").exists():
        result = resume_campaign(
            run_dir, echo=quiet, progress=False, workers=b.workers, executor=b.executor, address=b.address
        )
    else:
        if run_dir.exists():  # made, but interrupted before its run.json: nothing was played
            for child in run_dir.iterdir():
                raise DeltalaneError(
                    f"{run_dir}: a run folder without run.json holding {child.name}; remove it"
                )
            run_dir.rmdir()
        result = run_campaign(b.campaign(scenario, run_dir), echo=quiet, run_out=b.options.run_out)
    if result.interrupted:
        return None, True
    return result.summary, False


class _Ray:
    """A Ray runtime for the whole bench (each campaign's executor uses the one this process is
    connected to): started or joined once, shut down at the end if started here."""

    def __init__(self, b: Bench) -> None:
        self.started = False
        if b.executor != "ray":
            return
        try:
            import ray
        except ImportError as e:  # pragma: no cover - depends on the installation
            raise DeltalaneError("--executor ray needs Ray: pip install 'deltalane[ray]'") from e
        if not ray.is_initialized():
            if b.address is None:
                ray.init(
                    num_cpus=b.workers or os.cpu_count() or 1, include_dashboard=False, log_to_driver=False
                )
            else:
                from deltalane.campaign.ray_executor import join

                join(ray, b.address)
            self.started = True

    def close(self) -> None:
        if self.started:
            import ray

            ray.shutdown()


def write_outputs(
    bench_dir: Path, rows: list[dict[str, Any]], planners: list[str], confidence: float, extra: dict[str, Any]
) -> dict[str, Any]:
    """``rows.jsonl``, ``rows.parquet`` and ``leaderboard.json`` of the rows so far; the leaderboard."""
    write_jsonl_atomic(bench_dir / "rows.jsonl", rows)
    write_parquet_atomic(bench_dir / "rows.parquet", rows)
    board = leaderboard(rows, planners, confidence)
    write_json_atomic(bench_dir / "leaderboard.json", {**extra, "confidence": confidence, "planners": board})
    return board


def run_bench(b: Bench, echo: Callable[[str], Any] = print) -> BenchResult:
    """Runs (or resumes) the bench ``b``; its result, also when interrupted (Ctrl-C: the finished
    scenarios are in the folder's files, the interrupted one resumes where it stopped)."""
    from tqdm import tqdm

    started = time.perf_counter()
    suite = load_suite(b.suite)
    scenarios = generate_all(suite)  # every scenario compiled before anything is written
    b = dataclasses.replace(b, planners=list(dict.fromkeys(b.planners)))
    check_run_out("--run-out", b.options.run_out)
    check_campaign(b.campaign(Path(suite.path), Path(".")))  # every run option, before anything is written
    settings = _settings(b, suite.hash)
    bench_dir, resumed = _bench_dir(b, suite.name, settings)
    echo(
        f"{'resuming' if resumed else 'bench folder'} {bench_dir}: {len(scenarios)} scenarios × "
        f"{len(b.planners)} planners × {b.episodes} episodes"
    )
    if not resumed:
        write_json_atomic(
            bench_dir / "bench.json",
            {
                "deltalane_version": __version__,
                "command": sys.argv,
                "suite_path": suite.path,
                "suite": suite.name,
                "scenarios": [g.id for g in scenarios],
                **settings,
                "workers": b.workers,
                "executor": b.executor,
            },
        )
    extra = {
        "suite": suite.name,
        "suite_path": suite.path,
        "suite_hash": suite.hash,
        "seed": b.seed,
        "episodes_per_scenario": b.episodes,
        "scenarios_total": len(scenarios),
    }
    rows: list[dict[str, Any]] = []
    interrupted = False
    ray = _Ray(b)
    bar = tqdm(
        total=len(scenarios),
        desc=f"bench {suite.name}",
        unit="scenario",
        file=sys.stderr,
        disable=not b.progress,
        dynamic_ncols=True,
    )
    done = 0
    try:
        for g in scenarios:
            scenario = _scenario_file(bench_dir, g)
            run_dir = bench_dir / "runs" / g.name
            try:
                summary, interrupted = _run_scenario(b, scenario, run_dir)
            except KeyboardInterrupt:
                interrupted = True
            if interrupted or summary is None:
                break
            rows += scenario_rows(g, summary, str(run_dir.relative_to(bench_dir)))
            done += 1
            write_outputs(
                bench_dir, rows, b.planners, b.options.confidence, {**extra, "scenarios_done": done}
            )
            fails = sum(r["verdict"] == "FAIL" for r in rows)
            bar.set_postfix_str(f"{g.id} FAIL verdicts so far {fails}", refresh=False)
            bar.update(1)
    finally:
        bar.close()
        ray.close()
    board = write_outputs(
        bench_dir,
        rows,
        b.planners,
        b.options.confidence,
        {**extra, "scenarios_done": done, "complete": done == len(scenarios)},
    )
    return BenchResult(
        bench_dir, rows, board, done, len(scenarios), interrupted, time.perf_counter() - started
    )
