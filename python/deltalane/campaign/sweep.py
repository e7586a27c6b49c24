"""The Δ calibration sweep through the simulator (``deltalane sweep --sim``).

For each Δ a highway-env campaign (:func:`deltalane.campaign.run_campaign`) runs
the planners on the same sampled episodes. Each row of the result reuses the
columns of the model-level sweep with simulator meanings:

- ``pointwise_*``: the guarantee's statistic — the largest per-instant
  footprint-overlap frequency over the instants of [t0, tf] and the vehicles,
  with its simultaneous (Bonferroni) Clopper–Pearson bounds
  (:mod:`deltalane.campaign.verdict`; what a certified plan bounds by Δ_j per
  obstacle and instant);
- ``trajectory_*``: the **per-episode** collision rate (a footprint overlap at
  some instant, run-out included), with its interval;
- ``bound_max``: the plan's largest Cantelli bound along its path;
- ``bound_ok``: True for the verdict ``PASS``, False for ``FAIL``, None for
  ``INCONCLUSIVE``; ``samples``: episodes.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from os import PathLike
from pathlib import Path

from tqdm import tqdm

from deltalane.planning import as_scenario, plan
from deltalane.sim.play import RUN_OUT_S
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
    run_out: float = RUN_OUT_S,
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
            ),
            run_out=run_out,
        )
        for name, s in result.summary["planners"].items():
            cantelli = length = None
            if name != "mobil":
                p = plan(sc, delta=d, planner=name)
                bounds = [b for _, b in p.max_risk_bound]
                cantelli = max(bounds) if bounds else None
                length = p.length
            g, coll = s["guarantee"], s["episode_collision"]
            worst = g["max"] or {"frequency": None}
            rows.append(
                SweepRow(
                    planner=name,
                    delta=d,
                    status=s["plan_status"],
                    length=length,
                    bound_max=cantelli,
                    pointwise_max=worst["frequency"],
                    pointwise_lo=g["max_lower"],
                    pointwise_hi=g["max_upper"],
                    trajectory_risk=coll["rate"],
                    trajectory_lo=coll["ci"][0],
                    trajectory_hi=coll["ci"][1],
                    bound_ok={"PASS": True, "FAIL": False}.get(s["verdict"]),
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
        "run_out": run_out,
        "pointwise": "max over the instants of [t0, tf] and the vehicles of the per-instant "
        "footprint-overlap frequency, simultaneous Clopper–Pearson bounds (Bonferroni)",
        "trajectory": "per-episode collision rate (footprint overlap at some instant, run-out included)",
        "ok": "the verdict: True for PASS, False for FAIL, None for INCONCLUSIVE",
    }
    return Sweep(scenario=sc.name, scenario_hash=sc.hash, settings=settings, rows=rows)
