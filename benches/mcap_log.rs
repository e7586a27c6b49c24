//! Writing one episode's MCAP log: the highway harness's typical episode
//! (61 steps at 15 Hz, the ego and 3 vehicles, risk bounds, clearances and a
//! 24-point Δ-contour per vehicle and step), to a file in the system's
//! temporary folder: through the writer's per-piece calls with made-up
//! values, and as a campaign worker writes it (`RunLog::write` of the
//! highway scenario and a recorded trace: the risk bounds computed per
//! step, the paths and contours kept from the worker's first episode).
//!
//! Run with `cargo bench --bench mcap_log`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use deltalane::mcap_log::{
    EpisodeInfo, EpisodeMeta, EpisodeWriter, Event, Footprint, Level, RoadGeometry,
};
use deltalane::scenario::Scenario;

const STEPS: usize = 61;
const NAMES: [&str; 3] = ["leader", "follower", "ahead"];

fn meta() -> EpisodeMeta {
    EpisodeMeta {
        scenario_name: "highway lane change".into(),
        scenario_hash: "0123456789abcdef".into(),
        seed: 5,
        sample: 17,
        planner: "sos".into(),
        delta: 0.05,
        plan_status: "Certified".into(),
        certificate_summary_json: "{}".into(),
        eta: NAMES.iter().map(|n| (format!("{n}_offset"), 0.1)).collect(),
        obstacle_delta: Vec::new(),
        time_origin_ns: 1_781_000_000_000_000_000,
    }
}

fn rect(x: f64, y: f64) -> Footprint {
    Footprint {
        x,
        y,
        heading: 0.05,
        length: 5.0,
        width: 2.0,
    }
}

fn write_episode(path: &std::path::Path) -> u64 {
    let mut w = EpisodeWriter::create(path, &meta()).expect("create");
    w.log_road(&RoadGeometry {
        lanes: 2,
        lane_width: 4.0,
        x_min: -100.0,
        x_max: 300.0,
    })
    .expect("road");
    let times: Vec<f64> = (0..=8).map(|i| 0.5 * i as f64).collect();
    let knots: Vec<[f64; 2]> = times.iter().map(|&t| [22.0 * t, t]).collect();
    w.log_plan(0.0, &knots, &times).expect("plan");
    w.log_event(0.0, Level::Info, "sos plan Certified")
        .expect("event");
    for k in 0..STEPS {
        let t = k as f64 / 15.0;
        let vehicles: Vec<(&str, Footprint)> = NAMES
            .iter()
            .enumerate()
            .map(|(i, &n)| (n, rect(20.0 * i as f64 + 24.0 * t, 4.0 * (i % 2) as f64)))
            .collect();
        w.log_step(
            t,
            rect(22.0 * t, t),
            &vehicles,
            &[0.01, 0.02, 0.03],
            &[3.0, 4.0, 5.0],
        )
        .expect("step");
        for (i, n) in NAMES.iter().enumerate() {
            let contour: Vec<[f64; 2]> = (0..24)
                .map(|r| {
                    let a = std::f64::consts::TAU * r as f64 / 24.0;
                    [20.0 * i as f64 + 24.0 * t + 6.0 * a.cos(), 2.5 * a.sin()]
                })
                .collect();
            w.log_contour(t, n, &contour).expect("contour");
        }
    }
    w.finish().expect("finish");
    std::fs::metadata(path).map(|m| m.len()).unwrap_or(0)
}

#[path = "../tests/episode_support/mod.rs"]
mod episode_support;

fn bench(c: &mut Criterion) {
    let path = std::env::temp_dir().join(format!("deltalane-bench-{}.mcap", std::process::id()));
    let bytes = write_episode(&path);
    println!("one episode: {bytes} bytes");
    let mut g = c.benchmark_group("mcap_log");
    g.throughput(Throughput::Elements(STEPS as u64));
    g.bench_function("highway episode, 61 steps, 3 vehicles, contours", |b| {
        b.iter(|| black_box(write_episode(&path)))
    });
    let highway = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/highway_lane_change.toml"
    );
    let sc = Scenario::load(highway).expect("the shipped scenario loads");
    let (mut log, trace) = episode_support::run_log_and_trace(&sc, STEPS);
    let info = EpisodeInfo {
        seed: 5,
        sample: 17,
        planner: "mean",
        plan_status: "NotCertified",
        eta: Vec::new(),
    };
    let events = [Event {
        t: 0.0,
        level: Level::Info,
        text: "mean plan NotCertified".into(),
    }];
    g.bench_function("RunLog::write, highway scenario, 61 steps", |b| {
        b.iter(|| black_box(log.write(&path, &info, None, &trace, &events)).expect("write"))
    });
    g.finish();
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, bench);
criterion_main!(benches);
