"""The report's own figure: the per-instant collision frequency against t, per planner, with Δ."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from deltalane.figures.style import plt, save

__all__ = ["frequency_figure"]


def frequency_figure(summary: dict[str, Any], out: str | Path) -> Path:
    """One panel per planner: each vehicle's per-instant footprint-overlap frequency over the horizon
    and the run-out (shaded), its Δ_j dashed, and the largest simultaneous upper bound dotted."""
    planners = summary["planners"]
    fig, axes = plt.subplots(len(planners), 1, figsize=(8, 2.4 * max(1, len(planners))), squeeze=False)
    for ax, (name, s) in zip(axes[:, 0], planners.items(), strict=True):
        g, r = s["guarantee"], s["run_out_instants"]
        for vehicle, freq in g["frequency"].items():
            (line,) = ax.plot(g["t"], freq, label=vehicle)
            ax.plot(r["t"], r["frequency"].get(vehicle, []), color=line.get_color(), alpha=0.5)
        if r["t"]:
            ax.axvspan(r["t"][0], r["t"][-1], color="0.9", zorder=0, label="run-out (outside the guarantee)")
        for d in sorted(set(g["delta"].values())):
            ax.axhline(d, color="k", ls="--", lw=1, label=f"Δ = {d:g}")
        if g["max_upper"] is not None:
            ax.axhline(g["max_upper"], color="tab:red", ls=":", lw=1, label="simultaneous upper bound")
        ax.set_title(f"{name}: {s['verdict']}", fontsize=10)
        ax.set_ylabel("per-instant freq.")
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=7, loc="upper left")
    axes[-1, 0].set_xlabel("t [s]")
    fig.tight_layout()
    return save(fig, out)
