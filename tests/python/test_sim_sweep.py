"""``deltalane sweep --sim``: the calibration sweep through highway-env."""

import csv
import json

from deltalane.cli import main


def test_sim_sweep_bounds_the_per_instant_rate_by_delta_for_every_delta(scenarios_dir, tmp_path):
    out = tmp_path / "cal"
    rc = main(
        [
            "sweep",
            str(scenarios_dir / "highway_lane_change.toml"),
            "--sim",
            "--deltas",
            "0.05,0.2",
            "--planner",
            "sos,mean",
            "--episodes",
            "40",
            "--seed",
            "3",
            "--workers",
            "1",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    rows = list(csv.DictReader((out / "calibration.csv").read_text().splitlines()))
    assert {(r["planner"], float(r["delta"])) for r in rows} == {
        (p, d) for p in ("sos", "mean") for d in (0.05, 0.2)
    }
    for r in rows:
        if r["planner"] == "sos":
            # The guarantee: per obstacle and instant; the per-instant rate over all
            # obstacles and steps has its 95 % Clopper–Pearson upper bound below Δ.
            assert r["status"] == "Certified"
            assert float(r["pointwise_hi"]) <= float(r["delta"]), r
    collisions = {
        p: sum(round(float(r["trajectory_risk"]) * int(r["samples"])) for r in rows if r["planner"] == p)
        for p in ("sos", "mean")
    }
    assert collisions["mean"] > collisions["sos"], collisions
    doc = json.loads((out / "calibration.json").read_text())
    assert doc["settings"]["mode"] == "sim"
    assert (out / "calibration.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "runs" / "delta-0.05" / "summary.json").exists()
