//! Steady-state statistics of a trajectory: radial profiles, the centre of mass, the hexatic
//! order, block averages, and the analysis that combines them. (What a run writes while it runs lives in
//! `crate::run`.)

pub mod analysis;
pub mod com;
pub mod hexatic;
pub mod profile;
pub mod stats;

/// A snapshot's positions and velocities, borrowed (the owned form is [`crate::edmd::State`]).
pub type StateRef<'a> = (&'a [[f64; 2]], &'a [[f64; 2]]);
