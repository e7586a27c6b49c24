"""``deltalane sweep SCENARIO --out DIR``: the Δ calibration sweep (table, JSON and plot)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from deltalane._core import DeltalaneError, check_delta
from deltalane.atomic import write_text_atomic
from deltalane.commands._args import positive_int, seconds, seed
from deltalane.figures.calibration import calibration_figure
from deltalane.planning import as_scenario, planners
from deltalane.validation.montecarlo import DEFAULT_TIME_LIMIT_S
from deltalane.validation.sweep import DEFAULT_DELTAS, Sweep, run_sweep
from deltalane.validation.tightness import tightness_text


def deltas_arg(text: str) -> list[float]:
    """``0.01,0.02,0.05``: comma-separated risk bounds in (0, 1)."""
    try:
        out = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: expected comma-separated numbers, e.g. 0.01,0.1"
        ) from None
    if not out:
        raise argparse.ArgumentTypeError(f"{text!r}: expected at least one risk bound Δ")
    try:
        return [check_delta("Δ", d) for d in out]
    except DeltalaneError as e:
        raise argparse.ArgumentTypeError(f"{text!r}: {e}") from None


def add(sub) -> None:
    p = sub.add_parser("sweep", help="calibration sweep: plan and validate at several Δ")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument(
        "--deltas",
        type=deltas_arg,
        default=list(DEFAULT_DELTAS),
        help=f"comma-separated risk bounds (default {','.join(map(str, DEFAULT_DELTAS))})",
    )
    p.add_argument(
        "--planner",
        action="append",
        help=f"one of {', '.join(planners())} or all; repeat or separate by commas to overlay (default sos)",
    )
    p.add_argument("--segments", type=positive_int, help="number of linear pieces (default: the scenario's)")
    p.add_argument("--samples", type=positive_int, default=200_000, help="samples per plan (default 200000)")
    p.add_argument("--seed", type=seed, default=0, help="sampler seed, the same for every plan (default 0)")
    p.add_argument(
        "--confidence", type=float, default=0.95, help="confidence of the intervals (default 0.95)"
    )
    p.add_argument(
        "--grid", type=positive_int, default=101, help="grid times of the pointwise curves (default 101)"
    )
    p.add_argument(
        "--time-limit",
        type=seconds,
        default=DEFAULT_TIME_LIMIT_S,
        help="wall-clock budget of each validation [s], reported as time_limit when spent (default 600)",
    )
    p.add_argument("--out", required=True, help="output folder for calibration.{csv,json,png}")
    sim = p.add_argument_group("through the simulator (--sim)")
    sim.add_argument(
        "--sim", action="store_true", help="run highway-env campaigns instead of the model-level validator"
    )
    sim.add_argument(
        "--episodes", type=positive_int, default=200, help="episodes per planner and Δ (default 200)"
    )
    sim.add_argument("--vehicles", default="scripted", help="scripted (default) or idm")
    sim.add_argument("--tracking", default="ideal", help="ideal (default) or controller")
    sim.add_argument(
        "--workers", type=positive_int, help="worker processes (default: chosen from the episodes)"
    )
    sim.add_argument("--executor", default="local", help="local (default) or ray")
    sim.add_argument("--address", help="with --executor ray: the address of an existing Ray cluster")
    sim.add_argument(
        "--run-out",
        type=float,
        default=3.0,
        metavar="S",
        help="seconds each episode goes on after tf, the ego keeping its lane (default 3)",
    )
    p.set_defaults(func=run)


def _num(v, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def _ci(p, lo, hi) -> str:
    return "-" if p is None else f"{p:.5f} [{lo:.5f}, {hi:.5f}]"


def table(sweep: Sweep) -> str:
    """The calibration rows as a text table."""
    lines = [
        f"{'planner':7} {'Δ':>6} {'status':13} {'length':>9} {'bound':>9}  "
        f"{'pointwise max [CI]':28} {'bound/truth':>11}  {'trajectory risk [CI]':28} ok"
    ]
    for r in sweep.rows:
        pw = _ci(r.pointwise_max, r.pointwise_lo, r.pointwise_hi)
        tr = _ci(r.trajectory_risk, r.trajectory_lo, r.trajectory_hi)
        ok = "-" if r.bound_ok is None else "yes" if r.bound_ok else "NO"
        length, bound = _num(r.length, "9.4f"), _num(r.bound_max, "9.3e")
        hits = None if r.pointwise_max is None else round(r.pointwise_max * r.samples)
        ratio = tightness_text(r.bound_max, hits, r.pointwise_hi)
        lines.append(
            f"{r.planner:7} {r.delta:6g} {r.status:13} {length} {bound}  {pw:28} {ratio:>11}  {tr:28} {ok}"
        )
    return "\n".join(lines)


def write_outputs(sweep: Sweep, out: Path, title: str) -> None:
    """Writes ``calibration.{csv,json,png}`` into ``out`` (each atomically)."""
    write_text_atomic(out / "calibration.csv", sweep.to_csv())
    write_text_atomic(out / "calibration.json", sweep.to_json())
    calibration_figure(sweep.rows, out / "calibration.png", title=title, settings=sweep.settings)
    print(f"wrote {out / 'calibration.csv'}, {out / 'calibration.json'}, {out / 'calibration.png'}")


def run(args) -> int:
    sc = as_scenario(args.scenario)
    names = [n.strip() for group in (args.planner or ["sos"]) for n in group.split(",") if n.strip()]
    if args.sim:
        return run_sim(args, sc, names)
    sweep = run_sweep(
        sc,
        deltas=args.deltas,
        planner=names,
        samples=args.samples,
        seed=args.seed,
        confidence=args.confidence,
        grid=args.grid,
        segments=args.segments,
        progress=True,
        time_limit=args.time_limit,
    )
    print(table(sweep))
    write_outputs(sweep, Path(args.out), f"{sc.name}: calibration, {args.samples} samples")
    for r in sweep.broken():
        print(f"warning: {r.planner} at Δ = {r.delta:g} is Certified but its pointwise risk bound exceeds Δ")
    return 1 if sweep.broken() else 0


def run_sim(args, sc, names: list[str]) -> int:
    """``--sim``: one highway-env campaign per Δ; per-instant and per-episode rates against Δ."""
    from deltalane.campaign.sweep import run_sim_sweep

    out = Path(args.out)
    sweep = run_sim_sweep(
        args.scenario,
        deltas=args.deltas,
        planners=names,
        episodes=args.episodes,
        seed=args.seed,
        vehicles=args.vehicles,
        tracking=args.tracking,
        workers=args.workers,
        out=out,
        progress=True,
        executor=args.executor,
        address=args.address,
        run_out=args.run_out,
    )
    from deltalane.campaign import format_table

    for d in args.deltas:  # each Δ's verdicts beside the collision and goal rates
        summary = json.loads((out / "runs" / f"delta-{d:g}" / "summary.json").read_text())
        print(f"Δ = {d:g}:\n{format_table(summary['planners'], summary['confidence'])}\n")
    print(
        table(sweep)
        .replace("pointwise max [CI]", "max/instant [sim.]")
        .replace("trajectory risk [CI]", "per-episode [CI]    ")
    )
    write_outputs(
        sweep,
        out,
        f"{sc.name} in highway-env: circles per-instant, squares per-episode, {args.episodes} episodes",
    )
    broken = [r for r in sweep.rows if r.status == "Certified" and r.bound_ok is False]
    for r in broken:
        print(f"warning: {r.planner} at Δ = {r.delta:g} is Certified but its verdict is FAIL")
    return 1 if broken else 0
