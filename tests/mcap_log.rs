//! Episode logs round-trip through the `mcap` crate's reader: channels,
//! schemas, message counts and decoded values; a run log draws each
//! obstacle's contour at its own Δ_j.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use deltalane::mcap_log::{
    EpisodeInfo, EpisodeMeta, EpisodeWriter, Footprint, Level, McapLogError, RoadGeometry,
    OUTLINE_SPACING,
};
use deltalane::scenario::{DeltaError, Scenario};
use deltalane::sim::{StepProbe, Trace};
use foxglove::messages::packed_element_field::NumericType;
use foxglove::messages::{FrameTransform, Log, PointCloud, SceneUpdate};
use foxglove::Decode;

mod episode_support;
use episode_support::run_log_and_trace;

const STEPS: usize = 60;
const DT: f64 = 0.1;
const VEHICLES: [&str; 3] = ["leader", "follower", "blocker"];

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("deltalane-mcap-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn meta() -> EpisodeMeta {
    EpisodeMeta {
        scenario_name: "highway_lane_change".into(),
        scenario_hash: "abc123".into(),
        seed: 7,
        sample: 3,
        planner: "sos".into(),
        delta: 0.05,
        plan_status: "Certified".into(),
        certificate_summary_json: r#"{"pieces": 6, "min_margin": 0.01}"#.into(),
        eta: vec![
            ("leader_offset".into(), 1.25),
            ("leader_length".into(), 4.9),
        ],
        obstacle_delta: Vec::new(),
        time_origin_ns: ORIGIN,
    }
}

/// Simulation time 0 as a log time \[ns since the Unix epoch\]: 2023-11-14.
const ORIGIN: u64 = 1_700_000_000_000_000_000;

fn ego_at(t: f64) -> Footprint {
    Footprint {
        x: 25.0 * t,
        y: 0.4 * t,
        heading: 0.05,
        length: 5.0,
        width: 2.0,
    }
}

fn vehicle_at(k: usize, t: f64) -> Footprint {
    Footprint {
        x: 30.0 + 20.0 * k as f64 + 18.0 * t,
        y: 4.0 * (k % 2) as f64,
        heading: 0.0,
        length: 5.0,
        width: 2.0,
    }
}

/// Writes a 60-step, 3-vehicle episode with a contour per vehicle every
/// step; returns the logging time per step [s].
fn write_episode(path: &Path) -> f64 {
    let mut w = EpisodeWriter::create(path, &meta()).unwrap();
    w.log_road(&RoadGeometry {
        lanes: 2,
        lane_width: 4.0,
        x_min: -10.0,
        x_max: 200.0,
    })
    .unwrap();
    let waypoints = [[0.0, 0.0], [40.0, 1.0], [80.0, 3.5], [120.0, 4.0]];
    w.log_plan(0.0, &waypoints, &[0.0, 1.5, 3.0, 4.5]).unwrap();
    let paths: Vec<(String, Vec<[f64; 2]>)> = VEHICLES
        .iter()
        .enumerate()
        .map(|(k, n)| {
            let path = (0..=10)
                .map(|i| vehicle_at(k, i as f64 * 0.6))
                .map(|f| [f.x, f.y])
                .collect();
            (n.to_string(), path)
        })
        .collect();
    w.log_expected_paths(&paths).unwrap();
    w.log_event(0.0, Level::Info, "plan sos: Certified")
        .unwrap();
    let start = Instant::now();
    for s in 0..STEPS {
        let t = s as f64 * DT;
        let vehicles: Vec<(&str, Footprint)> = VEHICLES
            .iter()
            .enumerate()
            .map(|(k, n)| (*n, vehicle_at(k, t)))
            .collect();
        let risk = [0.01 * s as f64, 0.02, 0.0];
        let clearance = [10.0 - 0.1 * s as f64, 5.0, 20.0];
        w.log_step(t, ego_at(t), &vehicles, &risk, &clearance)
            .unwrap();
        for (k, n) in VEHICLES.iter().enumerate() {
            let c = vehicle_at(k, t);
            let ring: Vec<[f64; 2]> = (0..48)
                .map(|i| {
                    let a = i as f64 * std::f64::consts::TAU / 48.0;
                    [c.x + 6.0 * a.cos(), c.y + 2.5 * a.sin()]
                })
                .collect();
            w.log_contour(t, n, &ring).unwrap();
        }
    }
    w.log_event(4.2, Level::Error, "collision at t = 4.20 s with leader")
        .unwrap();
    let per_step = start.elapsed().as_secs_f64() / STEPS as f64;
    w.finish().unwrap();
    assert!(w.is_finished());
    per_step
}

/// One decoded message: topic, schema name, log time, data.
type Row = (String, String, u64, Vec<u8>);

fn read_all(path: &Path) -> Vec<Row> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let schema = m
                .channel
                .schema
                .as_ref()
                .map(|s| s.name.clone())
                .unwrap_or_default();
            (
                m.channel.topic.clone(),
                schema,
                m.log_time,
                m.data.into_owned(),
            )
        })
        .collect()
}

/// The `(x, y)` of every point of a decoded point cloud.
/// The `x`, `y` of a cloud's points, float64 or float32 as its fields say.
fn xy(cloud: &PointCloud) -> Vec<[f64; 2]> {
    let stride = cloud.point_stride as usize;
    let field = |name: &str| cloud.fields.iter().find(|f| f.name == name).unwrap();
    let (ox, oy) = (field("x").offset as usize, field("y").offset as usize);
    let single = field("x").r#type == NumericType::Float32 as i32;
    let f = |b: &[u8], o: usize| {
        if single {
            f32::from_le_bytes(b[o..o + 4].try_into().unwrap()) as f64
        } else {
            f64::from_le_bytes(b[o..o + 8].try_into().unwrap())
        }
    };
    cloud
        .data
        .chunks(stride)
        .map(|p| [f(p, ox), f(p, oy)])
        .collect()
}

/// The value of a one-element `Float64MultiArray` in CDR.
fn cdr_scalar(data: &[u8]) -> f64 {
    assert_eq!(&data[..4], &[0, 1, 0, 0], "CDR little-endian header");
    f64::from_le_bytes(data[data.len() - 8..].try_into().unwrap())
}

#[test]
fn episode_round_trips_through_the_mcap_reader() {
    let path = tmp("round_trip.mcap");
    write_episode(&path);
    let rows = read_all(&path);

    let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
    let mut schemas: BTreeMap<&str, &str> = BTreeMap::new();
    for (topic, schema, _, _) in &rows {
        *counts.entry(topic).or_default() += 1;
        schemas.insert(topic, schema);
    }
    let n = STEPS;
    let mut expected: BTreeMap<String, usize> = BTreeMap::from([
        ("/episode/meta".into(), 1),
        ("/world/road".into(), 1),
        ("/world/plan".into(), 1),
        ("/world/ego".into(), n),
        ("/scene/road".into(), 1),
        ("/scene/plan".into(), 1),
        ("/plan/poses".into(), 1),
        ("/scene/vehicles".into(), n),
        ("/tf".into(), n),
        ("/metrics/delta".into(), n),
        ("/events".into(), 2),
        // one closed line per vehicle and step
        ("/scene/contours".into(), n * VEHICLES.len()),
    ]);
    for v in VEHICLES {
        for (prefix, count) in [
            ("/world/vehicles", n),
            ("/world/expected_paths", 1),
            ("/world/contours", n),
            ("/metrics/risk_bound", n),
            ("/metrics/clearance", n),
        ] {
            expected.insert(format!("{prefix}/{v}"), count);
        }
    }
    let counts: BTreeMap<String, usize> = counts
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
    assert_eq!(counts, expected);

    for (topic, schema) in &schemas {
        let want = if topic.starts_with("/world/") {
            "foxglove.PointCloud"
        } else if topic.starts_with("/metrics/") {
            "std_msgs/msg/Float64MultiArray"
        } else if topic.starts_with("/scene/") {
            "foxglove.SceneUpdate"
        } else if *topic == "/plan/poses" {
            "foxglove.PosesInFrame"
        } else if *topic == "/tf" {
            "foxglove.FrameTransform"
        } else if *topic == "/events" {
            "foxglove.Log"
        } else {
            "deltalane_msgs/msg/EpisodeMeta"
        };
        assert_eq!(*schema, want, "schema of {topic}");
    }

    // The ego outline at step 10 starts at the front-left corner, in "world".
    let (_, _, time, data) = rows.iter().filter(|r| r.0 == "/world/ego").nth(10).unwrap();
    assert_eq!(*time, ORIGIN + 1_000_000_000);
    let cloud = PointCloud::decode(data.as_slice()).unwrap();
    assert_eq!(cloud.frame_id, "world");
    let corner = ego_at(1.0).corners()[0];
    let first = xy(&cloud)[0];
    assert!((first[0] - corner[0]).abs() < 1e-12 && (first[1] - corner[1]).abs() < 1e-12);
    assert_eq!(xy(&cloud).len(), ego_at(1.0).outline(OUTLINE_SPACING).len());

    // The same step's cubes: the ego's rotated by its heading, a vehicle's
    // sized as its footprint; the transform puts the ego frame on the ego.
    let (_, _, time, data) = rows
        .iter()
        .filter(|r| r.0 == "/scene/vehicles")
        .nth(10)
        .unwrap();
    assert_eq!(*time, ORIGIN + 1_000_000_000);
    let update = SceneUpdate::decode(data.as_slice()).unwrap();
    let ids: Vec<&str> = update.entities.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["ego", "leader", "follower", "blocker"]);
    let cube = update.entities[0].cubes[0];
    let pose = cube.pose.unwrap();
    let (p, q) = (pose.position.unwrap(), pose.orientation.unwrap());
    assert!((p.x - ego_at(1.0).x).abs() < 1e-12 && (p.y - ego_at(1.0).y).abs() < 1e-12);
    assert!((2.0 * q.z.atan2(q.w) - 0.05).abs() < 1e-12, "yaw of {q:?}");
    let size = update.entities[2].cubes[0].size.unwrap();
    assert_eq!((size.x, size.y), (5.0, 2.0));
    let stamp = update.entities[0].timestamp.unwrap();
    assert_eq!(stamp.sec() as u64, ORIGIN / 1_000_000_000 + 1);
    let tf = rows.iter().filter(|r| r.0 == "/tf").nth(10).unwrap();
    let tf = FrameTransform::decode(tf.3.as_slice()).unwrap();
    assert_eq!(
        (tf.parent_frame_id.as_str(), tf.child_frame_id.as_str()),
        ("world", "ego")
    );
    assert_eq!(tf.translation.unwrap().x, ego_at(1.0).x);

    // The plan keeps its waypoints (knot = 1) with their times.
    let plan = rows.iter().find(|r| r.0 == "/world/plan").unwrap();
    let cloud = PointCloud::decode(plan.3.as_slice()).unwrap();
    let names: Vec<&str> = cloud.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        ["x", "y", "z", "t", "knot", "red", "green", "blue", "alpha"]
    );
    let points = xy(&cloud);
    assert_eq!(points.first(), Some(&[0.0, 0.0]));
    assert_eq!(points.last(), Some(&[120.0, 4.0]));

    // Scalars: the risk bound of "leader" at step 30 and Δ.
    let risk = rows
        .iter()
        .filter(|r| r.0 == "/metrics/risk_bound/leader")
        .nth(30)
        .unwrap();
    assert_eq!(risk.2, ORIGIN + 3_000_000_000);
    assert!((cdr_scalar(&risk.3) - 0.3).abs() < 1e-12);
    let delta = rows.iter().find(|r| r.0 == "/metrics/delta").unwrap();
    assert_eq!(cdr_scalar(&delta.3), 0.05);

    // Events and the JSON meta.
    let last = rows.iter().rfind(|r| r.0 == "/events").unwrap();
    let log = Log::decode(last.3.as_slice()).unwrap();
    assert_eq!(log.message, "collision at t = 4.20 s with leader");
    assert_eq!(log.level, foxglove::messages::log::Level::Error as i32);
    assert_eq!(last.2, ORIGIN + 4_200_000_000);
    // The meta message (CDR) at the time origin: its strings, in order, and
    // the time origin last.
    let meta_row = rows.iter().find(|r| r.0 == "/episode/meta").unwrap();
    assert_eq!(meta_row.2, ORIGIN);
    let text = String::from_utf8_lossy(&meta_row.3);
    let at = |s: &str| text.find(s).unwrap_or_else(|| panic!("{s} in {text}"));
    assert!(at("highway_lane_change") < at("abc123") && at("abc123") < at("Certified"));
    assert!(at(r#""pieces":6"#) < at("leader_offset"));
    let tail: [u8; 8] = meta_row.3[meta_row.3.len() - 8..].try_into().unwrap();
    assert_eq!(u64::from_le_bytes(tail), ORIGIN);

    // The summary is complete: statistics, index and the metadata record.
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    assert_eq!(
        summary.stats.as_ref().unwrap().message_count as usize,
        rows.len()
    );
    assert!(!summary.chunk_indexes.is_empty());
    let index = summary
        .metadata_indexes
        .iter()
        .find(|i| i.name == "episode")
        .unwrap();
    let record = mcap::read::metadata(&bytes, index).unwrap();
    assert_eq!(record.metadata["scenario_hash"], "abc123");
    assert_eq!(record.metadata["plan_status"], "Certified");
    assert_eq!(record.metadata["delta"], "0.05");
}

#[test]
fn dropping_an_unfinished_writer_finishes_the_file() {
    let path = tmp("dropped.mcap");
    {
        let mut w = EpisodeWriter::create(&path, &meta()).unwrap();
        w.log_event(0.5, Level::Warning, "fallback to lane keeping")
            .unwrap();
    }
    let bytes = std::fs::read(&path).unwrap();
    assert!(mcap::Summary::read(&bytes).unwrap().is_some());
    assert_eq!(read_all(&path).len(), 2);
}

#[test]
fn bad_input_is_an_error_naming_the_file() {
    let path = tmp("bad.mcap");
    let mut w = EpisodeWriter::create(&path, &meta()).unwrap();
    let e = w.log_event(f64::NAN, Level::Info, "x").unwrap_err();
    assert!(matches!(e, McapLogError::Invalid { .. }));
    let msg = e.to_string();
    assert!(
        msg.contains("bad.mcap") && msg.contains("log_event") && msg.contains("NaN"),
        "{msg}"
    );
    let e = w
        .log_plan(0.0, &[[0.0, 0.0], [1.0, 0.0]], &[0.0])
        .unwrap_err();
    assert!(e.to_string().contains("2 waypoints and 1 times"), "{e}");
    let bad = Footprint {
        x: f64::INFINITY,
        ..ego_at(0.0)
    };
    assert!(w.log_step::<&str>(0.0, bad, &[], &[], &[]).is_err());
    w.finish().unwrap();
    w.finish().unwrap();
    let e = w.log_event(1.0, Level::Info, "late").unwrap_err();
    assert!(matches!(e, McapLogError::Finished { .. }), "{e}");
    assert!("loud".parse::<Level>().is_err());
    assert_eq!("WARN".parse::<Level>(), Ok(Level::Warning));

    let mut m = meta();
    m.delta = 1.5;
    let e = EpisodeWriter::create(tmp("bad_delta.mcap"), &m)
        .err()
        .unwrap();
    // The writer refuses Δ by the scenario's one rule, with its message.
    let rule = DeltaError(1.5).to_string();
    assert!(e.to_string().ends_with(&format!("create: {rule}")), "{e}");
    let e = EpisodeWriter::create("/proc/deltalane/x.mcap", &meta())
        .err()
        .unwrap();
    assert!(e.to_string().starts_with("/proc/deltalane/x.mcap"), "{e}");
}

#[test]
fn a_file_cut_short_keeps_its_earlier_chunks() {
    let path = tmp("cut.mcap");
    write_episode(&path);
    let bytes = std::fs::read(&path).unwrap();
    let cut = &bytes[..bytes.len() / 2];
    assert!(mcap::Summary::read(cut).is_err() || mcap::Summary::read(cut).unwrap().is_none());
    let mut recovered = 0;
    for m in mcap::MessageStream::new(cut).unwrap() {
        match m {
            Ok(_) => recovered += 1,
            Err(_) => break,
        }
    }
    let total = read_all(&path).len();
    assert!(
        recovered > 0 && recovered < total,
        "recovered {recovered} of {total}"
    );
}

/// Prints bytes per episode and logging time per step (not a timing assertion).
#[test]
fn measure_size_and_time_per_step() {
    let path = tmp("measure.mcap");
    let per_step = write_episode(&path);
    let bytes = std::fs::metadata(&path).unwrap().len();
    println!(
        "episode log: {STEPS} steps, {} vehicles: {bytes} bytes, {:.1} µs per step (log_step + {} contours)",
        VEHICLES.len(),
        per_step * 1e6,
        VEHICLES.len()
    );
    assert!(bytes < 2_000_000, "{bytes} bytes");
}

/// The highway scenario with `allocation = "total"` and the follower's own
/// Δ = 0.01: Δ = 0.05 leaves 0.02 each to the leader and the vehicle ahead.
fn total_allocation() -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/highway_lane_change.toml"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let text = text
        .replacen(
            "segments = 6\n",
            "segments = 6\nallocation = \"total\"\n",
            1,
        )
        .replacen(
            "name = \"follower\"",
            "delta = 0.01\nname = \"follower\"",
            1,
        );
    Scenario::from_toml_str(&text, Path::new("highway_total.toml")).unwrap()
}

const EPISODE: EpisodeInfo<'static> = EpisodeInfo {
    seed: 3,
    sample: 0,
    planner: "mean",
    plan_status: "NotCertified",
    eta: Vec::new(),
};

#[test]
fn a_run_log_draws_each_contour_at_its_obstacles_delta_j() {
    let sc = total_allocation();
    let expected = [("leader", 0.02), ("follower", 0.01), ("ahead", 0.02)];
    let (log, trace) = run_log_and_trace(&sc, 61);
    let mut log = log.with_time_origin(ORIGIN);
    for ((name, d), (want, dj)) in log.vehicle_deltas().iter().zip(expected) {
        assert_eq!(name, want);
        assert!((d - dj).abs() < 1e-12, "{name}: Δ_j = {d}");
    }
    let path = tmp("total.mcap");
    log.write(&path, &EPISODE, None, &trace, &[]).unwrap();
    let rows = read_all(&path);
    for (j, (name, dj)) in expected.iter().enumerate() {
        let contour = &sc.contours()[j];
        let clouds: Vec<&Row> = rows
            .iter()
            .filter(|r| r.0 == format!("/world/contours/{name}"))
            .collect();
        assert_eq!(clouds.len(), 61);
        for row in clouds {
            let t = (row.2 - ORIGIN) as f64 * 1e-9;
            let points = xy(&PointCloud::decode(row.3.as_slice()).unwrap());
            assert!(!points.is_empty(), "{name} at t = {t}");
            for p in points {
                let risk = contour.bound_at(p, t);
                assert!(
                    (risk - dj).abs() < 1e-5,
                    "{name} at t = {t}: {p:?} has risk {risk}, Δ_j = {dj}"
                );
            }
        }
        let series: Vec<f64> = rows
            .iter()
            .filter(|r| r.0 == format!("/metrics/delta/{name}"))
            .map(|r| cdr_scalar(&r.3))
            .collect();
        assert_eq!(series.len(), 61);
        assert!(
            series.iter().all(|d| (d - dj).abs() < 1e-12),
            "{name}: {series:?}"
        );
    }
}

#[test]
fn a_run_log_reuses_its_drawings_for_shorter_episodes_byte_for_byte() {
    let sc = total_allocation();
    let (mut reused, long) = run_log_and_trace(&sc, 61);
    let (mut fresh, short) = run_log_and_trace(&sc, 30);
    let (a, b) = (tmp("reused.mcap"), tmp("fresh.mcap"));
    reused.write(&a, &EPISODE, None, &long, &[]).unwrap();
    reused.write(&a, &EPISODE, None, &short, &[]).unwrap();
    fresh.write(&b, &EPISODE, None, &short, &[]).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn a_run_log_refuses_a_trace_of_another_scenario_naming_the_file() {
    let sc = total_allocation();
    let (mut log, _) = run_log_and_trace(&sc, 1);
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/example_c.toml");
    let other = Scenario::load(example).unwrap();
    let probe = StepProbe::new(&other, &vec![0.0; other.params.len()]).unwrap();
    let trace = Trace::new(probe, [5.0, 2.0], Vec::new()).unwrap();
    let path = tmp("other.mcap");
    let e = log.write(&path, &EPISODE, None, &trace, &[]).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("other.mcap") && text.contains("0 surrounding vehicles, the scenario 3"),
        "{text}"
    );
    let (_, empty) = run_log_and_trace(&sc, 0);
    let e = log.write(&path, &EPISODE, None, &empty, &[]).unwrap_err();
    assert!(e.to_string().contains("the trace has no steps"), "{e}");
}

/// With a run-level file, an episode's log leaves out what the run shares
/// (road, expected paths, contours), and the run-level file holds it once,
/// with a contour per vehicle obstacle at every step time.
#[test]
fn a_run_level_file_holds_what_the_episodes_share() {
    let sc = Scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/highway_lane_change.toml"
    ))
    .unwrap();
    let (log, trace) = run_log_and_trace(&sc, 61);
    let mut log = log.with_run_file(true);
    let episode = tmp("episode_run_file.mcap");
    log.write(&episode, &EPISODE, None, &trace, &[]).unwrap();
    let topics: BTreeMap<String, usize> =
        read_all(&episode)
            .into_iter()
            .fold(BTreeMap::new(), |mut m, r| {
                *m.entry(r.0).or_default() += 1;
                m
            });
    assert!(topics.keys().all(|t| !t.starts_with("/world/contours")
        && !t.starts_with("/world/expected_paths")
        && t != "/world/road"
        && t != "/scene/road"));
    assert_eq!(topics["/world/ego"], 61);
    let run = tmp("run_log.mcap");
    log.write_run(&run, 5, trace.times()).unwrap();
    let rows = read_all(&run);
    let count = |topic: &str| rows.iter().filter(|r| r.0 == topic).count();
    for name in ["leader", "follower", "ahead"] {
        assert_eq!(count(&format!("/world/contours/{name}")), 61, "{name}");
        assert_eq!(count(&format!("/world/expected_paths/{name}")), 1, "{name}");
    }
    assert_eq!((count("/world/road"), count("/scene/road")), (1, 1));
    assert_eq!(count("/world/ego"), 0);
    let meta = rows.iter().find(|r| r.0 == "/episode/meta").unwrap();
    assert!(String::from_utf8_lossy(&meta.3).contains("run"));
    assert!(log.write_run(&run, 5, &[]).is_err());
}
