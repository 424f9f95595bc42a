//! Studies over many runs: the study's figures regenerated from a sweep, and the trade-off of
//! speed against accuracy.

pub mod coverage;
pub mod figure_runs;
pub mod figures;
pub mod stability;
pub mod theory;
pub mod tradeoff;
