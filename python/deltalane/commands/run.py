"""``deltalane run SCENARIO``: the Monte Carlo campaign in highway-env, planners compared against Δ.

The campaign runner (and highway-env) is imported when the command runs, not when the CLI starts;
the choices are checked by :func:`deltalane.campaign.run_campaign`.
"""

from __future__ import annotations

from deltalane.commands._args import positive_int, seed


def add(sub) -> None:
    p = sub.add_parser(
        "run",
        help="Monte Carlo campaign: plan once, play sampled episodes in highway-env, collision rates vs Δ",
        description="Plans once per planner from the distributions, plays episodes k = 0 … N-1 of the seed "
        "(the same samples for every planner) and writes episodes.jsonl, summary.json and one MCAP log "
        "per episode into the run folder.",
    )
    p.add_argument("scenario", nargs="?", help="scenario TOML file (with a [road]); not with --resume")
    p.add_argument("--episodes", type=positive_int, default=100, help="episodes per planner (default 100)")
    p.add_argument(
        "--delta", type=float, help="risk bound Δ to plan with and compare to (default: the scenario's)"
    )
    p.add_argument(
        "--planner",
        nargs="+",
        default=["sos"],
        metavar="P",
        help="one or more of sos, rrt-sos, mean, grid, mobil, a registered plugin or module:Name (an "
        "open-loop planner or a closed-loop policy, see deltalane.plugins); default sos; all run on the same "
        "samples",
    )
    p.add_argument("--vehicles", default="scripted", help="surrounding vehicles: scripted (default) or idm")
    p.add_argument("--tracking", default="ideal", help="plan tracking: ideal (default) or controller")
    p.add_argument("--seed", type=seed, default=0, help="sampler seed (default 0)")
    p.add_argument(
        "--run-out",
        type=float,
        default=None,
        metavar="S",
        help="seconds each episode goes on after tf, the ego keeping its lane at its final speed "
        "(default 3; collisions then count too)",
    )
    p.add_argument(
        "--replan-every",
        type=float,
        default=None,
        metavar="S",
        help="replan every S seconds during each episode from noisy observations of the vehicles "
        "(default: the scenario's [planner] replan_every; none: plan once)",
    )
    p.add_argument(
        "--workers",
        type=positive_int,
        help="worker processes (default: chosen from the measured cost of the first episodes)",
    )
    p.add_argument(
        "--executor", help="local (default: this process or a process pool) or ray (Ray tasks in batches)"
    )
    p.add_argument(
        "--address", help="with --executor ray: the Ray cluster to connect to (default: start a local one)"
    )
    p.add_argument("--out", help="run folder (default logs/<scenario>-<YYYYmmdd-HHMMSS>; never overwritten)")
    p.add_argument(
        "--logs",
        choices=("all", "events", "none"),
        help="MCAP logs for all episodes (default), only those with events (collision, overlap, "
        "model-set entry, containment violation, fallback), or none",
    )
    p.add_argument("--no-logs", action="store_true", help="the same as --logs none")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--resume",
        metavar="RUN_DIR",
        help="complete the interrupted run in RUN_DIR (its run.json settings; --workers, --executor and "
        "--address may be changed), without redoing its finished episodes",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from deltalane import DeltalaneError
    from deltalane.campaign import Campaign, format_table, run_campaign

    if args.resume is not None:
        from deltalane.campaign.resume import resume_campaign

        if args.scenario is not None:
            raise DeltalaneError("--resume: give the run folder only, not a scenario (run.json has it)")
        if args.run_out is not None:
            raise DeltalaneError("--resume: --run-out is the run's own (run.json has it)")
        if args.replan_every is not None:
            raise DeltalaneError("--resume: --replan-every is the run's own (run.json has it)")
        result = resume_campaign(
            args.resume,
            progress=not args.no_progress,
            workers=args.workers,
            executor=args.executor,
            address=args.address,
        )
        return _report(result, format_table)
    if args.scenario is None:
        raise DeltalaneError("deltalane run: expected a scenario TOML file (or --resume RUN_DIR)")
    campaign = Campaign(
        scenario=args.scenario,
        episodes=args.episodes,
        delta=args.delta,
        planners=args.planner,
        vehicles=args.vehicles,
        tracking=args.tracking,
        seed=args.seed,
        workers=args.workers,
        out=args.out,
        logs=_logs(args),
        progress=not args.no_progress,
        executor=args.executor or "local",
        address=args.address,
        replan_every=args.replan_every,
    )
    from deltalane.sim.play import RUN_OUT_S

    run_out = RUN_OUT_S if args.run_out is None else args.run_out
    return _report(run_campaign(campaign, run_out=run_out), format_table)


def _logs(args) -> str:
    from deltalane import DeltalaneError

    if args.no_logs and args.logs not in (None, "none"):
        raise DeltalaneError(f"--no-logs and --logs {args.logs}: give one of them")
    return "none" if args.no_logs else (args.logs or "all")


def _report(result, format_table) -> int:
    summary = result.summary
    print(format_table(summary["planners"], summary["confidence"]))
    print(f"wrote {result.run_dir / 'episodes.jsonl'} and {result.run_dir / 'summary.json'}")
    if result.interrupted:
        total = summary["episodes_total"]
        print(f"interrupted: {result.done} of {total} episodes done; they are in {result.run_dir}")
        return 130
    return 0
