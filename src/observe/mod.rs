//! Observers fed by the engine while it runs. Those here record what every run writes; the
//! steady-state statistics live beside them.

pub mod com;
pub mod profile;
pub mod series;
pub mod stats;
