"""``deltalane sweep --sim``: the calibration sweep through highway-env."""

import csv
import json

from deltalane.cli import main


def test_sim_sweep_gives_each_delta_its_verdict(scenarios_dir, tmp_path):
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
            # The guarantee: per obstacle and instant. The certified plan's simultaneous
            # (Bonferroni over 61 instants × 3 vehicles) lower bound never exceeds Δ: never a
            # FAIL; with 40 episodes the upper bound stays above 0.05 (not decided).
            assert r["status"] == "Certified" and float(r["pointwise_lo"]) <= float(r["delta"])
            assert r["bound_ok"] != "False", r
            if float(r["delta"]) == 0.05:
                assert float(r["pointwise_hi"]) > 0.05 and r["bound_ok"] == "", r
    collisions = {
        # at the worst instant of the horizon (in the run-out both egos are rear-ended)
        p: sum(round(float(r["pointwise_max"]) * int(r["samples"])) for r in rows if r["planner"] == p)
        for p in ("sos", "mean")
    }
    assert collisions["mean"] > collisions["sos"], collisions
    doc = json.loads((out / "calibration.json").read_text())
    assert doc["settings"]["mode"] == "sim"
    assert (out / "calibration.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "runs" / "delta-0.05" / "summary.json").exists()
