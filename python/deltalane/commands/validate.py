"""``deltalane validate SCENARIO``: Monte Carlo validation of a plan (planned on the fly by default).

A ``--plan`` file is re-verified against the scenario first (``deltalane
verify``, at the plan's own Δ); a plan that fails is refused before any
Monte Carlo.
"""

from __future__ import annotations

from deltalane import DeltalaneError
from deltalane.atomic import write_text_atomic
from deltalane.commands._args import positive_int, seconds, seed
from deltalane.commands.plan import summary
from deltalane.commands.verify import describe
from deltalane.figures.calibration import risk_over_time_figure
from deltalane.planning import as_scenario, plan, planners
from deltalane.validation.montecarlo import DEFAULT_TIME_LIMIT_S, NO_TRAJECTORY, ValidationReport, validate
from deltalane.validation.tightness import tightness_text
from deltalane.validation.verify import read_plan, verify


def add(sub) -> None:
    p = sub.add_parser("validate", help="Monte Carlo validation of a plan: pointwise and trajectory risk")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--plan", help="plan JSON file (deltalane plan --json); default: plan now")
    p.add_argument("--delta", type=float, help="risk bound Δ when planning now (default: the scenario's)")
    p.add_argument(
        "--planner",
        help=f"one of {', '.join(planners())} when planning now (default sos), "
        "or the plan to take from a --plan file holding several",
    )
    p.add_argument("--samples", type=positive_int, default=200_000, help="number of samples (default 200000)")
    p.add_argument("--seed", type=seed, default=0, help="sampler seed (default 0)")
    p.add_argument(
        "--confidence", type=float, default=0.95, help="confidence of the intervals (default 0.95)"
    )
    p.add_argument(
        "--grid", type=positive_int, default=101, help="grid times of the pointwise curve (default 101)"
    )
    p.add_argument(
        "--time-limit",
        type=seconds,
        default=DEFAULT_TIME_LIMIT_S,
        help="wall-clock budget [s]; when spent the run stops, reported as time_limit (default 600)",
    )
    p.add_argument("--json", help="write the validation report as JSON to this file")
    p.add_argument("--plot", help="draw the risk over time into this PNG")
    p.set_defaults(func=run)


def table(result: ValidationReport) -> str:
    """The per-obstacle figures, one line each, and the trajectory-level risk."""
    conf = f"{result.trajectory_risk.confidence:.4g}"
    lines = [
        f"{result.samples} samples (seed {result.settings.seed}), Clopper–Pearson {conf} intervals, "
        f"stopped by {result.stopped_by}",
        f"{'obstacle':14} {'Δ':>7} {'bound max':>10}  {'pointwise max [CI]':30} {'at t':>8}  "
        f"{'bound/truth':>11}  {'trajectory risk [CI]':30} verdict",
    ]
    for o in result.per_obstacle:
        ratio = tightness_text(o.bound_max, o.pointwise_max.hits, o.pointwise_max.hi)
        lines.append(
            f"{o.name:14} {o.delta:7.4g} {o.bound_max:10.3e}  {str(o.pointwise_max):30} "
            f"{o.pointwise_max_time:8.4g}  {ratio:>11}  {str(o.trajectory_risk):30} {o.verdict}"
        )
    lines.append(
        f"{'any obstacle':14} {'':7} {'':10}  {'':30} {'':8}  {'':11}  {str(result.trajectory_risk):30}"
    )
    return "\n".join(lines)


def run(args) -> int:
    sc = as_scenario(args.scenario)
    if args.plan:
        if args.delta is not None:
            raise DeltalaneError("--delta applies when planning now; a --plan file brings its own Δ")
        source = read_plan(args.plan, planner=args.planner)
        print(f"plan {args.plan}: {source.planner} {source.status}")
        # Verified at the Δ and number of pieces the plan says it was made with.
        own_knots = source.planner != "rrt-sos" and len(source.times) > 1
        report = verify(source, sc, delta=source.delta, segments=len(source.times) - 1 if own_knots else None)
        print(describe(report))
        if not report.verified:
            print("the plan fails verification: not validated")
            return 1
    else:
        source = plan(sc, delta=args.delta, planner=args.planner or "sos")
        print(summary(source))
        if source.status in NO_TRAJECTORY:
            print("no trajectory to validate")
            return 1
    result = validate(
        args.plan or source,
        sc,
        samples=args.samples,
        seed=args.seed,
        confidence=args.confidence,
        grid=args.grid,
        time_limit=args.time_limit,
        planner=args.planner if args.plan else None,
    )
    print(table(result))
    if args.json:
        print(f"wrote {write_text_atomic(args.json, result.to_json(indent=1))}")
    if args.plot:
        print(f"wrote {risk_over_time_figure(result, args.plot)}")
    return 0 if result.ok else 1
