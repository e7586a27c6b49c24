//! Planning time of the `sos` planner on the seed's examples, the §6.1 lane
//! change with s = 8 and the highway scenario, and the loading time of every
//! shipped scenario with and without its risk contours (criterion medians go
//! to BENCHMARKS.md).

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use deltalane::contour::boundary_points;
use deltalane::planner::{plan, PlanOptions, PlannerKind};
use deltalane::scenario::Scenario;

fn load(name: &str, segments: Option<usize>) -> Scenario {
    let sc = Scenario::load(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("scenarios")
            .join(name),
    )
    .unwrap();
    match segments {
        Some(s) => sc.with_segments(s).unwrap(),
        None => sc,
    }
}

fn planning(c: &mut Criterion) {
    let mut g = c.benchmark_group("plan_sos");
    g.sample_size(10);
    for (label, file, segments) in [
        ("example_c", "example_c.toml", None),
        ("example_d", "example_d.toml", None),
        ("lane_change_s8", "lane_change.toml", Some(8)),
        ("highway_lane_change", "highway_lane_change.toml", None),
        ("quartic_s2", "quartic_obstacle.toml", Some(2)),
        ("quartic_s4", "quartic_obstacle.toml", Some(4)),
        ("quartic_s8", "quartic_obstacle.toml", Some(8)),
        ("sextic_s2", "sextic_obstacle.toml", Some(2)),
        ("sextic_s4", "sextic_obstacle.toml", Some(4)),
        ("sextic_s8", "sextic_obstacle.toml", Some(8)),
    ] {
        let sc = load(file, segments);
        g.bench_function(label, |b| {
            b.iter(|| plan(&sc, PlannerKind::Sos, &PlanOptions::default()))
        });
    }
    // The highway at the small Δ.
    for delta in [1e-3, 1e-4] {
        let sc = load("highway_lane_change.toml", None)
            .with_delta(delta)
            .unwrap();
        g.bench_function(format!("highway_lane_change_delta_{delta:e}"), |b| {
            b.iter(|| plan(&sc, PlannerKind::Sos, &PlanOptions::default()))
        });
    }
    // Infeasible highways: a vehicle in the target lane, 120 m long (the SCP
    // finds no way past it) or 400 m (it covers the goal window at tf).
    for length in [120.0, 400.0] {
        let text = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/highway_lane_change.toml"),
        )
        .unwrap()
            + &format!(
                "\n[[vehicle]]\nname = \"wall\"\nlane = 1\nx1 = 40.0\nspeed = 25.0\n\
                 offset = {{ dist = \"uniform\", low = -1.0, high = 1.0 }}\nlength = {length}\nwidth = 2.0\n"
            );
        let sc = Scenario::from_toml_str(&text, Path::new("wall.toml")).unwrap();
        g.bench_function(format!("highway_blocked_by_{length}_m_infeasible"), |b| {
            b.iter(|| plan(&sc, PlannerKind::Sos, &PlanOptions::default()))
        });
    }
    g.finish();
}

/// The 24-ray contour of each highway vehicle at t = 2 s and Δ = 0.05, as
/// logged by the episode harness (`Scenario.contour_points`).
fn contour_points(c: &mut Criterion) {
    let sc = load("highway_lane_change.toml", None);
    let mut g = c.benchmark_group("contour_points");
    for (ob, rc) in sc.obstacles.iter().zip(sc.contours()) {
        g.bench_function(format!("highway_{}_24", ob.name), |b| {
            b.iter(|| {
                let centre = ob.vehicle().unwrap().expected_centre(2.0);
                black_box(boundary_points(
                    &rc.factors,
                    black_box(centre),
                    black_box(2.0),
                    24,
                ))
            })
        });
    }
    g.finish();
}

/// Every shipped scenario: read and compiled, then also with the moments
/// and Δ-contours of its obstacles built (what a plan or a query needs).
fn loading(c: &mut Criterion) {
    let mut g = c.benchmark_group("load");
    g.sample_size(20);
    let mut files: Vec<_> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|f| f.ends_with(".toml"))
            .collect();
    files.sort();
    for file in files {
        let label = file.trim_end_matches(".toml");
        g.bench_function(label, |b| b.iter(|| black_box(load(&file, None))));
        g.bench_function(format!("{label}_contours"), |b| {
            b.iter(|| {
                let sc = load(&file, None);
                black_box(sc.contours());
                black_box(sc)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, planning, contour_points, loading);
criterion_main!(benches);
