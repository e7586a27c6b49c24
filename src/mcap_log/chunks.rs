//! When a chunk is closed: chunks of about 64 KiB, closed at the start of a
//! step, so that a file cut short keeps whole steps in complete chunks.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use super::McapLogError;

/// Target size of an uncompressed chunk. Small enough that a file cut short
/// keeps most of its messages in complete chunks, large enough for zstd.
/// Chunks are closed (and handed to the OS) at the start of a step once this
/// much has been written, so a recovered file holds whole steps.
const CHUNK_SIZE: u64 = 64 * 1024;
/// Bytes of MCAP framing per message record (opcode, length, header).
const RECORD_OVERHEAD: u64 = 1 + 8 + 2 + 4 + 8 + 8;

/// Counts the uncompressed bytes of the current chunk.
#[derive(Debug, Default)]
pub(super) struct Chunks {
    /// Uncompressed bytes written since the current chunk began.
    pending: u64,
}

impl Chunks {
    /// Whether a step starting now should start a new chunk.
    pub(super) fn step_should_close(&self) -> bool {
        self.pending >= CHUNK_SIZE
    }

    /// Counts a message of `len` bytes; whether the chunk must be closed now
    /// (a caller that logs no steps still gets bounded chunks).
    pub(super) fn record(&mut self, len: usize) -> bool {
        self.pending += len as u64 + RECORD_OVERHEAD;
        self.pending >= 4 * CHUNK_SIZE
    }

    /// Closes the current chunk and flushes it to the file.
    pub(super) fn close(
        &mut self,
        mcap: &mut mcap::Writer<BufWriter<File>>,
        path: &Path,
        what: &'static str,
    ) -> Result<(), McapLogError> {
        mcap.flush().map_err(|e| McapLogError::Mcap {
            path: path.to_path_buf(),
            what,
            source: e,
        })?;
        self.pending = 0;
        Ok(())
    }
}
