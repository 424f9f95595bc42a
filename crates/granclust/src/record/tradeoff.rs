//! `tradeoff.csv`: the speed-against-accuracy study's rows (`granclust tradeoff`), written
//! by the study and read back, typed, by the model-error derivation (`compare::model_error`);
//! the table shipped with granclust is `data/tradeoff.csv`.

use crate::error::{Result, ResultExt};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The trade-off table shipped with granclust (the measurements in docs/validation/tradeoff.md).
pub const EMBEDDED_TRADEOFF_CSV: &str = include_str!("../../../../data/tradeoff.csv");

/// Where the embedded table comes from, as reports cite it.
pub const EMBEDDED_SOURCE: &str = "data/tradeoff.csv";

/// A row of `tradeoff.csv` (empty cells where a study does not measure a column).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct TradeoffRow {
    /// Which study.
    pub study: String,
    /// The configuration.
    pub label: String,
    /// LAMMPS stiffness.
    pub kn: Option<f64>,
    /// LAMMPS steps per contact.
    pub steps_per_contact: Option<f64>,
    /// TC duration.
    pub tc: Option<f64>,
    /// N.
    pub n: Option<usize>,
    /// Production time.
    pub production: Option<f64>,
    /// LAMMPS time steps per time unit (deterministic: 1/dt).
    pub steps_per_time_unit: Option<f64>,
    /// Measured cost.
    pub wall_seconds_per_time_unit: Option<f64>,
    /// Native speed.
    pub collisions_per_second: Option<f64>,
    /// Native collision rate (deterministic for a seed).
    pub collisions_per_time_unit: Option<f64>,
    /// Target restitution.
    pub restitution_target: Option<f64>,
    /// Restitution LAMMPS achieved in a two-disk collision.
    pub restitution_achieved: Option<f64>,
    /// Largest overlap seen.
    pub max_overlap_over_d: Option<f64>,
    /// Typical (rms) peak overlap.
    pub typical_overlap_over_d: Option<f64>,
    /// Profile χ² per bin against the reference.
    pub profile_chi2_per_bin: Option<f64>,
    /// Largest |Δ n/n_c| of any bin.
    pub profile_max_abs_deviation: Option<f64>,
    /// n_max/n_c (centre-of-mass frame).
    pub n_max_over_nc: Option<f64>,
    /// Its error.
    pub n_max_over_nc_error: Option<f64>,
    /// z-score of n_max against the reference.
    pub n_max_z: Option<f64>,
    /// σ/R.
    #[serde(rename = "sigma_over_R")]
    pub sigma_over_r: Option<f64>,
    /// Its error.
    #[serde(rename = "sigma_over_R_error")]
    pub sigma_over_r_error: Option<f64>,
    /// z-score of σ against the reference.
    pub sigma_z: Option<f64>,
    /// Mean T/T0.
    #[serde(rename = "mean_temperature_over_T0")]
    pub mean_temperature_over_t0: Option<f64>,
    /// Fraction of collisions the TC model made elastic.
    pub elastic_fraction: Option<f64>,
    /// MPI ranks of a LAMMPS run.
    pub ranks: Option<u32>,
    /// LAMMPS wall-clock nanoseconds per atom-step (run loops only).
    pub ns_per_atom_step: Option<f64>,
    /// The same times the ranks (core time).
    pub core_ns_per_atom_step: Option<f64>,
    /// The thermal wall of a LAMMPS run: `exact` or `layer w=… damping=…`.
    #[serde(default)]
    pub lammps_wall: Option<String>,
    /// Error of the mean T/T0.
    #[serde(rename = "mean_temperature_over_T0_error", default)]
    pub mean_temperature_over_t0_error: Option<f64>,
    /// Relaxation time h/k of the centre of mass.
    #[serde(default)]
    pub relaxation_time: Option<f64>,
    /// Its error.
    #[serde(default)]
    pub relaxation_time_error: Option<f64>,
    /// Energy injected by the wall per time unit.
    #[serde(default)]
    pub energy_input_rate: Option<f64>,
    /// Its error.
    #[serde(default)]
    pub energy_input_rate_error: Option<f64>,
    /// Weighted mean over the bins of Δn/n_ref against the reference (centre-of-mass frame).
    #[serde(default)]
    pub profile_mean_relative_shift: Option<f64>,
    /// Its error.
    #[serde(default)]
    pub profile_mean_relative_shift_error: Option<f64>,
    /// Where a LAMMPS cost run started: `lattice`, or the final state it read.
    #[serde(default)]
    pub lammps_start: Option<String>,
    /// The temperature an exact wall's random stream realised, in T0 (its mean energy out over
    /// (3/2) T0): the model errors divide it out of the row's differences.
    #[serde(rename = "lammps_realized_wall_temperature_over_T0", default)]
    pub lammps_realized_wall_temperature_over_t0: Option<f64>,
    /// Its error.
    #[serde(rename = "lammps_realized_wall_temperature_over_T0_error", default)]
    pub lammps_realized_wall_temperature_over_t0_error: Option<f64>,
}

impl TradeoffRow {
    /// The numeric column `column` (as the CSV header names it), when the row has a finite
    /// value there.
    pub fn value(&self, column: &str) -> Option<f64> {
        let v = match column {
            "kn" => self.kn,
            "steps_per_contact" => self.steps_per_contact,
            "tc" => self.tc,
            "n" => self.n.map(|v| v as f64),
            "production" => self.production,
            "steps_per_time_unit" => self.steps_per_time_unit,
            "wall_seconds_per_time_unit" => self.wall_seconds_per_time_unit,
            "collisions_per_second" => self.collisions_per_second,
            "collisions_per_time_unit" => self.collisions_per_time_unit,
            "restitution_target" => self.restitution_target,
            "restitution_achieved" => self.restitution_achieved,
            "max_overlap_over_d" => self.max_overlap_over_d,
            "typical_overlap_over_d" => self.typical_overlap_over_d,
            "profile_chi2_per_bin" => self.profile_chi2_per_bin,
            "profile_max_abs_deviation" => self.profile_max_abs_deviation,
            "n_max_over_nc" => self.n_max_over_nc,
            "n_max_over_nc_error" => self.n_max_over_nc_error,
            "n_max_z" => self.n_max_z,
            "sigma_over_R" => self.sigma_over_r,
            "sigma_over_R_error" => self.sigma_over_r_error,
            "sigma_z" => self.sigma_z,
            "mean_temperature_over_T0" => self.mean_temperature_over_t0,
            "elastic_fraction" => self.elastic_fraction,
            "ranks" => self.ranks.map(|v| v as f64),
            "ns_per_atom_step" => self.ns_per_atom_step,
            "core_ns_per_atom_step" => self.core_ns_per_atom_step,
            "mean_temperature_over_T0_error" => self.mean_temperature_over_t0_error,
            "relaxation_time" => self.relaxation_time,
            "relaxation_time_error" => self.relaxation_time_error,
            "energy_input_rate" => self.energy_input_rate,
            "energy_input_rate_error" => self.energy_input_rate_error,
            "profile_mean_relative_shift" => self.profile_mean_relative_shift,
            "profile_mean_relative_shift_error" => self.profile_mean_relative_shift_error,
            "lammps_realized_wall_temperature_over_T0" => self.lammps_realized_wall_temperature_over_t0,
            "lammps_realized_wall_temperature_over_T0_error" => self.lammps_realized_wall_temperature_over_t0_error,
            _ => None,
        };
        v.filter(|v| v.is_finite())
    }
}

/// Parses a trade-off table (the text of `tradeoff.csv`); `origin` names it in errors.
pub fn parse(text: &str, origin: &str) -> Result<Vec<TradeoffRow>> {
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    rd.deserialize::<TradeoffRow>()
        .collect::<std::result::Result<Vec<_>, _>>()
        .with_context(|| format!("{origin}: not a trade-off table"))
}

/// Reads a trade-off table from a file.
pub fn read(path: &Path) -> Result<Vec<TradeoffRow>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    parse(&text, &path.display().to_string())
}

/// The embedded table.
pub fn embedded() -> Result<Vec<TradeoffRow>> {
    parse(EMBEDDED_TRADEOFF_CSV, EMBEDDED_SOURCE)
}
