use serde::{Deserialize, Serialize};

use crate::uncertainty::Distribution;

/// A vehicle quantity: a fixed number or an uncertain one with a distribution.
///
/// In TOML: `length = 5.0` or `length = { dist = "normal", mean = 5.0, std = 0.2 }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "toml::Value", into = "toml::Value")]
pub enum Quantity {
    Fixed(f64),
    Uncertain(Distribution),
}

impl Quantity {
    /// The mean value.
    pub fn mean(&self) -> f64 {
        match self {
            Quantity::Fixed(v) => *v,
            Quantity::Uncertain(d) => d.mean(),
        }
    }
}

impl TryFrom<toml::Value> for Quantity {
    type Error = String;
    fn try_from(v: toml::Value) -> Result<Self, String> {
        match v {
            toml::Value::Float(f) => Ok(Quantity::Fixed(f)),
            toml::Value::Integer(i) => Ok(Quantity::Fixed(i as f64)),
            toml::Value::Table(t) => {
                let d: Distribution = toml::Value::Table(t).try_into().map_err(|e: toml::de::Error| {
                    format!(
                        "not a valid distribution ({}); expected e.g. {{ dist = \"normal\", mean = 5.0, std = 0.2 }} \
                         with dist one of constant, uniform, normal, beta, gamma",
                        e.message().trim()
                    )
                })?;
                Ok(Quantity::Uncertain(d))
            }
            other => Err(format!(
                "expected a number or a distribution table like {{ dist = \"uniform\", low = -2.0, high = 2.0 }}, found {}",
                other.type_str()
            )),
        }
    }
}

impl From<Quantity> for toml::Value {
    fn from(q: Quantity) -> toml::Value {
        match q {
            Quantity::Fixed(v) => toml::Value::Float(v),
            Quantity::Uncertain(d) => {
                toml::Value::try_from(d).unwrap_or(toml::Value::Float(d.mean()))
            }
        }
    }
}
