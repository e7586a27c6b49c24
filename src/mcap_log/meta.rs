use std::collections::BTreeMap;

/// What an episode is: written as the MCAP metadata record `episode` and as
/// the one message of the JSON channel `/episode/meta`.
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
}

impl EpisodeMeta {
    /// The JSON message of `/episode/meta`: every field, with
    /// `certificate_summary` embedded as JSON (or as a string when it is
    /// not valid JSON) and `eta` as an object.
    pub(crate) fn to_json(&self) -> Vec<u8> {
        let certificate = self.certificate_json();
        let eta: serde_json::Map<String, serde_json::Value> = self
            .eta
            .iter()
            .map(|(k, v)| (k.clone(), json_number(*v)))
            .collect();
        let doc = serde_json::json!({
            "scenario_name": self.scenario_name,
            "scenario_hash": self.scenario_hash,
            "seed": self.seed,
            "sample": self.sample,
            "planner": self.planner,
            "delta": json_number(self.delta),
            "plan_status": self.plan_status,
            "certificate_summary": certificate,
            "eta": eta,
        });
        serde_json::to_vec(&doc).expect("a JSON value always serialises")
    }

    /// The string map of the MCAP metadata record (numbers as decimal
    /// strings, `eta` and the certificate summary as JSON).
    pub(crate) fn to_metadata(&self) -> BTreeMap<String, String> {
        let eta: serde_json::Map<String, serde_json::Value> = self
            .eta
            .iter()
            .map(|(k, v)| (k.clone(), json_number(*v)))
            .collect();
        BTreeMap::from([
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
            ("eta".into(), serde_json::Value::Object(eta).to_string()),
        ])
    }

    fn certificate_json(&self) -> serde_json::Value {
        let s = self.certificate_summary_json.trim();
        if s.is_empty() {
            return serde_json::Value::Null;
        }
        serde_json::from_str(s).unwrap_or_else(|_| serde_json::Value::String(s.to_string()))
    }
}

/// A JSON number, or `null` for NaN and infinities (which JSON lacks).
fn json_number(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v)
        .map(serde_json::Value::Number)
        .unwrap_or(serde_json::Value::Null)
}

/// JSON schema of the `/episode/meta` message, for tools that show it.
pub(crate) const META_JSON_SCHEMA: &str = r#"{"title":"deltalane.EpisodeMeta","type":"object","properties":{"scenario_name":{"type":"string"},"scenario_hash":{"type":"string"},"seed":{"type":"integer"},"sample":{"type":"integer"},"planner":{"type":"string"},"delta":{"type":["number","null"]},"plan_status":{"type":"string"},"certificate_summary":{},"eta":{"type":"object","additionalProperties":{"type":["number","null"]}}}}"#;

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
