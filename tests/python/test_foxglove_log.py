"""An episode log of a real campaign read with the ``mcap`` package's standard decoders only
(``mcap-protobuf-support``, ``mcap-ros2-support``): every message decodes, the vehicles are
``foxglove.SceneUpdate`` cubes, ``/tf`` places the ego frame, the metadata is a ROS 2 message, and
log times are the run's start plus the simulation time. The shipped Foxglove layout names channels
the log has."""

from __future__ import annotations

import json
import math
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import pytest
from deltalane.campaign.episode_log import time_origin_ns
from deltalane.cli import main
from deltalane.replay import read_episode
from mcap.reader import make_reader

mcap_protobuf = pytest.importorskip("mcap_protobuf.decoder")
mcap_ros2 = pytest.importorskip("mcap_ros2.decoder")

ROOT = Path(__file__).resolve().parents[2]
HIGHWAY = ROOT / "scenarios" / "highway_lane_change.toml"
LAYOUT = ROOT / "docs" / "foxglove-layout.json"
START = 1_781_000_000  # SOURCE_DATE_EPOCH of the run [s]: 2026-06-09


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("foxglove") / "run"
    mp = pytest.MonkeyPatch()
    mp.setenv("SOURCE_DATE_EPOCH", str(START))
    try:
        argv = ["run", str(HIGHWAY), "--seed", "2", "--episodes", "1", "--planner", "mean"]
        assert main([*argv, "--workers", "1", "--out", str(out), "--no-progress"]) == 0
    finally:
        mp.undo()
    return out


def decoded(path: Path):
    with open(path, "rb") as f:
        reader = make_reader(
            f, decoder_factories=[mcap_protobuf.DecoderFactory(), mcap_ros2.DecoderFactory()]
        )
        yield from reader.iter_decoded_messages()


def test_every_message_decodes_with_the_standard_decoders(run_dir: Path) -> None:
    (log,) = run_dir.glob("episodes/mean/*.mcap")
    by_topic: dict[str, list] = defaultdict(list)
    schemas: dict[str, tuple[str, str]] = {}
    for schema, channel, message, msg in decoded(log):
        by_topic[channel.topic].append((message.log_time, msg))
        schemas[channel.topic] = (schema.name, schema.encoding)
    counts = Counter({t: len(v) for t, v in by_topic.items()})
    steps = counts["/world/ego"]
    assert steps > 10
    # Protobuf (Foxglove's schemas) or ROS 2 .msg: no JSON channel, nothing Foxglove must drop.
    assert {enc for _, enc in schemas.values()} == {"protobuf", "ros2msg"}
    assert schemas["/scene/vehicles"] == ("foxglove.SceneUpdate", "protobuf")
    assert schemas["/tf"] == ("foxglove.FrameTransform", "protobuf")
    assert schemas["/episode/meta"] == ("deltalane_msgs/msg/EpisodeMeta", "ros2msg")
    assert counts["/scene/vehicles"] == counts["/tf"] == steps

    # The metadata, decoded by mcap-ros2-support.
    ((t_meta, meta),) = by_topic["/episode/meta"]
    origin = time_origin_ns(json.loads((run_dir / "run.json").read_text())["started"])
    assert origin == START * 1_000_000_000
    assert (meta.planner, meta.seed, meta.sample, meta.time_origin_ns) == ("mean", 2, 0, origin)
    assert meta.delta == pytest.approx(0.05)
    assert json.loads(meta.certificate_summary)["planner"] == "mean"
    assert len(meta.eta_names) == len(meta.eta_values) > 0
    assert t_meta == origin

    # Cubes: the ego and the scenario's three vehicles, each at its footprint, rotated by its heading.
    ep = read_episode(log)
    k = steps // 2
    t_ns, update = by_topic["/scene/vehicles"][k]
    assert t_ns == origin + round(ep.ego[k][0] * 1e9)
    cubes = {e.id: e.cubes[0] for e in update.entities}
    assert set(cubes) == {"ego", "leader", "follower", "ahead"}
    for name, cube in cubes.items():
        f = ep.ego[k][1] if name == "ego" else ep.vehicles[name][k][1]
        q = cube.pose.orientation
        assert (cube.pose.position.x, cube.pose.position.y) == pytest.approx((f.x, f.y), abs=1e-9)
        assert 2 * math.atan2(q.z, q.w) == pytest.approx(f.heading, abs=1e-9)
        assert (cube.size.x, cube.size.y) == pytest.approx((f.length, f.width), abs=1e-9)
    assert update.entities[0].frame_id == "world"

    # /tf: the ego frame on the ego, in the world frame.
    t_tf, tf = by_topic["/tf"][k]
    assert t_tf == t_ns and (tf.parent_frame_id, tf.child_frame_id) == ("world", "ego")
    assert (tf.translation.x, tf.translation.y) == pytest.approx((ep.ego[k][1].x, ep.ego[k][1].y))

    # The plan as a line and as poses; the scalars as Float64MultiArray.
    (_, plan) = by_topic["/scene/plan"][0]
    assert len(plan.entities[0].lines[0].points) >= 2
    ((_, poses),) = by_topic["/plan/poses"]
    assert schemas["/plan/poses"] == ("foxglove.PosesInFrame", "protobuf")
    xy = np.array([(p.position.x, p.position.y) for p in poses.poses])
    assert np.allclose(xy, ep.plans[0].waypoints, atol=1e-12)
    _, risk = by_topic["/metrics/risk_bound/leader"][0]
    assert len(risk.data) == 1
    # The replay reads simulation seconds back from the epoch log times.
    assert (
        ep.ego[0][0] == pytest.approx(0.0) and 1.0 < ep.duration <= 4.0 + 3.0 + 1e-9
    )  # tf and the 3 s run-out


def test_the_run_level_log_decodes_with_the_standard_decoders(run_dir: Path) -> None:
    """What every episode shares is written once, in ``run_log.mcap``, and is left out of the
    episodes' logs; it decodes as they do."""
    (log,) = run_dir.glob("episodes/mean/*.mcap")
    episode_topics = {channel.topic for _, channel, _, _ in decoded(log)}
    by_topic: dict[str, list] = defaultdict(list)
    for _, channel, message, msg in decoded(run_dir / "run_log.mcap"):
        by_topic[channel.topic].append((message.log_time, msg))
    ((t_meta, meta),) = by_topic["/episode/meta"]
    assert (meta.plan_status, meta.planner, meta.seed, t_meta) == ("run", "", 2, START * 1_000_000_000)
    (_, road), (_, cloud) = by_topic["/scene/road"][0], by_topic["/world/road"][0]
    assert len(road.entities[0].lines) == 3  # two lanes: three lines
    assert len(cloud.data) > 0
    steps = len(read_episode(log).ego)
    for name in ("leader", "follower", "ahead"):
        assert len(by_topic[f"/world/contours/{name}"]) == steps
        assert len(by_topic[f"/world/expected_paths/{name}"]) == 1
    # The contours also as SceneUpdate closed lines, one entity per obstacle and time, with the
    # point cloud's points.
    loops: dict[str, list] = defaultdict(list)
    for t_ns, update in by_topic["/scene/contours"]:
        (entity,) = update.entities
        (line,) = entity.lines
        assert line.type == line.LINE_LOOP
        loops[entity.id].append((t_ns, [(p.x, p.y) for p in line.points]))
    assert set(loops) == {f"contour {name}" for name in ("leader", "follower", "ahead")}
    for name in ("leader", "follower", "ahead"):
        clouds = by_topic[f"/world/contours/{name}"]
        drawn = [t for t, c in clouds if len(c.data) // c.point_stride >= 2]
        assert [t for t, _ in loops[f"contour {name}"]] == drawn
    shared = {t for t in by_topic if t != "/episode/meta"}
    assert not shared & episode_topics
    # The replay reads the episode with them: contours at the episode's step times.
    ep = read_episode(log)
    assert ep.run_log == run_dir / "run_log.mcap" and len(ep.road) == 3
    assert [t for t, _ in ep.contours["leader"]] == pytest.approx([t for t, _ in ep.ego])


def test_the_foxglove_layout_names_channels_of_a_log(run_dir: Path) -> None:
    (log,) = run_dir.glob("episodes/mean/*.mcap")
    topics = {channel.topic for _, channel, _, _ in decoded(log)}
    topics |= {channel.topic for _, channel, _, _ in decoded(run_dir / "run_log.mcap")}
    layout = json.loads(LAYOUT.read_text())
    panels = layout["configById"]
    named: set[str] = set()
    for cfg in panels.values():
        named |= set(cfg.get("topics", {}))
        named |= {p["value"].split(".")[0] for p in cfg.get("paths", [])}
        for key in ("topicPath", "topicToRender"):
            if key in cfg:
                named.add(cfg[key].split(".")[0])
    assert named and named <= topics, named - topics
    three_d = [c for c in panels.values() if "followTf" in c]
    assert three_d and three_d[0]["followTf"] == "ego"

    def leaves(node) -> set[str]:
        return {node} if isinstance(node, str) else leaves(node["first"]) | leaves(node["second"])

    assert leaves(layout["layout"]) == set(panels)


@pytest.mark.parametrize("value", ["abc", "-5", "99999999999"])
def test_a_bad_source_date_epoch_is_refused_before_anything_is_written(tmp_path, monkeypatch, capsys, value):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", value)
    out = tmp_path / "run"
    argv = ["run", str(HIGHWAY), "--episodes", "1", "--planner", "mobil", "--out", str(out), "--no-progress"]
    assert main(argv) == 2
    assert f"SOURCE_DATE_EPOCH = {value!r}: expected" in capsys.readouterr().err
    assert not out.exists()
