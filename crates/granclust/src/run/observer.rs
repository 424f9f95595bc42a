//! What a native run does besides moving disks: the engine's observers (each says when it
//! next wants the state, acts on it, and saves and restores itself for a checkpoint), with the
//! library's errors and a last word in the run's summary.

use crate::edmd::Engine;
use crate::error::{Error, Result};

pub use crate::edmd::{Control, Observer};

/// An observer of a native run: the engine's [`Observer`] with the library's errors, and what
/// it records in the run's summary when the run ends (completed or not).
pub trait RunObserver: Observer<Error> {
    /// The run ended: finish outputs and record results in the summary.
    fn finish(&mut self, _e: &Engine, _summary: &mut crate::record::Summary) -> Result<()> {
        Ok(())
    }
}

/// Splits a saved observer state into `K` little-endian u64 words.
pub(crate) fn words<const K: usize>(bytes: &[u8], what: &str) -> Result<[u64; K]> {
    if bytes.len() != 8 * K {
        return Err(crate::damaged!(
            "damaged checkpoint: the {what} observer's state has {} bytes, expected {}",
            bytes.len(),
            8 * K
        ));
    }
    let mut out = [0u64; K];
    for (k, w) in out.iter_mut().enumerate() {
        *w = u64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().expect("8 bytes"));
    }
    Ok(out)
}
