"""Scenario suites: deterministic generation through the scenario compiler, stable ids, exports that
load back to the same scenario, graded difficulty, cut-ins whose simulated motion is the model's,
and bad suite files refused with the file and field named (exit 2)."""

from __future__ import annotations

import statistics
from pathlib import Path

import deltalane
import pytest
from deltalane.cli import main
from deltalane.sim import LaneChangeEnv
from deltalane.suite import generate, generate_all, load_suite
from deltalane.suite.file import parse_suite

ROOT = Path(__file__).resolve().parents[2]
TINY = ROOT / "tests" / "suites" / "tiny.toml"
HIGHWAY = ROOT / "suites" / "highway.toml"


def test_generation_is_deterministic_and_every_scenario_compiles() -> None:
    first, again = generate_all(load_suite(HIGHWAY)), generate_all(load_suite(HIGHWAY))
    assert len(first) == 100
    assert [g.text for g in first] == [g.text for g in again]
    assert len({g.text for g in first}) == 100  # 100 different scenarios
    for g in first:
        sc = g.compile()  # the compiler of scenario files, again
        assert sc.name == g.name and sc.road().lanes == g.lanes
        assert 2 <= g.lanes <= 4 and 1 <= g.vehicles <= 10
        assert sum(o["kind"] == "vehicle" for o in sc.obstacles()) == g.vehicles
        assert sc.goal_lane() is not None and abs(sc.goal_lane() - sc.lane_of(sc.start[1])) == 1


def test_the_suite_has_every_situation_and_grows_harder() -> None:
    scenarios = generate_all(load_suite(HIGHWAY))
    assert {(g.leader, g.cut_in) for g in scenarios} == {
        (True, False),
        (True, True),
        (False, False),
        (False, True),
    }
    assert {g.lanes for g in scenarios} == {2, 3, 4}
    easy, hard = scenarios[:25], scenarios[-25:]
    assert statistics.mean(g.vehicles for g in hard) > statistics.mean(g.vehicles for g in easy) + 3
    assert sum(g.cut_in for g in hard) > sum(g.cut_in for g in easy)
    assert [g.difficulty for g in scenarios] == [i / 99 for i in range(100)]


def test_ids_are_stable_when_scenarios_are_added_at_the_end() -> None:
    text = TINY.read_text(encoding="utf-8")
    three = generate_all(parse_suite(text, "tiny.toml"))
    six = generate_all(parse_suite(text.replace("scenarios = 3", "scenarios = 6"), "tiny.toml"))
    assert [g.id for g in three] == ["tiny/000", "tiny/001", "tiny/002"]
    assert [g.id for g in six][:3] == [g.id for g in three]
    assert [g.text for g in six][:3] == [g.text for g in three]
    # and another seed makes other scenarios
    other = generate_all(parse_suite(text.replace("seed = 7", "seed = 8"), "tiny.toml"))
    assert all(a.text != b.text for a, b in zip(three, other, strict=True))


def test_export_round_trips_through_scenario_check(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["suite", "export", str(TINY), str(tmp_path)]) == 0
    files = sorted(tmp_path.glob("*.toml"))
    assert [f.name for f in files] == ["tiny-000.toml", "tiny-001.toml", "tiny-002.toml"]
    assert main(["scenario", "check", *map(str, files)]) == 0
    for g, f in zip(generate_all(load_suite(TINY)), files, strict=True):
        loaded, made = deltalane.load_scenario(f), g.compile()
        assert loaded.hash == made.hash and loaded.params() == made.params()
        assert [o["P"] for o in loaded.obstacles()] == [o["P"] for o in made.obstacles()]
    assert main(["suite", "list", str(TINY)]) == 0
    out = capsys.readouterr().out
    assert "tiny/002" in out and "cut-in" in out


def cut_in_scenario() -> tuple[deltalane.Scenario, int]:
    """The first scenario of the highway suite with a cut-in, and the cut-in's obstacle index."""
    suite = load_suite(HIGHWAY)
    g = next(generate(suite, i) for i in range(suite.scenarios) if generate(suite, i).cut_in)
    sc = g.compile()
    return sc, [o["name"] for o in sc.obstacles()].index("cut_in")


def test_a_scripted_cut_in_moves_in_the_simulator_exactly_as_the_model_says() -> None:
    sc, j = cut_in_scenario()
    plan = deltalane.plan(sc, planner="mean")
    env = LaneChangeEnv(sc, plan=plan, vehicles="scripted")
    try:
        for k in (0, 5):
            _, info = env.reset(seed=3, options={"sample": k})
            eta = [info["eta"][p["name"]] for p in sc.params()]
            motion = sc.vehicle_motion(j, eta)
            assert motion.lateral_speed == info["eta"]["cut_in_lateral_speed"] != 0.0
            x1s, x2s = motion.track(1 / 15, env.n_steps)
            cut_in = env.others[j]
            lanes = set()
            for n in range(env.n_steps + 1):
                # bit for bit: the simulator's vehicle is the model's track
                assert (cut_in.position[0], cut_in.position[1]) == (x1s[n], x2s[n])
                assert x2s[n] == pytest.approx(motion.centre(sc.t0 + n / 15)[1], abs=1e-9)
                assert sc.contains(j, [x1s[n], x2s[n]], sc.t0 + n / 15, eta)  # the obstacle moves with it
                assert cut_in.lane_index == env.road.network.get_closest_lane_index(cut_in.position, 0.0)
                lanes.add(cut_in.lane_index[2])
                if n < env.n_steps:
                    env.step(None)
            assert len(lanes) == 2  # it changed lanes, and highway-env knows
    finally:
        env.close()


def bad_suite(tmp_path: Path, old: str, new: str) -> Path:
    text = TINY.read_text(encoding="utf-8")
    assert old in text
    path = tmp_path / "bad.toml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("old", "new", "named"),
    [
        ("vehicles = [1, 10]", "vehicles = [0, 12]", ["vary.vehicles", "1 … 10"]),
        ("lanes = [2, 4]", "lanes = [4, 2]", ["vary.lanes", "range"]),
        ("spread = 0.4", "", ["vary.spread: missing"]),
        ("spread = 0.4", "spread = 0.4\nwobble = 1.0", ["vary.wobble: unknown key"]),
        ("seed = 7", "seed = -1", ["suite.seed", "integer"]),
        ('name = "tiny"', 'name = "Tiny Suite"', ["suite.name"]),
        ("scenarios = 3", "scenarios = 0", ["suite.scenarios", "1 … 10000"]),
        ("heading_max = 0.15", "heading_max = 0.15\nstart = [0.0, 0.0]", ["template.ego.start", "generated"]),
        (
            "[template.road]",
            "[template.sensor]\nx = 1\n\n[template.road]",
            ["template.sensor: unknown table"],
        ),
        ("delta = 0.05", "delta = 1.5", ["tiny/000", "planner.delta"]),  # the compiler's own check
        ("[vary]", "[vary", ["not valid TOML"]),
    ],
)
def test_bad_suite_files_are_refused_naming_the_field(
    tmp_path: Path, capsys: pytest.CaptureFixture, old: str, new: str, named: list[str]
) -> None:
    path = bad_suite(tmp_path, old, new)
    for argv in (["suite", "list", str(path)], ["bench", str(path), "--out", str(tmp_path / "b")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert str(path) in err
        for word in named:
            assert word in err, err
    assert not (tmp_path / "b").exists()  # nothing written


def test_a_missing_suite_file_is_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["suite", "export", str(tmp_path / "none.toml"), str(tmp_path / "out")]) == 2
    assert "no such suite file" in capsys.readouterr().err
