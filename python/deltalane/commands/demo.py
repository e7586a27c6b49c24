"""``deltalane demo``: the main job on the default scenario (what ``make demo`` runs)."""

from __future__ import annotations

import time
from pathlib import Path

from deltalane import load_scenario
from deltalane.commands.plan import summary
from deltalane.commands.scenario import describe
from deltalane.figures.contours import contour_map
from deltalane.figures.plans import plan_figure
from deltalane.planning import plan, planners


def add(sub) -> None:
    p = sub.add_parser("demo", help="run the main job on a scenario and write the report into logs/")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument("--out", default=None, help="output folder (default logs/demo-<scenario>-<timestamp>)")
    p.set_defaults(func=run)


def run(args) -> int:
    sc = load_scenario(args.scenario)
    out = Path(args.out or f"logs/demo-{sc.name}-{time.strftime('%Y%m%d-%H%M%S')}")
    out.mkdir(parents=True, exist_ok=True)
    print(describe(sc))
    scenarios = sorted(Path(args.scenario).resolve().parent.glob("*.toml"))
    for path in scenarios:
        other = load_scenario(path)
        png = contour_map(other, out / f"contours-{other.name}.png")
        print(f"wrote {png}")
    print(f"\nplanning {sc.name} at Δ = {sc.delta:g} with every planner:")
    plans = [plan(sc, planner=name) for name in planners()]
    for p in plans:
        print(summary(p))
    (out / "plans.json").write_text("[" + ",".join(p.to_json() for p in plans) + "]")
    print(f"wrote {plan_figure(sc, plans, out / f'plans-{sc.name}.png')}")
    return 0
