"""``deltalane demo``: the main job on the default scenario (what ``make demo`` runs).

Plans with every planner and draws them over the risk contours, then runs the
highway-env Monte Carlo campaign with ``sos`` and ``mean`` and prints their
verdicts against Δ (the per-instant collision frequency's maximum over t with
simultaneous Clopper–Pearson bounds), and writes the run's report
(``report.html``, ``report.md``).
"""

from __future__ import annotations

from deltalane import load_scenario
from deltalane.commands._args import positive_int
from deltalane.commands.plan import summary
from deltalane.commands.scenario import describe
from deltalane.figures.contours import contour_map
from deltalane.figures.plans import plan_figure
from deltalane.planning import plan, planners


def add(sub) -> None:
    p = sub.add_parser("demo", help="plans, figures and the Monte Carlo campaign on a scenario, into logs/")
    p.add_argument("scenario", help="scenario TOML file (with a [road] for the campaign)")
    p.add_argument("--episodes", type=positive_int, default=300, help="episodes per planner (default 300)")
    p.add_argument("--delta", type=float, default=0.01, help="risk bound Δ (default 0.01)")
    p.add_argument("--out", default=None, help="run folder (default logs/<scenario>-<timestamp>)")
    p.add_argument(
        "--tracking",
        default="ideal",
        help="ideal (default: the ego on its plan) or controller (highway-env's bicycle, within the "
        "scenario's tracking_margin)",
    )
    p.add_argument(
        "--replan-every",
        type=float,
        default=None,
        help="replan every SECONDS during each episode (default: the scenario's, else plan once)",
    )
    p.set_defaults(func=run)


def run(args) -> int:
    from deltalane.campaign import Campaign, format_table, run_campaign

    sc = load_scenario(args.scenario)
    print(describe(sc))
    print(f"\nplanning {sc.name} at Δ = {args.delta:g} with every planner:")
    plans = [plan(sc, delta=args.delta, planner=name) for name in planners()]
    for p in plans:
        print(summary(p))
    result = run_campaign(
        Campaign(
            scenario=args.scenario,
            episodes=args.episodes,
            delta=args.delta,
            planners=("sos", "mean", "mobil"),
            out=args.out,
            tracking=args.tracking,
            replan_every=args.replan_every,
        )
    )
    out = result.run_dir
    print(f"wrote {contour_map(sc, out / 'contours.png', deltas=[args.delta])}")
    print(f"wrote {plan_figure(sc, plans, out / 'plans.png')}")
    print()
    print(format_table(result.summary["planners"], result.summary["confidence"]))
    from deltalane.report import write_report

    html, md = write_report(out)
    print(f"\nrun folder {out}: summary.json, episodes.jsonl, episodes.parquet, episodes/*/*.mcap, figures")
    print(f"report: {html} (and {md})")
    return 130 if result.interrupted else 0
