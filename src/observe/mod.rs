//! Observers fed by the engine while it runs. Those here record what every run writes; the
//! steady-state statistics live beside them.

pub mod analysis;
pub mod com;
pub mod profile;
pub mod series;
pub mod stats;

/// Positions and velocities of one snapshot, owned.
pub type Frame = (Vec<[f64; 2]>, Vec<[f64; 2]>);
/// Positions and velocities of one snapshot, borrowed.
pub type FrameRef<'a> = (&'a [[f64; 2]], &'a [[f64; 2]]);
