//! Severity of an event on `/events`.

use std::str::FromStr;

/// Severity of an event on `/events` (`foxglove.Log` levels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Debug,
    Info,
    Warning,
    Error,
    Fatal,
}

impl FromStr for Level {
    type Err = String;
    /// `debug`, `info`, `warning` (or `warn`), `error`, `fatal`, any case.
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "debug" => Ok(Level::Debug),
            "info" => Ok(Level::Info),
            "warning" | "warn" => Ok(Level::Warning),
            "error" => Ok(Level::Error),
            "fatal" => Ok(Level::Fatal),
            _ => Err(format!(
                "level {s:?} is not one of debug, info, warning, error, fatal"
            )),
        }
    }
}

impl Level {
    pub(super) fn foxglove(self) -> foxglove::messages::log::Level {
        use foxglove::messages::log::Level as L;
        match self {
            Level::Debug => L::Debug,
            Level::Info => L::Info,
            Level::Warning => L::Warning,
            Level::Error => L::Error,
            Level::Fatal => L::Fatal,
        }
    }
}
