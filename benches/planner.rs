//! Planning time of the `sos` planner on the seed's examples, the §6.1 lane
//! change with s = 8 and the highway scenario (criterion medians go to
//! BENCHMARKS.md).

use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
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
    ] {
        let sc = load(file, segments);
        g.bench_function(label, |b| {
            b.iter(|| plan(&sc, PlannerKind::Sos, &PlanOptions::default()))
        });
    }
    g.finish();
}

criterion_group!(benches, planning);
criterion_main!(benches);
