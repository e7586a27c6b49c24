"""``deltalane bench SUITE``: every planner on every scenario of a suite; rows, leaderboard, report.

The bench runner (and highway-env) is imported when the command runs; see :mod:`deltalane.bench`.
"""

from __future__ import annotations

from deltalane.commands._args import positive_int, seed


def add(sub) -> None:
    p = sub.add_parser(
        "bench",
        help="run planners on every scenario of a suite: per-scenario rows, a leaderboard and the report",
        description="One campaign of `deltalane run` per scenario of the suite (planned once per planner, "
        "episodes k = 0 … N-1 of the seed), into BENCH_DIR/runs/; then rows.jsonl/rows.parquet (one row "
        "per scenario and planner), leaderboard.json, the printed leaderboard and report.html/report.md. "
        "Run it again with the same --out (or --resume) to complete an interrupted bench.",
    )
    p.add_argument("suite", nargs="?", help="suite TOML file (suites/*.toml); not with --resume")
    p.add_argument(
        "--planner",
        nargs="+",
        default=["sos"],
        metavar="P",
        help="planners, as for `deltalane run` (default sos)",
    )
    p.add_argument(
        "--episodes", type=positive_int, default=20, help="episodes per scenario and planner (default 20)"
    )
    p.add_argument(
        "--seed", type=seed, default=0, help="sampler seed of every scenario's episodes (default 0)"
    )
    p.add_argument("--delta", type=float, help="risk bound Δ (default: each scenario's)")
    p.add_argument("--vehicles", default="scripted", help="surrounding vehicles: scripted (default) or idm")
    p.add_argument("--tracking", default="ideal", help="plan tracking: ideal (default) or controller")
    p.add_argument(
        "--replan-every",
        type=float,
        default=None,
        metavar="S",
        help="replan every S seconds during each episode (default: each scenario's; none: plan once)",
    )
    p.add_argument(
        "--run-out",
        type=float,
        default=None,
        metavar="S",
        help="seconds each episode goes on after tf (default 3)",
    )
    p.add_argument(
        "--logs",
        choices=("all", "events", "none"),
        default="none",
        help="MCAP logs of the episodes (default none; events: those worth replaying)",
    )
    p.add_argument(
        "--workers", type=positive_int, help="worker processes per scenario (default as `deltalane run`)"
    )
    p.add_argument("--executor", help="local (default) or ray")
    p.add_argument(
        "--address", help="with --executor ray: the Ray cluster to join (default: start a local one)"
    )
    p.add_argument(
        "--out",
        help="bench folder (default logs/bench-<suite>-<YYYYmmdd-HHMMSS>); an existing "
        "bench folder is resumed",
    )
    p.add_argument("--resume", metavar="BENCH_DIR", help="complete the bench in BENCH_DIR with its settings")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    from pathlib import Path

    from deltalane import DeltalaneError
    from deltalane.bench import Bench, RunOptions, format_leaderboard, run_bench
    from deltalane.bench.run import bench_from_doc
    from deltalane.report import write_report
    from deltalane.sim.play import RUN_OUT_S

    if args.resume is not None:
        if args.suite is not None:
            raise DeltalaneError("--resume: give the bench folder only, not a suite (bench.json has it)")
        bench = bench_from_doc(
            Path(args.resume),
            workers=args.workers,
            executor=args.executor,
            address=args.address,
            progress=not args.no_progress,
        )
    elif args.suite is None:
        raise DeltalaneError("deltalane bench: expected a suite TOML file (or --resume BENCH_DIR)")
    else:
        options = RunOptions(
            delta=args.delta,
            vehicles=args.vehicles,
            tracking=args.tracking,
            replan_every=args.replan_every,
            logs=args.logs,
            run_out=RUN_OUT_S if args.run_out is None else args.run_out,
        )
        bench = Bench(
            suite=args.suite,
            planners=args.planner,
            episodes=args.episodes,
            seed=args.seed,
            options=options,
            workers=args.workers,
            executor=args.executor or "local",
            address=args.address,
            out=args.out,
            progress=not args.no_progress,
        )
    result = run_bench(bench)
    print(format_leaderboard(result.leaderboard, bench.options.confidence))
    out = result.bench_dir
    print(
        f"{result.scenarios_done} of {result.scenarios_total} scenarios in {result.wall_time_s:.1f} s; wrote "
        f"{out / 'rows.jsonl'}, {out / 'leaderboard.json'}"
    )
    if result.interrupted:
        print(f"interrupted: run `deltalane bench --resume {out}` to complete it")
        return 130
    html, md = write_report(out)
    print(f"wrote {html} and {md}")
    return 0
