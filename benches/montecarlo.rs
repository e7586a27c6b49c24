//! Trajectory samples per second of the Monte Carlo validator on the seed's
//! §6.1 lane change (two moving uncertain obstacles, 8-piece trajectories).
//!
//! Run with `cargo bench --bench montecarlo`.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use deltalane::montecarlo::{validate_trajectory, CompiledTrajectory, ValidationSettings};
use deltalane::scenario::Scenario;
use deltalane::trajectory::Trajectory;
use deltalane::uncertainty::CounterSampler;

const LANE_CHANGE: &str = r#"
name = "lane change (seed 6.1)"
[horizon]
t0 = 0.0
tf = 1.0
[ego]
start = [0.0, 0.0]
goal = [2.0, 1.0]
[planner]
delta = 0.05
segments = 8
[parameters]
eta1 = { dist = "uniform", low = -0.1, high = 0.1 }
eta2 = { dist = "normal", mean = 0.0, std = 0.1 }
[[obstacle]]
name = "lead"
expr = "eta1^2 + eta2^2 - (x1 - (t + 0.4 + eta1))^2 - x2^2"
[[obstacle]]
name = "adjacent"
expr = "eta1^2 + eta2^2 - (x1 - (2*t + 0.6 + eta1))^2 - (x2 - 1)^2"
"#;

fn scenario() -> Scenario {
    Scenario::from_toml_str(LANE_CHANGE, Path::new("lane_change.toml")).expect("valid scenario")
}

/// An early lane change behind the adjacent obstacle: low risk.
fn early_change() -> Trajectory {
    let x2 = [0.0, 0.3, 0.6, 0.85, 1.0, 1.0, 1.0, 1.0, 1.0];
    Trajectory::uniform(
        0.0,
        1.0,
        (0..=8).map(|i| [0.25 * i as f64, x2[i]]).collect(),
    )
}

/// The straight line from start to goal: meets the lead obstacle often.
fn straight() -> Trajectory {
    Trajectory::uniform(
        0.0,
        1.0,
        (0..=8)
            .map(|i| [0.25 * i as f64, 0.125 * i as f64])
            .collect(),
    )
}

fn bench_validate(c: &mut Criterion) {
    let s = scenario();
    let samples = 1u64 << 21;
    let mut group = c.benchmark_group("validate_trajectory");
    group.sample_size(10);
    group.throughput(Throughput::Elements(samples));
    for (name, traj) in [("early_change", early_change()), ("straight", straight())] {
        let st = ValidationSettings {
            samples,
            seed: 1,
            ..ValidationSettings::default()
        };
        let r = validate_trajectory(&s, &traj, &st).expect("valid inputs");
        eprintln!(
            "{name}: trajectory risk {:.5} [{:.5}, {:.5}] over {} samples",
            r.trajectory_risk.p, r.trajectory_risk.lo, r.trajectory_risk.hi, r.samples
        );
        group.bench_function(name, |b| {
            b.iter(|| validate_trajectory(black_box(&s), black_box(&traj), &st))
        });
    }
    // The same run checked against a stopping rule after every batch of
    // 4096 (a half-width that is never reached): the cost of batching.
    let st = ValidationSettings {
        samples,
        seed: 1,
        half_width: Some(1e-9),
        ..ValidationSettings::default()
    };
    let traj = early_change();
    group.bench_function("early_change_checked_per_batch", |b| {
        b.iter(|| validate_trajectory(black_box(&s), black_box(&traj), &st))
    });
    // One rayon thread: the per-core rate, which other load on the machine
    // disturbs less than the two-thread numbers.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let st = ValidationSettings {
        samples,
        seed: 1,
        ..ValidationSettings::default()
    };
    group.bench_function("early_change_one_thread", |b| {
        b.iter(|| pool.install(|| validate_trajectory(black_box(&s), black_box(&traj), &st)))
    });
    group.finish();
}

fn bench_first_collisions(c: &mut Criterion) {
    let s = scenario();
    let traj = straight();
    let compiled = CompiledTrajectory::new(&s, &traj).expect("valid inputs");
    let dists = s.dists();
    let sampler = CounterSampler::new(3);
    let per_iter = 4096u64;
    let mut group = c.benchmark_group("first_collisions_one_thread");
    group.throughput(Throughput::Elements(per_iter));
    group.bench_function("straight", |b| {
        let mut ws = compiled.workspace();
        let mut eta = vec![0.0; dists.len()];
        let mut out = vec![None; compiled.obstacles()];
        b.iter(|| {
            let mut hits = 0u64;
            for k in 0..per_iter {
                sampler.sample_into(k, &dists, &mut eta);
                compiled
                    .first_collisions_with(&eta, &mut ws, &mut out)
                    .expect("sized buffers");
                hits += out.iter().filter(|c| c.is_some()).count() as u64;
            }
            black_box(hits)
        })
    });
    group.finish();
}

/// Reference: drawing η alone (`CounterSampler::sample_into`), the floor
/// under every sample.
fn bench_sampler(c: &mut Criterion) {
    let s = scenario();
    let dists = s.dists();
    let sampler = CounterSampler::new(3);
    let per_iter = 4096u64;
    let mut group = c.benchmark_group("sampler_only");
    group.throughput(Throughput::Elements(per_iter));
    group.bench_function("two_params", |b| {
        let mut eta = vec![0.0; dists.len()];
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..per_iter {
                sampler.sample_into(k, &dists, &mut eta);
                acc += eta[0] + eta[1];
            }
            black_box(acc)
        })
    });
    group.finish();
}

criterion_group!(
    benches,
    bench_validate,
    bench_first_collisions,
    bench_sampler
);
criterion_main!(benches);
