//! Engine against engine against theory: quantities with errors, differences with combined
//! statistical errors, and verdicts that allow a model error derived from measurements.

use serde::{Deserialize, Serialize};

pub mod crosscheck;
pub mod model_error;
pub mod wall_runs;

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
}

fn yes() -> bool {
    true
}

impl Measured {
    /// A value with a trusted error bar.
    pub fn new(value: f64, error: f64) -> Measured {
        Measured { value, error, reliable: true, production_needed: None }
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
    /// |a − b| ≤ z·combined + model (whatever the reliability of the bars).
    pub agree: bool,
    /// Agree, disagree, or inconclusive when either bar is flagged unreliable.
    pub outcome: Outcome,
}

/// Compares two measurements: they agree when |a − b| ≤ z √(σ_a² + σ_b²) + rel·max(|a|,|b|) + abs;
/// the outcome is inconclusive when either error bar is flagged unreliable (the statistical
/// error and the declared model error stay separate columns).
pub fn compare(quantity: &str, a: Measured, b: Measured, z: f64, model_rel: f64, model_abs: f64) -> Verdict {
    let difference = a.value - b.value;
    let combined_error = (a.error * a.error + b.error * b.error).sqrt();
    let model_error = model_rel * a.value.abs().max(b.value.abs()) + model_abs;
    let agree = difference.is_finite() && difference.abs() <= z * combined_error + model_error;
    let outcome = if !(a.reliable && b.reliable) {
        Outcome::Inconclusive
    } else if agree {
        Outcome::Agree
    } else {
        Outcome::Disagree
    };
    Verdict { quantity: quantity.into(), a, b, difference, combined_error, model_error, z, agree, outcome }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts_use_combined_error_and_model_error() {
        let m = |v, e| Measured::new(v, e);
        assert!(compare("x", m(1.0, 0.1), m(1.4, 0.1), 3.0, 0.0, 0.0).agree); // 0.4 < 3·0.141
        assert!(!compare("x", m(1.0, 0.1), m(1.5, 0.1), 3.0, 0.0, 0.0).agree); // 0.5 > 3·0.141
        assert!(!compare("x", m(1.0, 0.01), m(1.5, 0.01), 3.0, 0.0, 0.0).agree);
        assert!(compare("x", m(1.0, 0.01), m(1.05, 0.01), 3.0, 0.05, 0.0).agree); // model 0.0525
        assert!(!compare("x", m(f64::NAN, 0.0), m(1.0, 0.0), 3.0, 1.0, 1.0).agree);
        // An unreliable bar makes any difference inconclusive, however large.
        let shaky = Measured { reliable: false, production_needed: Some(3e4), ..m(1.0, 0.01) };
        let v = compare("x", shaky, m(2.0, 0.01), 3.0, 0.0, 0.0);
        assert_eq!((v.agree, v.outcome), (false, Outcome::Inconclusive));
        assert_eq!(compare("x", m(1.0, 0.1), m(1.1, 0.1), 3.0, 0.0, 0.0).outcome, Outcome::Agree);
        assert_eq!(compare("x", m(1.0, 0.01), m(1.5, 0.01), 3.0, 0.0, 0.0).outcome, Outcome::Disagree);
    }
}
