//! A campaign worker's run log and a recorded episode trace, shared by
//! `tests/mcap_log.rs` and `benches/mcap_log.rs`.

use deltalane::mcap_log::RunLog;
use deltalane::scenario::Scenario;
use deltalane::sim::{BodyState, StepProbe, Trace};

/// A run log of `sc` (a highway scenario with three vehicles) at its Δ, the
/// road drawn over x ∈ [−100, 300] m, and a trace of `steps` steps at 15 Hz
/// of the mean sample: the ego changing lanes at 25 m/s past the leader
/// (lane 0, 18 m/s), the follower and the vehicle ahead (lane 1, 26 and
/// 24 m/s), placed as in `highway_lane_change.toml`.
pub fn run_log_and_trace(sc: &Scenario, steps: usize) -> (RunLog, Trace) {
    let dists = sc.dists();
    let log = RunLog::new(sc, sc.planner.delta, (-100.0, 300.0)).unwrap();
    let eta: Vec<f64> = dists.iter().map(|d| d.mean()).collect();
    let probe = StepProbe::new(sc, &eta).unwrap();
    let mut trace = Trace::new(probe, [5.0, 2.0], vec![[5.0, 2.0]; 3]).unwrap();
    let body = |x: f64, y: f64, speed: f64| BodyState {
        x,
        y,
        heading: 0.0,
        speed,
        crashed: false,
    };
    for k in 0..steps {
        let t = k as f64 / 15.0;
        let ego = body(25.0 * t, (t - 1.0).clamp(0.0, 4.0), 25.0);
        let vehicles = [
            body(35.0 + 18.0 * t, 0.0, 18.0),
            body(-22.0 + 26.0 * t, 4.0, 26.0),
            body(50.0 + 24.0 * t, 4.0, 24.0),
        ];
        trace.record(t, ego, [ego.x, ego.y], &vehicles).unwrap();
    }
    (log, trace)
}
