"""MCAP episode logs: written by the Rust binding, read back by the ``mcap`` package, checked,
cut short, killed mid-run, replayed into Rerun and converted by the ``rerun`` CLI (no mocks)."""

from __future__ import annotations

import json
import math
import os
import re
import signal
import struct
import subprocess
import sys
from collections import Counter, defaultdict
from pathlib import Path

import deltalane
import pytest
from deltalane._core import OUTLINE_SPACING, EpisodeWriter
from deltalane.cli import main
from deltalane.replay import Footprint, check_file, read_episode, select_episodes, wire
from mcap.reader import make_reader

RERUN = Path(sys.executable).with_name("rerun")
STEPS, DT = 60, 0.1
VEHICLES = ("leader", "follower", "blocker")
META = dict(
    scenario_name="highway_lane_change",
    scenario_hash="f00d",
    seed=11,
    sample=4,
    planner="sos",
    delta=0.05,
    plan_status="Certified",
    certificate_summary_json='{"pieces": 6}',
)

# Written as a script so that the SIGKILL test can run it in a child process.
WRITER = """
import math, sys, time
from deltalane._core import EpisodeWriter

def ego(t):
    return (25.0 * t, min(4.0, 1.2 * t), 0.05, 5.0, 2.0)

def vehicle(k, t):
    return (30.0 + 20.0 * k + 18.0 * t, 4.0 * (k % 2), 0.0, 5.0, 2.0)

def write(path, *, k=0, steps=60, dt=0.1, collide_at=None, pause=0.0, meta=None):
    names = ("leader", "follower", "blocker")
    with EpisodeWriter(path, eta={"leader_offset": 0.5 + k, "leader_length": 4.8}, **meta) as w:
        w.log_road(2, 4.0, -10.0, 200.0)
        w.log_plan(0.0, [[0.0, 0.0], [40.0, 1.0], [80.0, 3.5], [120.0, 4.0]], [0.0, 1.5, 3.0, 4.5])
        w.log_expected_paths({n: [vehicle(i, 0.5 * j)[:2] for j in range(12)] for i, n in enumerate(names)})
        w.log_event(0.0, "info", "plan sos: Certified")
        for s in range(steps):
            t = s * dt
            vs = [(n, vehicle(i, t)) for i, n in enumerate(names)]
            w.log_step(t, ego(t), vs, [0.001 * s, 0.02, 0.0], [10.0 - 0.1 * s, 5.0, 20.0])
            for i, n in enumerate(names):
                x, y = vehicle(i, t)[:2]
                ring = [[x + 6 * math.cos(a / 8), y + 2.5 * math.sin(a / 8)] for a in range(50)]
                w.log_contour(t, n, ring)
            if collide_at is not None and s == collide_at:
                w.log_event(t, "error", f"collision at t = {t:.2f} s with leader")
            if pause:
                print(f"episode {k} step {s}", flush=True)
                time.sleep(pause)
"""
NS: dict = {}
exec(WRITER, NS)  # the same code as the child process runs


def write_episode(path: Path, **kw) -> Path:
    NS["write"](str(path), meta=META, **kw)
    return path


def expected_counts(steps: int = STEPS, events: int = 1) -> dict[str, int]:
    counts = {"/episode/meta": 1, "/world/road": 1, "/world/plan": 1, "/world/ego": steps}
    counts |= {"/scene/road": 1, "/scene/plan": 1, "/scene/vehicles": steps, "/tf": steps, "/plan/poses": 1}
    counts |= {"/metrics/delta": steps, "/events": events, "/scene/contours": steps * len(VEHICLES)}
    for v in VEHICLES:
        counts |= {f"/world/vehicles/{v}": steps, f"/world/contours/{v}": steps}
        counts |= {f"/metrics/risk_bound/{v}": steps, f"/metrics/clearance/{v}": steps}
        counts[f"/world/expected_paths/{v}"] = 1
    return counts


def protobuf_class(schema):
    """The message class of a protobuf schema, built from its FileDescriptorSet (independent of the
    decoders under test)."""
    descriptor_pb2 = pytest.importorskip("google.protobuf.descriptor_pb2")
    from google.protobuf import descriptor_pool, message_factory

    pool = descriptor_pool.DescriptorPool()
    for fd in descriptor_pb2.FileDescriptorSet.FromString(schema.data).file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))


def front_left(footprint) -> tuple[float, float]:
    x, y, h, length, width = footprint
    c, s = math.cos(h), math.sin(h)
    return (x + length / 2 * c - width / 2 * s, y + length / 2 * s + width / 2 * c)


def cdr_value(data: bytes) -> float:
    """The single value of a CDR ``Float64MultiArray`` whose one dimension is labelled ``value``."""
    assert data[:4] == b"\x00\x01\x00\x00"
    (dims, label_len) = struct.unpack_from("<II", data, 4)
    assert dims == 1 and data[12 : 12 + label_len] == b"value\x00"
    (n,) = struct.unpack_from("<I", data, 32)
    assert n == 1
    return struct.unpack_from("<d", data, 36)[0]  # 8-aligned after the 4-byte header


def test_round_trip_through_the_mcap_reader(tmp_path):
    path = write_episode(tmp_path / "episode_0000.mcap", collide_at=42)
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic: c for c in summary.channels.values()}
        stats = summary.statistics.channel_message_counts
        counts = {c.topic: stats[i] for i, c in summary.channels.items()}
        assert counts == expected_counts(events=2)
        for topic, c in topics.items():
            schema = summary.schemas[c.schema_id]
            want = {
                "/world": ("foxglove.PointCloud", "protobuf", "protobuf"),
                "/metri": ("std_msgs/msg/Float64MultiArray", "ros2msg", "cdr"),
                "/event": ("foxglove.Log", "protobuf", "protobuf"),
                "/scene": ("foxglove.SceneUpdate", "protobuf", "protobuf"),
                "/tf": ("foxglove.FrameTransform", "protobuf", "protobuf"),
                "/plan/": ("foxglove.PosesInFrame", "protobuf", "protobuf"),
                "/episo": ("deltalane_msgs/msg/EpisodeMeta", "ros2msg", "cdr"),
            }[topic[:6]]
            assert (schema.name, schema.encoding, c.message_encoding) == want, topic
        (meta_record,) = list(reader.iter_metadata())
        assert meta_record.name == "episode"
        assert meta_record.metadata["seed"] == "11" and meta_record.metadata["scenario_hash"] == "f00d"
        assert json.loads(meta_record.metadata["eta"]) == {"leader_offset": 0.5, "leader_length": 4.8}

        by_topic = defaultdict(list)
        for schema, channel, message in reader.iter_messages():
            by_topic[channel.topic].append((schema, message))

    # The ego's outline at step 20: the raw bytes at the offsets the fields declare.
    schema, message = by_topic["/world/ego"][20]
    assert message.log_time == 2_000_000_000
    cloud = wire.point_cloud(message.data)
    assert cloud.frame_id == "world" and cloud.stamp == 2.0
    assert list(cloud.fields) == ["x", "y", "z", "red", "green", "blue", "alpha"]
    ex, ey, h, length, width = NS["ego"](2.0)
    assert cloud.xy[0] == pytest.approx(front_left(NS["ego"](2.0)), abs=1e-12)
    assert set(cloud.fields["z"]) == {0.0} and set(cloud.fields["blue"]) == {255}
    # The replay recovers the whole footprint from the outline.
    fp = Footprint.from_outline(cloud.xy)
    assert (fp.x, fp.y, fp.heading, fp.length, fp.width) == pytest.approx(
        (ex, ey, h, length, width), abs=1e-9
    )

    _, message = by_topic["/events"][1]
    log = wire.log_message(message.data)
    assert (log.text, log.level, message.log_time) == (
        "collision at t = 4.20 s with leader",
        "ERROR",
        4_200_000_000,
    )
    _, message = by_topic["/metrics/risk_bound/leader"][30]
    assert cdr_value(message.data) == pytest.approx(0.03)
    assert cdr_value(by_topic["/metrics/clearance/blocker"][0][1].data) == 20.0
    assert cdr_value(by_topic["/metrics/delta"][0][1].data) == 0.05
    meta = wire.episode_meta(by_topic["/episode/meta"][0][1].data)
    assert meta["plan_status"] == "Certified" and meta["certificate_summary"] == {"pieces": 6}
    assert meta["eta"] == {"leader_offset": 0.5, "leader_length": 4.8} and meta["time_origin_ns"] == 0

    ep = read_episode(path)
    assert ep.complete and ep.undecoded == 0 and len(ep.ego) == STEPS
    assert ep.plans[0].waypoints.tolist() == [[0.0, 0.0], [40.0, 1.0], [80.0, 3.5], [120.0, 4.0]]
    assert len(ep.road) == 3 and ep.has_collision


def test_the_schemas_in_the_file_decode_its_messages(tmp_path):
    """Decoded by protobuf from the FileDescriptorSets the file carries: independent of our decoders."""
    pytest.importorskip("google.protobuf")
    path = write_episode(tmp_path / "episode_0000.mcap", collide_at=42)
    with open(path, "rb") as f:
        first = {}
        for schema, channel, message in make_reader(f).iter_messages():
            first.setdefault(channel.topic, []).append((schema, message))
    schema, message = first["/world/ego"][20]
    cloud = protobuf_class(schema).FromString(message.data)
    assert cloud.frame_id == "world" and cloud.timestamp.seconds == 2 and cloud.point_stride == 24
    assert [(f.name, f.offset, f.type) for f in cloud.fields] == [
        ("x", 0, 8),
        ("y", 8, 8),
        ("z", 16, 7),
        ("red", 20, 1),
        ("green", 21, 1),
        ("blue", 22, 1),
        ("alpha", 23, 1),
    ]  # float64, float32, uint8
    assert struct.unpack_from("<dd", cloud.data, 0) == pytest.approx(front_left(NS["ego"](2.0)), abs=1e-12)
    assert cloud.data[16:24] == bytes([0, 0, 0, 0, 0, 120, 255, 255])  # z = 0.0f, then the ego's colour
    schema, message = first["/events"][1]
    log = protobuf_class(schema).FromString(message.data)
    assert log.message == "collision at t = 4.20 s with leader" and log.level == 4  # ERROR
    schema, message = first["/world/plan"][0]
    plan = protobuf_class(schema).FromString(message.data)
    assert [f.name for f in plan.fields][:5] == ["x", "y", "z", "t", "knot"]


def test_binding_errors_are_deltalane_errors(tmp_path):
    path = tmp_path / "bad.mcap"
    w = EpisodeWriter(path, **META)
    with pytest.raises(deltalane.DeltalaneError, match=r"bad\.mcap: log_event: .*loud"):
        w.log_event(0.0, "loud", "x")
    with pytest.raises(deltalane.DeltalaneError, match=r"bad\.mcap: log_step: time t = NaN"):
        w.log_step(math.nan, (0, 0, 0, 5, 2), [], [], [])
    with pytest.raises(deltalane.DeltalaneError, match="2 waypoints and 1 times"):
        w.log_plan(0.0, [[0, 0], [1, 0]], [0.0])
    with pytest.raises(deltalane.DeltalaneError, match="list of"):
        w.log_expected_paths(3)
    with pytest.raises(
        deltalane.DeltalaneError, match=r"bad\.mcap: log_step: ego \(x, y, heading, length, width\)"
    ):
        w.log_step(0.0, (0, 0, 0, 5), [], [], [])
    with pytest.raises(deltalane.DeltalaneError, match=r"log_contour: points"):
        w.log_contour(0.0, "leader", [[0.0, "a"]])
    w.finish()
    assert w.finished
    with pytest.raises(deltalane.DeltalaneError, match="already finished"):
        w.log_event(1.0, "info", "late")
    with pytest.raises(deltalane.DeltalaneError, match=r"delta = 2"):
        EpisodeWriter(tmp_path / "d.mcap", **(META | {"delta": 2.0}))
    assert check_file(path).status == "ok"


def _messages(path: Path) -> list[tuple[str, int, bytes]]:
    with open(path, "rb") as f:
        return [
            (c.topic, m.log_time, m.data) for _, c, m in make_reader(f).iter_messages(log_time_order=False)
        ]


def test_logs_check_recovers_a_file_cut_in_the_middle(tmp_path, capsys):
    good = write_episode(tmp_path / "run" / "episode_0000.mcap")
    cut = write_episode(tmp_path / "run" / "episode_0001.mcap")
    data = cut.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    (tmp_path / "run" / "junk.mcap").write_bytes(b"not an mcap file")

    c = check_file(cut)
    assert c.status == "truncated" and 0 < c.messages < sum(expected_counts().values())
    assert c.counts["/episode/meta"] == 1 and c.counts["/world/ego"] >= 10
    full = expected_counts()
    assert all(n <= full[topic] for topic, n in c.counts.items())
    ep = read_episode(cut)  # the replay reads what was recovered
    assert not ep.complete and len(ep.ego) == c.counts["/world/ego"]

    report = tmp_path / "check.json"
    assert main(["logs", "check", str(tmp_path / "run"), "--json", str(report)]) == 1
    out = capsys.readouterr().out
    assert re.search(rf"^ok +{re.escape(str(good))}  {sum(full.values())} messages$", out, re.M)
    assert re.search(rf"^truncated +{re.escape(str(cut))}  recovered {c.messages} messages", out, re.M)
    assert re.search(r"^unreadable +\S*junk\.mcap  no MCAP magic", out, re.M)
    assert "/world/ego 60" in out
    doc = json.loads(report.read_text())
    assert [x["status"] for x in doc["checks"]] == ["ok", "truncated", "unreadable"]
    assert not list(tmp_path.glob(".check.json*"))  # written atomically: no temporary left
    assert main(["logs", "check", str(good)]) == 0


def test_sigkill_mid_run_loses_only_the_episode_in_progress(tmp_path):
    run = tmp_path / "run"
    script = WRITER + (
        "\nimport json\nmeta = json.loads(sys.argv[2])\n"
        "for k in range(5):\n"
        "    write(f'{sys.argv[1]}/episode_{k:04d}.mcap', k=k, pause=0.002, meta=meta)\n"
    )
    run.mkdir()
    cmd = [sys.executable, "-c", script, str(run), json.dumps(META)]
    with subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) as child:
        try:
            for line in child.stdout:
                if line.strip() == "episode 3 step 40":
                    os.kill(child.pid, signal.SIGKILL)
                    break
        finally:
            child.kill()
            child.wait(timeout=30)
    assert child.returncode == -signal.SIGKILL
    files = sorted(run.glob("*.mcap"))
    assert [p.name for p in files] == [f"episode_{k:04d}.mcap" for k in range(4)]
    for p in files[:3]:
        c = check_file(p)
        assert c.status == "ok" and dict(c.counts) == expected_counts(), p
        assert read_episode(p).meta["eta"]["leader_offset"] == 0.5 + int(p.stem[-1])
    in_progress = check_file(files[3])
    assert in_progress.status == "truncated" and in_progress.counts["/world/ego"] >= 10
    r = subprocess.run(
        [sys.executable, "-m", "deltalane.cli", "logs", "check", str(run), "--quiet"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 1
    flagged = [
        line.split()[1] for line in r.stdout.splitlines() if line.startswith(("truncated", "unreadable"))
    ]
    assert flagged == [str(files[3])]
    assert "4 files: 3 ok, 1 not ok" in r.stdout


def rrd_rows(path: Path) -> tuple[Counter, dict[str, set[str]]]:
    """Rows and component columns per entity path, from ``rerun rrd print``."""
    r = subprocess.run([RERUN, "rrd", "print", str(path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    rows: Counter = Counter()
    columns: dict[str, set[str]] = defaultdict(set)
    for m in re.finditer(r"with (\d+) rows \([^)]*\) - (\S+) - data columns: \[([^\]]*)\]", r.stdout):
        rows[m[2]] += int(m[1])
        columns[m[2]] |= set(m[3].split())
    return rows, columns


def rrd_values(path: Path, entity: str, component: str) -> list:
    """The non-null values of one component of one entity, read back with ``rerun.chunk``."""
    from rerun.chunk import RrdReader

    values = []
    for chunk in RrdReader(path).stream():
        if chunk.entity_path == entity:
            batch = chunk.to_record_batch()
            if component in batch.schema.names:
                values += [v for v in batch.column(component).to_pylist() if v is not None]
    return values


def test_replay_saves_an_rrd_with_the_expected_entities(tmp_path):
    log = write_episode(tmp_path / "episode_0000.mcap", collide_at=42)
    out = tmp_path / "replay.rrd"
    r = subprocess.run(
        [sys.executable, "-m", "deltalane.cli", "replay", str(log), "--save", str(out)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout and out.stat().st_size > 0
    rows, columns = rrd_rows(out)
    for name in VEHICLES:
        assert (
            rows[f"/world/vehicles/{name}"] == STEPS
            and "LineStrips2D:strips" in columns[f"/world/vehicles/{name}"]
        )
        assert (
            rows[f"/world/contours/{name}"] == STEPS
            and "LineStrips2D:strips" in columns[f"/world/contours/{name}"]
        )
        assert (
            rows[f"/metrics/risk/{name}"] >= STEPS and "Scalars:scalars" in columns[f"/metrics/risk/{name}"]
        )
        assert rows[f"/metrics/clearance/{name}"] >= STEPS
        assert "LineStrips2D:strips" in columns[f"/world/expected_paths/{name}"]
    assert rows["/world/ego"] == STEPS and "LineStrips2D:strips" in columns["/world/ego"]
    assert rows["/world/ego_trail"] == STEPS - 1
    assert "LineStrips2D:strips" in columns["/world/plan"]
    assert "LineStrips2D:strips" in columns["/world/road/edges"] and "/world/road/lanes" in columns
    assert rows["/metrics/risk/delta"] >= STEPS
    assert rows["/events"] == 2 and "TextLog:text" in columns["/events"]
    # The values: the ego's outline at step 20 (rotated by its heading), the collision event, the
    # leader's risk bound; a contour is closed.
    ego = NS["ego"](2.0)
    (strip,) = rrd_values(out, "/world/ego", "LineStrips2D:strips")[20]
    assert strip[0] == pytest.approx(front_left(ego), abs=1e-4) and strip[-1] == pytest.approx(strip[0])
    (ring,) = rrd_values(out, "/world/contours/leader", "LineStrips2D:strips")[0]
    assert len(ring) == 51 and ring[-1] == pytest.approx(ring[0])
    assert rrd_values(out, "/events", "TextLog:text")[1] == ["collision at t = 4.20 s with leader"]
    assert rrd_values(out, "/metrics/risk/leader", "Scalars:scalars")[30] == pytest.approx([0.03])
    # The log view: the same bound against the leader's Δ_j, as log10(bound / Δ_j), with the 0 line
    # and one marker per event at its time, on the 0 line of that view and of the clearances.
    ep = read_episode(log)
    delta_j = ep.meta.get("obstacle_delta", {}).get("leader", ep.delta.value[0])
    ratio = rrd_values(out, "/metrics/risk_ratio/leader", "Scalars:scalars")
    assert len(ratio) == len(rrd_values(out, "/metrics/risk/leader", "Scalars:scalars"))
    assert ratio[30] == pytest.approx([math.log10(0.03 / delta_j)])
    assert set(map(tuple, rrd_values(out, "/metrics/risk_ratio/delta", "Scalars:scalars"))) == {(0.0,)}
    for view in ("risk_ratio", "clearance"):
        assert rrd_values(out, f"/metrics/{view}/events/collision", "Scalars:scalars") == [[0.0]]


def test_raw_log_converts_to_rerun_with_vehicles_and_events(tmp_path):
    log = write_episode(tmp_path / "episode_0000.mcap", collide_at=42)
    out = tmp_path / "raw.rrd"
    r = subprocess.run(
        [RERUN, "mcap", "convert", str(log), "-o", str(out)], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0, r.stderr
    rows, columns = rrd_rows(out)
    for name in VEHICLES:
        assert (
            rows[f"/world/vehicles/{name}"] >= STEPS
            and "Points3D:positions" in columns[f"/world/vehicles/{name}"]
        )
        assert "Scalars:scalars" in columns[f"/metrics/risk_bound/{name}"]
    assert "Points3D:positions" in columns["/world/ego"]
    assert "TextLog:text" in columns["/events"]
    # Rerun decoded the points themselves (it needs x, y and z), in the one frame "world".
    outlines = rrd_values(out, "/world/ego", "Points3D:positions")
    ex, ey, h, length, width = NS["ego"](0.0)
    per_edge = [math.ceil(side / OUTLINE_SPACING) for side in (length, width)]
    assert len(outlines) == STEPS and len(outlines[0]) == 2 * sum(per_edge)
    c, sn = math.cos(h), math.sin(h)
    front_left = [ex + length / 2 * c - width / 2 * sn, ey + length / 2 * sn + width / 2 * c, 0.0]
    assert outlines[0][0] == pytest.approx(front_left, abs=1e-5)  # float32 in Rerun
    assert set(map(tuple, rrd_values(out, "/world/vehicles/leader", "CoordinateFrame:frame"))) == {("world",)}
    assert rrd_values(out, "/events", "TextLog:text")[-1] == ["collision at t = 4.20 s with leader"]
    # Cut short, it converts with --recover.
    cut = tmp_path / "cut.mcap"
    data = log.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    r = subprocess.run(
        [RERUN, "mcap", "convert", "--recover", str(cut), "-o", str(tmp_path / "cut.rrd")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stderr
    rows, _ = rrd_rows(tmp_path / "cut.rrd")
    assert 0 < rows["/world/ego"] < STEPS


def test_a_run_folder_replays_its_collisions_or_the_chosen_episode(tmp_path):
    for k in range(3):
        write_episode(tmp_path / f"episode_{k:04d}.mcap", steps=5, collide_at=2 if k == 1 else None)
    assert [p.name for p in select_episodes(tmp_path)] == ["episode_0001.mcap"]
    assert [p.name for p in select_episodes(tmp_path, episode=2)] == ["episode_0002.mcap"]
    with pytest.raises(FileNotFoundError, match="numbered 7"):
        select_episodes(tmp_path, episode=7)
    (tmp_path / "episode_0001.mcap").unlink()
    assert [p.name for p in select_episodes(tmp_path)] == ["episode_0000.mcap"]
    assert main(["replay", str(tmp_path), "--episode", "2"]) == 0
    assert (tmp_path / "episode_0002.rrd").stat().st_size > 0
    # A run with one folder per planner: episode K of each, side by side in one recording.
    for planner in ("mean", "sos"):
        write_episode(tmp_path / "run" / planner / "episode_0000.mcap", steps=3)
    assert len(select_episodes(tmp_path / "run", episode=0)) == 2
    assert main(["replay", str(tmp_path / "run"), "--episode", "0", "--save", str(tmp_path / "k0.rrd")]) == 0
    assert sorted(p.name for p in tmp_path.glob("k0*")) == ["k0.rrd"]
    rows, _ = rrd_rows(tmp_path / "k0.rrd")
    for planner in ("mean", "sos"):
        assert rows[f"/{planner}/world/ego"] == 3 and rows[f"/{planner}/events"] == 1
    assert main(["replay", str(tmp_path / "run"), "--episode", "0"]) == 0
    assert (tmp_path / "run" / "episode_0.rrd").stat().st_size > 0
