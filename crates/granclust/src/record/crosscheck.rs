//! `crosscheck.json` and `crosscheck.csv`: a cross-check's verdicts, what it compared, and the
//! profile's comparison bin by bin (written by `crosscheck`, read back by
//! `compare::wall_runs` to collect long wall comparisons).

use super::model_errors::ModelErrors;
use super::verdict::{Outcome, Verdict};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// File name of the report inside a cross-check directory.
pub const FILE: &str = "crosscheck.json";

/// The cross-check's result (also `crosscheck.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CrossCheckReport {
    /// Whether LAMMPS ran.
    pub lammps: bool,
    /// One verdict per scalar quantity.
    pub verdicts: Vec<Verdict>,
    /// Radial bins where the engines disagree.
    pub profile_bins_disagreeing: usize,
    /// Radial bins compared.
    pub profile_bins: usize,
    /// The confidence multiplier.
    pub z: f64,
    /// Grossman's n_max/n_c for the scene.
    pub theory_grossman_n_max_over_nc: f64,
    /// Cost of the native run.
    pub native_wall_seconds_per_time_unit: f64,
    /// Cost of the LAMMPS run.
    pub lammps_wall_seconds_per_time_unit: Option<f64>,
    /// No quantity and no bin disagrees (inconclusive ones included).
    pub agree: bool,
    /// `agree`, `disagree`, or `inconclusive` (nothing disagrees, but some bar is unreliable).
    pub outcome: Outcome,
    /// Radial bins whose bars are unreliable on either side.
    #[serde(default)]
    pub profile_bins_inconclusive: usize,
    /// Seeds per engine.
    #[serde(default = "super::verdict::one_seed")]
    pub seeds: usize,
    /// When inconclusive: the production time that would make every bar reliable, if known.
    #[serde(default)]
    pub production_needed: Option<f64>,
    /// The model errors allowed, each derived from stored trade-off measurements.
    #[serde(default)]
    pub model_errors: Option<ModelErrors>,
    /// The finished native run compared (`--native`), when none was run (the first of several).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub native_dir: Option<PathBuf>,
    /// All the finished native runs compared, when there were several (`--native A B C D`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub native_dirs: Vec<PathBuf>,
    /// The finished LAMMPS run compared (`--lammps`), when none was run (the first of several).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_dir: Option<PathBuf>,
    /// All the finished LAMMPS runs compared, when there were several (`--lammps A B C D`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lammps_dirs: Vec<PathBuf>,
    /// LAMMPS runs whose spread gives the LAMMPS side's bars: 1 when each run is judged by its
    /// own bars (or one run stands against a same-start ensemble), else K.
    #[serde(default = "super::verdict::one_seed")]
    pub lammps_seeds: usize,
    /// The native side's TC model t_c (Luding & McNamara 1998), when it ran with one; LAMMPS
    /// ran without.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub native_tc: Option<f64>,
    /// The same-start comparison (`--lammps DIR --seeds K`): the one LAMMPS run judged against
    /// the spread of K native runs of its own scene.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub same_start: bool,
    /// What was compared, when LAMMPS ran: N, the LAMMPS deck and both productions (what
    /// `granclust model-errors --collect` puts beside each difference).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compared: Option<Compared>,
}

/// The runs a cross-check compared: N, the LAMMPS deck and both productions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Compared {
    /// N.
    pub n: usize,
    /// The LAMMPS run's kn.
    pub lammps_kn: f64,
    /// Its time steps per contact.
    pub lammps_steps_per_contact: f64,
    /// Its wall (`lammps.wall` and the layer's parameters, as the model errors name it).
    pub lammps_wall: String,
    /// Its contacts' typical overlap δ/d.
    pub typical_overlap_over_d: f64,
    /// The native run's production, time units.
    pub native_production: f64,
    /// The LAMMPS run's production, time units.
    pub lammps_production: f64,
    /// The temperature its exact wall's random stream realised, in T0 (the mean energy out of
    /// a re-draw over (3/2) T0; `lammps.exact_wall` in its summary.json), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(rename = "lammps_realized_wall_temperature_over_T0")]
    pub lammps_realized_wall_temperature_over_t0: Option<f64>,
    /// Its standard error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(rename = "lammps_realized_wall_temperature_over_T0_error")]
    pub lammps_realized_wall_temperature_over_t0_error: Option<f64>,
}

/// One row of `crosscheck.csv`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ProfileComparisonRow {
    /// Bin centre r/R.
    #[serde(rename = "r_mid_over_R")]
    pub r_mid_over_r: f64,
    /// Native n/n_c (box frame).
    pub n_over_nc_native: f64,
    /// Its error.
    pub n_over_nc_native_error: f64,
    /// LAMMPS n/n_c (box frame).
    pub n_over_nc_lammps: Option<f64>,
    /// Its error.
    pub n_over_nc_lammps_error: Option<f64>,
    /// Grossman theory n/n_c.
    pub n_over_nc_theory_grossman: f64,
    /// native − LAMMPS.
    pub native_minus_lammps: Option<f64>,
    /// √(σ_native² + σ_lammps²).
    pub combined_error: Option<f64>,
    /// Allowed model difference.
    pub model_error: Option<f64>,
    /// The multiple of `combined_error` allowed (z + the bins' margin, or Student's t of its
    /// tail probability when a side's bars are a spread over few seeds).
    #[serde(default)]
    pub error_multiplier: Option<f64>,
    /// "true", "false", or "no_lammps".
    pub agree: String,
}
