//! A replan on the highway scenario at t = 1 s (the ego on its first plan,
//! the vehicles observed near their expected places): building the
//! replanned scenario, its moments and contours, then planning cold or
//! warm-started from the first plan (criterion medians go to BENCHMARKS.md).

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use deltalane::planner::{plan, PlanOptions, PlanStatus, PlannerKind};
use deltalane::scenario::{Observation, ReplanState, Scenario};

fn observation(name: &str, x1: f64, x2: f64, speed: f64) -> Observation {
    Observation {
        name: name.into(),
        position: [x1, x2],
        speed,
    }
}

fn replanning(c: &mut Criterion) {
    let sc = Scenario::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/highway_lane_change.toml"),
    )
    .unwrap();
    let first = plan(&sc, PlannerKind::Sos, &PlanOptions::default());
    assert_eq!(first.status, PlanStatus::Certified);
    let traj = first.trajectory();
    let t = 1.0;
    let state = ReplanState {
        t,
        ego_position: traj.position(t),
        ego_velocity: traj.velocity_at(t),
        observations: vec![
            observation("leader", 53.2, 0.0, 17.6),
            observation("follower", 4.4, 4.0, 26.3),
            observation("ahead", 73.7, 4.0, 24.2),
        ],
    };
    let cold = PlanOptions::default();
    let warm = PlanOptions {
        warm_start: Some(traj),
        ..PlanOptions::default()
    };
    for (label, opts) in [("cold", &cold), ("warm", &warm)] {
        let r = sc.replanned(&state).unwrap();
        let p = plan(&r, PlannerKind::Sos, opts);
        assert_eq!(p.status, PlanStatus::Certified, "{label}: {}", p.message);
        eprintln!("replan {label}: {} SCP iterations", p.iterations);
    }

    let mut g = c.benchmark_group("replan");
    g.sample_size(20);
    g.bench_function("scenario_moments_contours", |b| {
        b.iter(|| {
            let r = sc.replanned(&state).unwrap();
            black_box(r.contours().len())
        })
    });
    for (label, opts) in [("cold", &cold), ("warm", &warm)] {
        // The whole replan: a new scenario (its moments and contours), then the plan.
        g.bench_function(format!("{label}_full"), |b| {
            b.iter(|| {
                let r = sc.replanned(&state).unwrap();
                black_box(plan(&r, PlannerKind::Sos, opts))
            })
        });
        // The plan alone, the scenario's moments and contours already built.
        let r = sc.replanned(&state).unwrap();
        r.contours();
        g.bench_function(format!("{label}_plan_only"), |b| {
            b.iter(|| black_box(plan(&r, PlannerKind::Sos, opts)))
        });
    }
    g.finish();
}

criterion_group!(benches, replanning);
criterion_main!(benches);
