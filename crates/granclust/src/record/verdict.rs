//! A comparison's record: a measured number with its error bar and its reliability, the
//! verdict on one quantity measured two ways, and what it found (`crosscheck.json`,
//! `compare::compare` makes them).

use serde::{Deserialize, Serialize};

/// One seed: the serde default of the reports' and tables' seed counts, for files written
/// before they were recorded.
pub(crate) fn one_seed() -> usize {
    1
}

/// A measured number with its standard error (0 for exact or theory values), and whether
/// that error bar can be trusted (see `observe::analysis::Reported`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Value.
    pub value: f64,
    /// Standard error.
    pub error: f64,
    /// Whether the error bar can be trusted at this run length.
    #[serde(default = "yes")]
    pub reliable: bool,
    /// When not: the production time that would make it so, if known.
    #[serde(default)]
    pub production_needed: Option<f64>,
    /// Degrees of freedom of the error estimate when it is a spread over few runs (K − 1 over
    /// K seeds); `None` when it is known well enough to treat as exact (a run's own bar, whose
    /// coverage docs/validation/coverage.md measures, or a theory value).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub degrees_of_freedom: Option<f64>,
}

fn yes() -> bool {
    true
}

/// Reports written before `error_multiplier` was recorded (it was z then).
fn f64_nan() -> f64 {
    f64::NAN
}

impl Measured {
    /// A value with a trusted error bar.
    pub fn new(value: f64, error: f64) -> Measured {
        Measured { value, error, reliable: true, production_needed: None, degrees_of_freedom: None }
    }
}

/// What a comparison found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Within z combined errors plus the model error.
    Agree,
    /// Beyond it.
    Disagree,
    /// Either side's error bar cannot be trusted at this run length: no verdict.
    Inconclusive,
}

/// The verdict on one quantity measured two ways.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Verdict {
    /// What was compared.
    pub quantity: String,
    /// First value (the native engine).
    pub a: Measured,
    /// Second value (LAMMPS).
    pub b: Measured,
    /// a − b.
    pub difference: f64,
    /// √(σ_a² + σ_b²).
    pub combined_error: f64,
    /// Allowed systematic difference from the declared model error.
    pub model_error: f64,
    /// Confidence multiplier z.
    pub z: f64,
    /// Welch–Satterthwaite degrees of freedom of the difference, when either error is a spread
    /// over few runs ([`crate::compare::welch_degrees_of_freedom`]); absent when both are known well.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub welch_degrees_of_freedom: Option<f64>,
    /// The multiple of `combined_error` allowed: z, or Student's t of z's two-sided tail
    /// probability at `welch_degrees_of_freedom` ([`crate::compare::error_multiplier`]).
    #[serde(default = "f64_nan")]
    pub error_multiplier: f64,
    /// |a − b| ≤ multiplier·combined + model (whatever the reliability of the bars).
    pub agree: bool,
    /// Agree, disagree, or inconclusive when either bar is flagged unreliable.
    pub outcome: Outcome,
}
