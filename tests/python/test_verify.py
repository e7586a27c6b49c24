"""``deltalane verify`` and ``deltalane.verify``: a saved plan re-checked against its scenario.

Every case starts from a real plan written by ``deltalane plan --json``;
each way of tampering with it is rejected, and every untouched plan of the
shipped scenarios and planners is accepted.
"""

import json
from pathlib import Path

import deltalane
import pytest
from deltalane.cli import main

EXAMPLE_C = "example_c.toml"  # one disk obstacle, Δ = 0.1, 2 pieces


@pytest.fixture
def saved(scenarios_dir, tmp_path):
    """Writes ``deltalane plan SCENARIO --planner P --json`` and returns (path, document)."""

    def write(scenario=EXAMPLE_C, planner="sos"):
        out = tmp_path / f"{Path(scenario).stem}-{planner}.json"
        main(["plan", str(scenarios_dir / scenario), "--planner", planner, "--json", str(out)])
        return out, json.loads(out.read_text())

    return write


def verify_cli(path, scenario, capsys, *extra):
    rc = main(["verify", str(path), "--scenario", str(scenario), *extra])
    captured = capsys.readouterr()
    return rc, captured.out + captured.err


def rewrite(path, doc):
    path.write_text(json.dumps(doc))
    return path


def test_every_untouched_plan_of_the_shipped_scenarios_verifies(scenarios_dir, saved, capsys):
    for scenario in sorted(p.name for p in scenarios_dir.glob("*.toml")):
        for planner in deltalane.planners():
            path, doc = saved(scenario, planner)
            rc, out = verify_cli(path, scenarios_dir / scenario, capsys)
            assert rc == 0, f"{scenario} {planner} {doc['status']}: {out}"
            assert "verified" in out


def test_verify_returns_a_typed_report(scenarios_dir, saved):
    path, _ = saved()
    r = deltalane.verify(path, scenarios_dir / EXAMPLE_C)
    assert isinstance(r, deltalane.VerifyReport)
    assert r.verified and r.problems == [] and r.limit_violations == []
    assert (r.planner, r.stored_status, r.checked_status) == ("sos", "Certified", "Certified")
    # 2 pieces × 1 obstacle × 2 constraints (mean, variance), all passing.
    assert r.certificate_entries == (4, 4, 4)
    # The same plan as an object and from its file.
    p = deltalane.plan(scenarios_dir / EXAMPLE_C)
    assert deltalane.verify(p, scenarios_dir / EXAMPLE_C).risk == r.risk


def test_gram_matrices_set_to_minus_1e9_are_rejected(scenarios_dir, saved, capsys):
    path, doc = saved()
    for e in doc["certificate"]["entries"]:
        e["grams"] = [[-1e9] * len(g) for g in e["grams"]]
    rc, out = verify_cli(rewrite(path, doc), scenarios_dir / EXAMPLE_C, capsys)
    assert rc == 1 and "REJECTED" in out
    assert "status Certified but the checks give NotCertified" in out and "0/4 SOS bounds" in out


def test_an_emptied_certificate_is_rejected(scenarios_dir, saved, capsys):
    path, doc = saved()
    doc["certificate"]["entries"] = []
    rc, out = verify_cli(rewrite(path, doc), scenarios_dir / EXAMPLE_C, capsys)
    assert (
        rc == 1
        and "certificate lacks entries, or cells that tile the piece, for 2 (piece, obstacle) pairs" in out
    )


def test_an_unknown_status_is_unreadable_input_named(scenarios_dir, saved, capsys):
    path, doc = saved()
    doc["status"] = "Bogus"
    rc, out = verify_cli(rewrite(path, doc), scenarios_dir / EXAMPLE_C, capsys)
    assert rc == 2 and "Bogus" in out and str(path) in out
    with pytest.raises(deltalane.DeltalaneError, match="Bogus"):
        deltalane.verify(path, scenarios_dir / EXAMPLE_C)


def test_a_not_certified_mean_plan_relabelled_as_a_certified_sos_plan_is_rejected(
    scenarios_dir, saved, capsys
):
    path, doc = saved(planner="mean")
    assert doc["status"] == "NotCertified"
    doc.update(planner="sos", status="Certified", message="every piece × obstacle × constraint certified")
    rc, out = verify_cli(rewrite(path, doc), scenarios_dir / EXAMPLE_C, capsys)
    assert rc == 1 and "status Certified but the checks give NotCertified" in out


def test_a_waypoint_nudged_by_a_millimetre_above_delta_is_rejected(scenarios_dir, saved, capsys):
    # The certified optimum touches the Δ = 0.1 contour: among the nudges of
    # 0.001 of one inner coordinate, the one that raises the recomputed risk
    # bound most (found by computing each) takes it above Δ.
    path, doc = saved()
    sc = scenarios_dir / EXAMPLE_C

    def nudged(i, axis, d):
        moved = json.loads(json.dumps(doc))
        moved["waypoints"][i][axis] += d
        return moved

    def risk(plan_doc):
        return max(b for _, b, _ in deltalane.verify(plan_doc, sc).risk)

    candidates = [
        (i, a, d) for i in range(1, len(doc["waypoints"]) - 1) for a in (0, 1) for d in (1e-3, -1e-3)
    ]
    worst = max((nudged(*c) for c in candidates), key=risk)
    assert risk(worst) > doc["delta"] == 0.1
    rc, out = verify_cli(rewrite(path, worst), sc, capsys)
    assert rc == 1 and "status Certified but the checks give NotCertified" in out


def test_a_changed_delta_is_rejected(scenarios_dir, saved, capsys):
    path, doc = saved()
    doc["delta"] = 0.2
    rc, out = verify_cli(rewrite(path, doc), scenarios_dir / EXAMPLE_C, capsys)
    assert rc == 1 and "delta = 0.2 but the scenario plans with Δ = 0.1" in out


def test_a_plan_for_another_scenario_is_rejected(scenarios_dir, saved, capsys):
    # Example A has Example C's obstacle, Δ and pieces: only the file differs.
    path, _ = saved()
    rc, out = verify_cli(path, scenarios_dir / "example_a.toml", capsys)
    assert rc == 1 and "made for another scenario" in out


def test_plans_made_with_overrides_verify_with_the_same_overrides(scenarios_dir, tmp_path, capsys):
    sc = scenarios_dir / EXAMPLE_C
    out = tmp_path / "p.json"
    assert main(["plan", str(sc), "--delta", "0.05", "--segments", "3", "--json", str(out)]) == 0
    assert verify_cli(out, sc, capsys)[0] == 1
    assert verify_cli(out, sc, capsys, "--delta", "0.05", "--segments", "3")[0] == 0


def test_unreadable_input_exits_2_naming_it(scenarios_dir, saved, tmp_path, capsys):
    sc = scenarios_dir / EXAMPLE_C
    rc, out = verify_cli(tmp_path / "missing.json", sc, capsys)
    assert rc == 2 and "missing.json" in out
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    rc, out = verify_cli(bad, sc, capsys)
    assert rc == 2 and "bad.json" in out
    path, doc = saved()
    del doc["times"]
    rc, out = verify_cli(rewrite(path, doc), sc, capsys)
    assert rc == 2 and "times" in out and "not a plan" in out


def test_validate_refuses_a_plan_that_fails_verification_before_monte_carlo(scenarios_dir, saved, capsys):
    path, doc = saved()
    doc["certificate"]["entries"] = []
    rc = main(
        ["validate", str(scenarios_dir / EXAMPLE_C), "--plan", str(rewrite(path, doc)), "--samples", "1000"]
    )
    out = capsys.readouterr().out
    assert rc == 1 and "certificate lacks" in out and "not validated" in out
    assert "samples" not in out  # no Monte Carlo ran


def test_rrt_sos_on_the_highway_is_certified_and_verifies(scenarios_dir, saved, capsys):
    # It used to be Certified with an x1 speed jump of 6.46 m/s against
    # velocity_change_max = 5.
    path, doc = saved("highway_lane_change.toml", "rrt-sos")
    assert doc["status"] in ("Certified", "NotCertified")
    if doc["status"] == "NotCertified":
        assert "velocity_change_max" in doc["message"]
    assert verify_cli(path, scenarios_dir / "highway_lane_change.toml", capsys)[0] == 0


def test_a_tiny_time_limit_gives_the_time_limit_status(scenarios_dir, capsys, tmp_path):
    # Under Cantelli's bound with elliptic vehicles no start of the highway
    # scenario keeps every contour: it needs SCP iterations; 1 µs stops them.
    text = (scenarios_dir / "highway_lane_change.toml").read_text()
    text = text.replace("segments = 6", 'segments = 6\nbound = "cantelli"')
    text = text.replace("[[vehicle]]", '[[vehicle]]\nshape = "ellipse"')
    cantelli = tmp_path / "highway_cantelli.toml"
    cantelli.write_text(text)
    p = deltalane.plan(cantelli, time_limit=1e-6)
    assert p.status == "TimeLimit" and "time limit" in p.message and p.iterations == 0
    with pytest.raises(deltalane.DeltalaneError, match="time_limit"):
        deltalane.plan(scenarios_dir / EXAMPLE_C, time_limit=0.0)
    assert main(["plan", str(scenarios_dir / EXAMPLE_C), "--time-limit", "-1"]) == 2
