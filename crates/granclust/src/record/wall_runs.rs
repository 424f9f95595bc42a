//! `wall_runs.csv`: long native-against-LAMMPS comparisons of a thermal wall, one row per
//! quantity (collected by `granclust model-errors --collect`, pooled by `compare::wall_runs`).

use crate::error::Result;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The long comparisons shipped with granclust (docs/physics.md, "The 0.5 % question").
pub const EMBEDDED_WALL_RUNS_CSV: &str = include_str!("../../../../data/wall_runs.csv");

/// Where the embedded table comes from, as reports cite it.
pub const EMBEDDED_WALL_RUNS_SOURCE: &str = "data/wall_runs.csv";

/// One quantity of one long comparison: a row of `wall_runs.csv`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WallRun {
    /// The cross-check directory it was collected from, as given.
    pub cross_check: String,
    /// N.
    pub n: usize,
    /// The LAMMPS run's kn.
    pub kn: f64,
    /// Its time steps per contact.
    pub steps_per_contact: f64,
    /// Its contacts' typical overlap δ/d (the stiffness term's abscissa).
    pub typical_overlap_over_d: f64,
    /// Its wall (`exact`, `layer w=2 damping=1`, …).
    pub lammps_wall: String,
    /// The native run's production, time units.
    pub native_production: f64,
    /// The LAMMPS run's production, time units.
    pub lammps_production: f64,
    /// The quantity (the cross-check's name).
    pub quantity: String,
    /// The native run's value.
    pub native_value: f64,
    /// Its standard error.
    pub native_error: f64,
    /// The LAMMPS run's value.
    pub lammps_value: f64,
    /// Its standard error.
    pub lammps_error: f64,
    /// lammps_value / native_value − 1.
    pub relative_difference: f64,
    /// Its standard error, from both bars.
    pub relative_difference_error: f64,
    /// The temperature the LAMMPS wall's random stream realised, in T0 (NaN: not known).
    #[serde(rename = "lammps_realized_wall_temperature_over_T0")]
    pub lammps_realized_wall_temperature_over_t0: f64,
    /// Its standard error (NaN: not known).
    #[serde(rename = "lammps_realized_wall_temperature_over_T0_error")]
    pub lammps_realized_wall_temperature_over_t0_error: f64,
    /// Seeds per engine: 1 for a comparison of two runs, each judged by its own bars; K ≥ 4
    /// for a comparison over K seeds, its values the means and its bars their spread (sd/√K).
    #[serde(default = "super::verdict::one_seed")]
    pub seeds: usize,
}

/// Parses a wall-runs table (the text of `wall_runs.csv`).
pub fn parse(text: &str, origin: &str) -> Result<Vec<WallRun>> {
    // Tables written before the `seeds` column (all of two-run comparisons) read as seeds = 1.
    Ok(crate::io::table::from_text_with_later_columns_defaulted(Path::new(origin), text)?)
}

/// Reads a wall-runs table (also one from before the `seeds` column, as [`parse`]).
pub fn read(path: &Path) -> Result<Vec<WallRun>> {
    Ok(crate::io::table::read_with_later_columns_defaulted(path)?)
}

/// Writes a wall-runs table atomically.
pub fn write(path: &Path, rows: &[WallRun]) -> Result<()> {
    Ok(crate::io::table::write(path, rows)?)
}

/// The embedded table.
pub fn embedded() -> Result<Vec<WallRun>> {
    parse(EMBEDDED_WALL_RUNS_CSV, EMBEDDED_WALL_RUNS_SOURCE)
}
