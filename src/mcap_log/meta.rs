use std::collections::BTreeMap;

use super::cdr;

/// What an episode is: written as the MCAP metadata record `episode` and as
/// the one message of `/episode/meta` (ROS 2 `deltalane_msgs/msg/EpisodeMeta`
/// in CDR, so that every MCAP tool decodes it with its standard decoders).
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeMeta {
    pub scenario_name: String,
    /// The scenario's content hash (`Scenario.hash`).
    pub scenario_hash: String,
    /// Seed of the run's counter-based sampler.
    pub seed: u64,
    /// Index of this episode's sample of the uncertain parameters.
    pub sample: u64,
    pub planner: String,
    /// The risk bound Δ the plan was made for.
    pub delta: f64,
    /// `PlanStatus` as a string (`"Certified"`, `"Infeasible"`, …).
    pub plan_status: String,
    /// A JSON document summarising the certificate (may be `"null"` or `""`).
    pub certificate_summary_json: String,
    /// The sampled parameters η, by name.
    pub eta: Vec<(String, f64)>,
    /// Each obstacle's own Δ_j (the one the planner enforced and the one
    /// its contour is drawn at), by name. Written (as `obstacle_delta`)
    /// only when some Δ_j differs from `delta`, so that the logs of runs
    /// whose obstacles all have the run's Δ stay as they were.
    pub obstacle_delta: Vec<(String, f64)>,
    /// Nanoseconds since the Unix epoch of simulation time 0 (a campaign
    /// uses its run's start): every log time and message stamp is this
    /// plus the simulation time, so that viewers show real dates.
    pub time_origin_ns: u64,
}

impl EpisodeMeta {
    /// The obstacles' Δ_j when some differ from the run's Δ, else `None`.
    pub fn obstacle_deltas(&self) -> Option<&[(String, f64)]> {
        let differ = self.obstacle_delta.iter().any(|(_, d)| *d != self.delta);
        differ.then_some(self.obstacle_delta.as_slice())
    }

    /// The obstacles' Δ_j as a JSON object, when some differ from Δ.
    fn obstacle_delta_json(&self) -> Option<serde_json::Value> {
        self.obstacle_deltas().map(number_map)
    }

    /// The CDR message of `/episode/meta` ([`cdr::META_SCHEMA_TEXT`]) into
    /// `out`; `certificate_summary` is JSON text (`null` when there is none).
    pub(crate) fn to_cdr(&self, out: &mut Vec<u8>) {
        let mut w = cdr::Cdr::start(out);
        w.string(&self.scenario_name);
        w.string(&self.scenario_hash);
        w.u64(self.seed);
        w.u64(self.sample);
        w.string(&self.planner);
        w.f64(self.delta);
        w.string(&self.plan_status);
        w.string(&self.certificate_json().to_string());
        w.strings(self.eta.iter().map(|(k, _)| k.as_str()));
        w.f64s(&self.eta.iter().map(|(_, v)| *v).collect::<Vec<_>>());
        let own = self.obstacle_deltas().unwrap_or_default();
        w.strings(own.iter().map(|(k, _)| k.as_str()));
        w.f64s(&own.iter().map(|(_, v)| *v).collect::<Vec<_>>());
        w.u64(self.time_origin_ns);
    }

    /// The string map of the MCAP metadata record (numbers as decimal
    /// strings, `eta` and the certificate summary as JSON).
    pub(crate) fn to_metadata(&self) -> BTreeMap<String, String> {
        let eta = number_map(&self.eta);
        let mut record = BTreeMap::from([
            ("scenario_name".into(), self.scenario_name.clone()),
            ("scenario_hash".into(), self.scenario_hash.clone()),
            ("seed".into(), self.seed.to_string()),
            ("sample".into(), self.sample.to_string()),
            ("planner".into(), self.planner.clone()),
            ("delta".into(), format!("{:?}", self.delta)),
            ("plan_status".into(), self.plan_status.clone()),
            (
                "certificate_summary".into(),
                self.certificate_json().to_string(),
            ),
            ("eta".into(), eta.to_string()),
            ("time_origin_ns".into(), self.time_origin_ns.to_string()),
        ]);
        if let Some(own) = self.obstacle_delta_json() {
            record.insert("obstacle_delta".into(), own.to_string());
        }
        record
    }

    fn certificate_json(&self) -> serde_json::Value {
        let s = self.certificate_summary_json.trim();
        if s.is_empty() {
            return serde_json::Value::Null;
        }
        serde_json::from_str(s).unwrap_or_else(|_| serde_json::Value::String(s.to_string()))
    }
}

/// `(name, value)` pairs as a JSON object of numbers.
fn number_map(pairs: &[(String, f64)]) -> serde_json::Value {
    serde_json::Value::Object(
        pairs
            .iter()
            .map(|(k, v)| (k.clone(), json_number(*v)))
            .collect(),
    )
}

/// A JSON number, or `null` for NaN and infinities (which JSON lacks).
fn json_number(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v)
        .map(serde_json::Value::Number)
        .unwrap_or(serde_json::Value::Null)
}

/// A straight road along `x`: `lanes` lanes centred at `y = lane_width·k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoadGeometry {
    pub lanes: u32,
    /// \[m\]
    pub lane_width: f64,
    /// Extent drawn along the road \[m\].
    pub x_min: f64,
    pub x_max: f64,
}

impl RoadGeometry {
    /// The `y` of each lane boundary, from the right edge to the left edge.
    pub fn boundaries(&self) -> Vec<f64> {
        (0..=self.lanes)
            .map(|k| self.lane_width * (k as f64 - 0.5))
            .collect()
    }
}
