"""``deltalane contours SCENARIO``: draw the Δ-risk contour map (seed Figures 2, 3)."""

from __future__ import annotations

from deltalane import load_scenario
from deltalane.commands._args import positive_int
from deltalane.figures.contours import contour_map


def add(sub) -> None:
    p = sub.add_parser("contours", help="draw the Δ-risk contour map of a scenario")
    p.add_argument("scenario", help="scenario TOML file")
    p.add_argument(
        "--delta", type=float, nargs="+", help="risk levels (default: 0.01 0.03 0.1 0.5 for static obstacles)"
    )
    p.add_argument(
        "--times", type=float, nargs="+", help="times to draw moving obstacles at (default t0, mid, tf)"
    )
    p.add_argument("--resolution", type=positive_int, default=400, help="grid points per axis (default 400)")
    p.add_argument("--out", required=True, help="output PNG file")
    p.set_defaults(func=run)


def run(args) -> int:
    sc = load_scenario(args.scenario)
    out = contour_map(sc, args.out, deltas=args.delta, times=args.times, resolution=args.resolution)
    print(f"wrote {out}")
    return 0
