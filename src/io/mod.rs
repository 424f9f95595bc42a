//! The crate's own file formats: atomic output files and the snapshot/state format.

pub mod atomic;
pub mod bytes;
pub mod checkpoint;
pub mod snapshot;
