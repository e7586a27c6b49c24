use std::path::PathBuf;

/// Why an episode log could not be written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum McapLogError {
    /// Creating or writing the file failed.
    #[error("{}: {what}: {source}", path.display())]
    Io {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: std::io::Error,
    },
    /// The MCAP writer refused a record.
    #[error("{}: {what}: {source}", path.display())]
    Mcap {
        path: PathBuf,
        what: &'static str,
        #[source]
        source: mcap::McapError,
    },
    /// An argument that cannot be logged (a NaN time, mismatched lengths …).
    #[error("{}: {what}: {problem}", path.display())]
    Invalid {
        path: PathBuf,
        what: &'static str,
        problem: String,
    },
    /// The file was already finished.
    #[error("{}: {what}: the episode log is already finished", path.display())]
    Finished { path: PathBuf, what: &'static str },
}
