//! The crate's own file formats: atomic output files, the snapshot/state format, CSV tables
//! with typed rows, the checkpoint envelope, trajectory export (text and GSD), output-directory locks, and the plumbing behind them.

pub mod atomic;
/// The engine's little-endian byte encoding, which the checkpoint envelope shares.
pub(crate) use granclust_engine::bytes;
pub mod checkpoint;
pub mod export;
pub mod gsd;
pub(crate) mod json;
pub mod lock;
pub mod snapshot;
pub mod table;
