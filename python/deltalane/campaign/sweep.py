"""The Δ calibration sweep through the simulator (``deltalane sweep --sim``).

For each Δ a highway-env campaign (:func:`deltalane.campaign.run_campaign`) runs
the planners on the same sampled episodes. Each row of the result reuses the
columns of the model-level sweep with simulator meanings:

- ``pointwise_*``: the **per-instant** rate — the fraction of simulation steps
  with footprint overlap, over all episode steps, with its Clopper–Pearson
  interval (what a certified plan bounds by Δ per obstacle and instant);
- ``trajectory_*``: the **per-episode** collision rate (highway-env's crash),
  with its interval;
- ``cantelli_max``: the plan's largest Cantelli bound along its path;
- ``bound_ok``: the per-instant upper bound ≤ Δ; ``samples``: episodes.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from os import PathLike
from pathlib import Path

from tqdm import tqdm

from deltalane.planning import as_scenario, plan
from deltalane.validation.sweep import Sweep, SweepRow


def run_sim_sweep(
    scenario: str | PathLike[str],
    deltas: Iterable[float],
    planners: Sequence[str] = ("sos",),
    episodes: int = 200,
    seed: int = 0,
    vehicles: str = "scripted",
    tracking: str = "ideal",
    workers: int | None = None,
    out: str | PathLike[str] = "logs/sim-sweep",
    progress: bool = False,
    executor: str = "local",
    address: str | None = None,
) -> Sweep:
    """Runs one campaign per Δ into ``out/runs/delta-<Δ>/`` (without per-episode logs), on the
    ``local`` worker pool or on Ray (``executor="ray"``, ``address`` of a cluster or None)."""
    from deltalane.campaign import Campaign, run_campaign

    sc = as_scenario(scenario)
    deltas = list(deltas)
    rows: list[SweepRow] = []
    for d in tqdm(deltas, desc=f"{sc.name} (sim)", disable=not progress, unit="Δ"):
        result = run_campaign(
            Campaign(
                scenario=scenario,
                episodes=episodes,
                delta=d,
                planners=tuple(planners),
                vehicles=vehicles,
                tracking=tracking,
                seed=seed,
                workers=workers,
                out=Path(out) / "runs" / f"delta-{d:g}",
                logs="none",
                progress=False,
                executor=executor,
                address=address,
            )
        )
        for name, s in result.summary["planners"].items():
            cantelli = length = None
            if name != "mobil":
                p = plan(sc, delta=d, planner=name)
                bounds = [b for _, b in p.max_risk_bound]
                cantelli = max(bounds) if bounds else None
                length = p.length
            inst, coll = s["per_instant"], s["collision"]
            rows.append(
                SweepRow(
                    planner=name,
                    delta=d,
                    status=s["plan_status"],
                    length=length,
                    cantelli_max=cantelli,
                    pointwise_max=inst["rate"],
                    pointwise_lo=inst["ci"][0],
                    pointwise_hi=inst["ci"][1],
                    trajectory_risk=coll["rate"],
                    trajectory_lo=coll["ci"][0],
                    trajectory_hi=coll["ci"][1],
                    bound_ok=inst["ci"][1] <= d,
                    samples=s["episodes"],
                )
            )
    settings = {
        "mode": "sim",
        "episodes": episodes,
        "seed": seed,
        "vehicles": vehicles,
        "tracking": tracking,
        "planners": list(planners),
        "deltas": deltas,
        "pointwise": "per-instant footprint-overlap rate over all episode steps",
        "trajectory": "per-episode highway-env collision rate",
    }
    return Sweep(scenario=sc.name, scenario_hash=sc.hash, settings=settings, rows=rows)
