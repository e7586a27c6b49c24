"""``deltalane scenario check SCENARIO...``: validate files, print their compiled polynomials and moments."""

from __future__ import annotations

import sys

from deltalane import DeltalaneError, load_scenario


def add(sub) -> None:
    p = sub.add_parser("scenario", help="inspect scenario files")
    ssub = p.add_subparsers(dest="action", required=True, metavar="ACTION")
    c = ssub.add_parser("check", help="validate a scenario and print its polynomials and moments")
    c.add_argument("scenario", nargs="+", help="scenario TOML file(s)")
    c.set_defaults(func=run_check)


def describe(sc) -> str:
    lines = [f"{sc.path}: ok — {sc.name}"]
    if sc.description:
        lines.append(f"  {sc.description}")
    lines.append(
        f"  horizon [{sc.t0:g}, {sc.tf:g}], Δ = {sc.delta:g} ({sc.allocation}), {sc.segments} pieces"
    )
    goal = sc.goal_spec()
    if goal.kind == "point":
        lines.append(f"  start {list(sc.start)} → goal {list(goal.point)}")
    else:
        lines.append(f"  start {list(sc.start)} → lane {goal.lane} with x1 in {list(goal.x1_window)} at tf")
    ego = sc.ego()
    if ego["length"] > 0 or ego["width"] > 0:
        m = ego["tracking_margin"]
        x2 = sc.bounds()[1]
        shrunk = f", limits.x2 {list(x2)} shrunk to [{x2[0] + m:g}, {x2[1] - m:g}]" if x2 else ""
        lines.append(
            f"  ego {ego['length']:g} × {ego['width']:g} m, heading_max {ego['heading_max']:g} rad, "
            f"tracking margin {m:g} m (vehicle ego extents + {2 * m:g} m per axis{shrunk})"
        )
    lines.append("  parameters:")
    for p in sc.params():
        lines.append(
            f"    {p['name']:<18} {p['distribution']:<32} mean {p['mean']:.6g}, var {p['variance']:.6g}"
        )
    lines.append("  obstacles:")
    for o in sc.obstacles():
        kind = "static" if o["static"] else "moving"
        extra = f", {o['shape']} vehicle in lane {o['lane']}" if o["kind"] == "vehicle" else ""
        lines.append(f"    {o['name']} ({kind}{extra}, Δ = {o['delta']:g}, bound {o['bound']})")
        polys = [o[k] if isinstance(o[k], list) else [o[k]] for k in ("P", "E[P]", "E[P^2]")]
        sides = o.get("sides")
        for i, (p, mean, second) in enumerate(zip(*polys, strict=True)):
            if len(polys[0]) > 1:
                side = f" (clear when {sides[i]})" if sides else ""
                lines.append(f"      polynomial {i}{side}: {o['bounds'][i]}")
            lines.append(f"      P      = {p}")
            lines.append(f"      E[P]   = {mean}")
            lines.append(f"      E[P^2] = {second}")
        if len(polys[0]) == 1:
            lines.append(f"      bound  = {o['bounds'][0]}")
    return "\n".join(lines)


def run_check(args) -> int:
    """Checks every file given (a bad one does not stop the others); 2 if any failed."""
    failed = 0
    for path in args.scenario:
        try:
            sc = load_scenario(path)
        except DeltalaneError as e:
            failed += 1
            print(f"deltalane scenario: {e}", file=sys.stderr)
            continue
        print(describe(sc))
    if failed:
        print(f"deltalane scenario: {failed} of {len(args.scenario)} files failed", file=sys.stderr)
    return 2 if failed else 0
