"""``deltalane plan SCENARIO``: plan a risk-bounded trajectory, print its summary."""

from __future__ import annotations

import json
from pathlib import Path

from deltalane.commands._args import positive_int, seconds
from deltalane.figures.plans import plan_figure
from deltalane.planning import as_scenario, plan, planners


def add(sub) -> None:
    p = sub.add_parser("plan", help="plan a risk-bounded trajectory")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--delta", type=float, help="risk bound Δ (default: the scenario's)")
    p.add_argument(
        "--planner",
        default="sos",
        help=f"one of {', '.join(planners())}, 'all' to compare them, or an open-loop planner plugin "
        "(module:Name or a registered name; see deltalane.plugins) (default sos)",
    )
    p.add_argument("--segments", type=positive_int, help="number of linear pieces (default: the scenario's)")
    p.add_argument(
        "--time-limit", type=seconds, help="wall-clock budget of each plan in seconds (default 60)"
    )
    p.add_argument("--json", help="write the plan as JSON (with the certificate) to this file")
    p.add_argument("--plot", help="draw the plan over the risk contours into this PNG")
    p.set_defaults(func=run)


def summary(p) -> str:
    """The plan's line, its message, and per obstacle the bound it was planned with (its
    moment order per polynomial) and the bound's largest value along the path against Δ_j."""
    lines = [
        f"{p.planner:5} {p.status:13} length {p.length:10.4f}  {p.solve_time_s * 1e3:8.1f} ms  "
        f"{p.iterations:4d} it",
        f"      {p.message}",
    ]
    for o in p.obstacles:
        lines.append(
            f"      {o.name:12} Δ_j = {o.delta:<8g} bound {_bounds(o.bounds):22} "
            f"max along the path {o.max_bound:.3e} at t = {o.max_bound_time:.3g}"
        )
    return "\n".join(lines)


def _bounds(bounds: list[str]) -> str:
    """``moments(24) × 2, moments(16) × 2`` for a box's four half-planes."""
    out: list[str] = []
    for b in dict.fromkeys(bounds):
        n = bounds.count(b)
        out.append(b if n == 1 else f"{b} × {n}")
    return ", ".join(out)


def _plan(sc, name: str, args):
    """A built-in planner's plan, or an open-loop plugin's trajectory with its certificate."""
    if name in planners():
        return plan(sc, delta=args.delta, planner=name, segments=args.segments, time_limit=args.time_limit)
    from deltalane import DeltalaneError
    from deltalane._core import check_delta
    from deltalane.plugins import plan_with, plugin

    p = plugin(name)
    if p.kind != "planner":
        raise DeltalaneError(f"--planner={name!r}: a {p.kind} plugin makes no plan at t0")
    if args.segments is not None or args.time_limit is not None:
        raise DeltalaneError(
            f"--planner={name!r}: --segments and --time-limit apply to the built-in planners"
        )
    return plan_with(p, sc, check_delta("--delta", args.delta) if args.delta is not None else sc.delta)


def run(args) -> int:
    sc = as_scenario(args.scenario)
    names = planners() if args.planner == "all" else [args.planner]
    plans = [_plan(sc, n, args) for n in names]
    for p in plans:
        print(summary(p))
    if args.json:
        out = Path(args.json)
        out.parent.mkdir(parents=True, exist_ok=True)
        doc = [json.loads(p.to_json(certificate=True)) for p in plans]
        tmp = out.with_name(f".{out.name}.tmp")
        tmp.write_text(json.dumps(doc[0] if len(doc) == 1 else doc, indent=1))
        tmp.replace(out)
        print(f"wrote {out}")
    if args.plot:
        print(f"wrote {plan_figure(sc, plans, args.plot)}")
    return 0 if all(p.certified for p in plans if p.planner == "sos") else 1
