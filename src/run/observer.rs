//! What a run does besides moving disks: observers that each say when they next want the
//! state, act on it, and save and restore themselves for a checkpoint (lumol's `Output`,
//! DynamO's output plugins).

use crate::edmd::Engine;
use crate::error::Result;

/// What an observer asks of the run after seeing the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Control {
    /// Go on.
    Continue,
    /// Write a checkpoint, then go on.
    Checkpoint,
    /// Write a checkpoint, then stop (a signal, or a requested stop time).
    Stop,
}

/// Something scheduled on simulated time that looks at the engine.
///
/// The run advances the engine to the earliest `next_time()` of its observers and calls
/// `observe` on every observer due then, in the order they were added. Times must come from
/// integer counters (k·Δt), never from accumulated sums, so that a resumed run stops at
/// bit-identical times.
pub trait Observer {
    /// A short name (checkpoints store observer states under it).
    fn name(&self) -> &'static str;

    /// The next simulated time at which it wants the state (∞: never again).
    fn next_time(&self) -> f64;

    /// A fresh run starts (not called on resume): create outputs, write headers.
    fn start(&mut self, _e: &Engine) -> Result<()> {
        Ok(())
    }

    /// The engine is at `next_time()`; act and advance the own schedule.
    fn observe(&mut self, e: &Engine) -> Result<Control>;

    /// Makes the output so far durable and returns what a checkpoint must hold to continue
    /// exactly from here.
    fn save(&mut self) -> Result<Vec<u8>> {
        Ok(vec![])
    }

    /// Continues from what `save` returned (instead of `start`).
    fn restore(&mut self, _bytes: &[u8]) -> Result<()> {
        Ok(())
    }

    /// The run ended (completed or not): finish outputs and record results in the summary.
    fn finish(&mut self, _e: &Engine, _summary: &mut super::Summary) -> Result<()> {
        Ok(())
    }
}

/// Splits a saved observer state into `K` little-endian u64 words.
pub(crate) fn words<const K: usize>(bytes: &[u8], what: &str) -> Result<[u64; K]> {
    if bytes.len() != 8 * K {
        crate::fail!("damaged checkpoint: the {what} observer's state has {} bytes, expected {}", bytes.len(), 8 * K);
    }
    let mut out = [0u64; K];
    for (k, w) in out.iter_mut().enumerate() {
        *w = u64::from_le_bytes(bytes[8 * k..8 * k + 8].try_into().expect("8 bytes"));
    }
    Ok(out)
}
