//! The model errors a cross-check allows, each with the measurements it was derived from
//! (`crosscheck.json`'s `model_errors`, `granclust model-errors --json`; derived by
//! `compare::model_error`).

use serde::{Deserialize, Serialize};

/// The quantities given a model error: (name in the cross-check, tradeoff.csv value column,
/// its error column). `density` is the profile's mean relative shift, relative already.
pub const QUANTITIES: [(&str, &str, &str); 6] = [
    ("density", "profile_mean_relative_shift", "profile_mean_relative_shift_error"),
    ("n_max_over_nc", "n_max_over_nc", "n_max_over_nc_error"),
    ("sigma_over_R", "sigma_over_R", "sigma_over_R_error"),
    ("relaxation_time", "relaxation_time", "relaxation_time_error"),
    ("mean_temperature_over_T0", "mean_temperature_over_T0", "mean_temperature_over_T0_error"),
    ("energy_input_rate", "energy_input_rate", "energy_input_rate_error"),
];

/// One quantity's derived model error, with where each part comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelError {
    /// The quantity (as the cross-check's verdicts name it; `density` is per radial bin).
    pub quantity: String,
    /// Allowed relative systematic difference: `stiffness_term + wall_term`.
    pub model_error_relative: f64,
    /// (|c| + 2σ_c)·δ at the scene's kn.
    pub stiffness_term: f64,
    /// Fitted slope c of y against the typical overlap δ/d.
    pub stiffness_slope_per_overlap: f64,
    /// Its error (Birge-scaled).
    pub stiffness_slope_error: f64,
    /// Fitted intercept a (the grid's wall at infinite stiffness).
    pub stiffness_intercept: f64,
    /// χ²/dof of the line.
    pub stiffness_fit_chi2_per_dof: f64,
    /// LAMMPS runs in the fit.
    pub stiffness_runs: usize,
    /// δ/d at the scene's kn.
    pub typical_overlap_over_d: f64,
    /// |y_w − c δ_w| + 2σ of the scene's wall.
    pub wall_term: f64,
    /// The wall-study row it comes from.
    pub wall_row: String,
    /// y_w − c δ_w.
    pub wall_offset: f64,
    /// Its error.
    pub wall_offset_error: f64,
    /// Long comparisons (`wall_runs.csv` rows) pooled into the wall offset.
    #[serde(default)]
    pub wall_runs: usize,
    /// One line: the rows and the arithmetic.
    pub source: String,
}

/// Every quantity's model error for one scene, and remarks on how far the scene is from what
/// was measured.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelErrors {
    /// The table the numbers come from.
    pub table: String,
    /// One entry per quantity that could be derived (a quantity the table cannot constrain is
    /// absent, and its verdict is inconclusive).
    pub quantities: Vec<ModelError>,
    /// Where the scene lies outside the measured grid.
    pub notes: Vec<String>,
}

impl ModelErrors {
    /// The derived relative model error of `quantity`, if any.
    pub fn relative(&self, quantity: &str) -> Option<f64> {
        self.quantities.iter().find(|q| q.quantity == quantity).map(|q| q.model_error_relative)
    }
}
