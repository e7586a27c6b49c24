use serde::{Deserialize, Deserializer, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

use super::certificate::{Certificate, Verification};
use crate::trajectory::Trajectory;

/// The outcome of planning. Not an error: every planner returns one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum PlanStatus {
    /// A trajectory whose certificate passed both independent checks.
    Certified,
    /// No trajectory satisfying the constraints was found (`blocking` says where, if known).
    Infeasible,
    /// A trajectory was found but its certificate does not pass.
    NotCertified,
    /// The iteration limit was reached before convergence.
    MaxIterations,
    /// The conic solver failed.
    SolverError,
    /// The wall-clock budget (`PlanOptions::time_limit`) ran out.
    TimeLimit,
}

impl PlanStatus {
    pub const ALL: [PlanStatus; 6] = [
        PlanStatus::Certified,
        PlanStatus::Infeasible,
        PlanStatus::NotCertified,
        PlanStatus::MaxIterations,
        PlanStatus::SolverError,
        PlanStatus::TimeLimit,
    ];

    pub fn as_str(&self) -> &'static str {
        match self {
            PlanStatus::Certified => "Certified",
            PlanStatus::Infeasible => "Infeasible",
            PlanStatus::NotCertified => "NotCertified",
            PlanStatus::MaxIterations => "MaxIterations",
            PlanStatus::SolverError => "SolverError",
            PlanStatus::TimeLimit => "TimeLimit",
        }
    }
}

/// Risk figures of one obstacle along the plan.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ObstacleReport {
    pub name: String,
    pub delta: f64,
    /// Largest bound on the collision probability along the trajectory
    /// (on each piece the smallest of the obstacle's polynomials' bounds,
    /// each found exactly: Cantelli's `Var/(Var + E²)`, or the moment bound
    /// from the piece's smallest `−E[P]`).
    #[serde(deserialize_with = "nullable_f64")]
    pub max_risk_bound: f64,
    pub max_risk_time: f64,
    /// The bound each of the obstacle's polynomials uses and its moment
    /// order, e.g. `cantelli(2)` or `moments(16)`.
    #[serde(default)]
    pub bounds: Vec<String>,
}

/// Where an infeasible problem is blocked.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Blocking {
    pub obstacle: String,
    pub piece: Option<usize>,
}

/// A planned trajectory with its status, figures and certificate.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plan {
    pub planner: String,
    pub status: PlanStatus,
    pub message: String,
    pub times: Vec<f64>,
    pub waypoints: Vec<[f64; 2]>,
    pub length: f64,
    pub iterations: usize,
    pub solve_time_s: f64,
    pub delta: f64,
    pub allocation: crate::scenario::Allocation,
    /// Whether the planner's own acceptance test passed (for `grid`: the
    /// constraints at its sample times; for `mean`: outside the mean obstacles).
    pub accepted_by_planner: bool,
    pub obstacles: Vec<ObstacleReport>,
    pub blocking: Option<Blocking>,
    pub verification: Option<Verification>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub certificate: Option<Certificate>,
    /// `Scenario::hash` (FNV-1a of the scenario file's text) of the scenario
    /// the plan was made for; absent in plans written before it was recorded.
    #[serde(default)]
    pub scenario_hash: Option<u64>,
}

/// A plan file that cannot be read as a plan.
#[derive(Debug, thiserror::Error)]
#[error("{source_name}: not a plan ({reason})")]
pub struct PlanFileError {
    pub source_name: String,
    pub reason: String,
}

/// `f64` fields that JSON writes as `null` when they are not finite
/// (serde_json's rule) read back as NaN.
pub(crate) fn nullable_f64<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// As [`nullable_f64`], for lists.
pub(crate) fn nullable_f64s<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    Ok(Vec::<Option<f64>>::deserialize(d)?
        .into_iter()
        .map(|x| x.unwrap_or(f64::NAN))
        .collect())
}

impl Plan {
    pub fn trajectory(&self) -> Trajectory {
        Trajectory {
            times: self.times.clone(),
            waypoints: self.waypoints.clone(),
        }
    }

    pub fn is_certified(&self) -> bool {
        self.status == PlanStatus::Certified
    }

    /// Reads a plan written by [`Plan::to_json`] (with or without its
    /// certificate); `source_name` names the input in the error.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self, PlanFileError> {
        serde_json::from_str(text).map_err(|e| PlanFileError {
            source_name: source_name.to_string(),
            reason: e.to_string(),
        })
    }

    /// JSON (without the Gram matrices unless `with_certificate`).
    pub fn to_json(&self, with_certificate: bool) -> String {
        if with_certificate {
            serde_json::to_string_pretty(self).unwrap_or_default()
        } else {
            let mut p = self.clone();
            p.certificate = None;
            serde_json::to_string_pretty(&p).unwrap_or_default()
        }
    }
}

/// A plan's bytes as they cross a process boundary (pickle): [`Plan::to_bytes`].
#[derive(Debug, thiserror::Error)]
#[error("not a pickled plan ({0})")]
pub struct PlanBytesError(String);

impl Plan {
    /// The whole plan, certificate included, as CBOR: every `f64` bit for
    /// bit, infinities and NaN too (JSON writes those as `null`, which
    /// reads back as NaN: an infinite margin would not survive it).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        // Writing into a Vec cannot fail, and every field is serialisable.
        ciborium::into_writer(self, &mut out).expect("a plan serialises to CBOR");
        out
    }

    /// Reads [`Plan::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, PlanBytesError> {
        ciborium::from_reader(bytes).map_err(|e| PlanBytesError(e.to_string()))
    }
}

/// Equal when every field is, certificate included; floats compare bit for
/// bit, except that every NaN equals every NaN (JSON reads them back as one
/// NaN). An infinity is not a NaN: a plan file, which writes both as
/// `null`, reads back unequal to a plan with an infinite field.
impl PartialEq for Plan {
    fn eq(&self, other: &Self) -> bool {
        self.same(other)
    }
}

/// Exact equality for the values in a [`Plan`] (see its `PartialEq`).
trait Same {
    fn same(&self, other: &Self) -> bool;
}

impl Same for f64 {
    fn same(&self, other: &Self) -> bool {
        self.to_bits() == other.to_bits() || (self.is_nan() && other.is_nan())
    }
}

/// Types whose `==` is already exact.
macro_rules! same_by_eq {
    ($($t:ty),*) => {$(
        impl Same for $t {
            fn same(&self, other: &Self) -> bool {
                self == other
            }
        }
    )*};
}
same_by_eq!(
    bool,
    usize,
    u64,
    String,
    PlanStatus,
    crate::scenario::Allocation,
    super::ConstraintKind,
    super::sos::Weight,
    super::sos::Basis,
    crate::trajectory::Span
);

impl<T: Same> Same for Option<T> {
    fn same(&self, other: &Self) -> bool {
        match (self, other) {
            (Some(a), Some(b)) => a.same(b),
            (None, None) => true,
            _ => false,
        }
    }
}

impl<T: Same> Same for [T] {
    fn same(&self, other: &Self) -> bool {
        self.len() == other.len() && self.iter().zip(other).all(|(a, b)| a.same(b))
    }
}

impl<T: Same> Same for Vec<T> {
    fn same(&self, other: &Self) -> bool {
        self.as_slice().same(other.as_slice())
    }
}

impl<T: Same, const N: usize> Same for [T; N] {
    fn same(&self, other: &Self) -> bool {
        self.as_slice().same(other.as_slice())
    }
}

impl<A: Same, B: Same> Same for (A, B) {
    fn same(&self, other: &Self) -> bool {
        self.0.same(&other.0) && self.1.same(&other.1)
    }
}

/// `Same` for a struct, field by field; the pattern names every field, so a
/// field added to the struct and not here does not compile.
macro_rules! same_fields {
    ($t:path { $($f:ident),* $(,)? }) => {
        impl Same for $t {
            fn same(&self, other: &Self) -> bool {
                let $t { $($f),* } = self;
                true $(&& $f.same(&other.$f))*
            }
        }
    };
}

same_fields!(Plan {
    planner,
    status,
    message,
    times,
    waypoints,
    length,
    iterations,
    solve_time_s,
    delta,
    allocation,
    accepted_by_planner,
    obstacles,
    blocking,
    verification,
    certificate,
    scenario_hash,
});
same_fields!(ObstacleReport {
    name,
    delta,
    max_risk_bound,
    max_risk_time,
    bounds,
});
same_fields!(Blocking { obstacle, piece });
same_fields!(Verification {
    entries,
    sos_passed,
    exact_passed,
    min_margin,
    min_exact,
});
same_fields!(Certificate { entries });
same_fields!(super::certificate::CertEntry {
    piece,
    obstacle,
    factor,
    cell,
    span,
    constraint,
    offset,
    scale,
    gamma,
    basis,
    blocks,
    grams,
    residual_l1,
    min_eigenvalues,
    margin,
    exact_min,
    exact_argmin,
    sos_ok,
    exact_ok,
});

/// Plans made by [`super::plan`] in this process (all threads).
static PLANS_MADE: AtomicUsize = AtomicUsize::new(0);

/// How many plans [`super::plan`] has made in this process: lets a campaign
/// show that its worker processes plan nothing.
pub fn plans_made() -> usize {
    PLANS_MADE.load(Ordering::Relaxed)
}

pub(super) fn count_plan() {
    PLANS_MADE.fetch_add(1, Ordering::Relaxed);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plan with `n` waypoints whose floats are spread over many
    /// magnitudes and mantissas (a fixed LCG, so the test is reproducible).
    fn plan_with(n: usize) -> Plan {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let mantissa = (state >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = ((state >> 3) % 40) as i32 - 20;
            (mantissa - 0.5) * 2f64.powi(exponent)
        };
        Plan {
            planner: "sos".into(),
            status: PlanStatus::Certified,
            message: String::new(),
            times: (0..n).map(|_| next()).collect(),
            waypoints: (0..n).map(|_| [next(), next()]).collect(),
            length: next(),
            iterations: 3,
            solve_time_s: next(),
            delta: next(),
            allocation: crate::scenario::Allocation::Total,
            accepted_by_planner: true,
            obstacles: vec![ObstacleReport {
                name: "o".into(),
                delta: next(),
                max_risk_bound: next(),
                max_risk_time: next(),
                bounds: vec!["moments(8)".into()],
            }],
            blocking: None,
            verification: Some(Verification {
                entries: 0,
                sos_passed: 0,
                exact_passed: 0,
                min_margin: next(),
                min_exact: next(),
            }),
            certificate: None,
            scenario_hash: Some(7),
        }
    }

    #[test]
    fn json_reads_back_every_finite_float_exactly() {
        // serde_json's `float_roundtrip` guarantees it (its default parser
        // may be one ulp off in rare cases).
        let p = plan_with(20_000);
        let back = Plan::from_json(&p.to_json(true), "<test>").unwrap();
        assert!(back == p);
    }

    #[test]
    fn bytes_keep_infinities_and_nan_which_json_does_not() {
        let mut p = plan_with(3);
        // A verification with no entries has infinite minima.
        p.verification.as_mut().unwrap().min_margin = f64::INFINITY;
        p.obstacles[0].max_risk_bound = f64::NAN;
        assert!(Plan::from_bytes(&p.to_bytes()).unwrap() == p);
        assert!(Plan::from_json(&p.to_json(true), "<test>").unwrap() != p);
    }

    #[test]
    fn plans_differing_in_one_bit_are_unequal() {
        let p = plan_with(3);
        let mut q = p.clone();
        q.waypoints[1][0] = f64::from_bits(q.waypoints[1][0].to_bits() ^ 1);
        assert!(p != q);
        let mut r = p.clone();
        r.scenario_hash = None;
        assert!(p != r);
    }
}
