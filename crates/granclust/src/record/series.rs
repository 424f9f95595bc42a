//! The time series of a run (`timeseries.csv`): one typed row every `run.series_interval`
//! from t = 0, written by native and LAMMPS runs alike and read back by named column.

use crate::edmd::Engine;
use crate::error::{FormatError, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name inside the run directory.
pub const FILE: &str = "timeseries.csv";

/// One row of `timeseries.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct SeriesRow {
    /// Simulated time.
    pub time: f64,
    /// Centre of mass x (origin at the circle's centre; in the periodic box the plain mean of
    /// the wrapped positions).
    pub com_x: f64,
    /// Centre of mass y.
    pub com_y: f64,
    /// Total kinetic energy.
    pub kinetic_energy: f64,
    /// Cumulative pair collisions (0 in a LAMMPS run).
    pub collisions: u64,
    /// Cumulative wall hits (0 in a LAMMPS run).
    pub wall_hits: u64,
    /// Cumulative cell crossings (0 in a LAMMPS run).
    pub cell_crossings: u64,
    /// Cumulative energy injected by the wall (or the thermostat).
    pub energy_injected: f64,
    /// Cumulative energy dissipated by collisions.
    pub energy_dissipated: f64,
}

impl SeriesRow {
    /// The row for the engine's current time.
    pub fn of(e: &Engine) -> SeriesRow {
        let n = e.len().max(1) as f64;
        let com = (0..e.len()).fold(nalgebra::Vector2::zeros(), |a, i| a + nalgebra::Vector2::from(e.position(i))) / n;
        let c = e.counts();
        SeriesRow {
            time: e.now(),
            com_x: com.x,
            com_y: com.y,
            kinetic_energy: e.kinetic_energy(),
            collisions: c.pair_collisions,
            wall_hits: c.wall_hits,
            cell_crossings: c.cell_crossings,
            energy_injected: e.energy_injected(),
            energy_dissipated: e.energy_dissipated(),
        }
    }
}

/// The header line of `timeseries.csv`.
pub fn header() -> String {
    crate::io::table::header::<SeriesRow>()
}

/// A time series in columns, as the analyses take it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Times.
    pub times: Vec<f64>,
    /// Centre of mass.
    pub com: Vec<[f64; 2]>,
    /// Kinetic energy.
    pub kinetic_energy: Vec<f64>,
    /// Cumulative energy injected.
    pub energy_injected: Vec<f64>,
    /// The rows as read.
    pub rows: Vec<SeriesRow>,
}

impl Series {
    /// Columns from rows.
    pub fn from_rows(rows: Vec<SeriesRow>) -> Series {
        Series {
            times: rows.iter().map(|r| r.time).collect(),
            com: rows.iter().map(|r| [r.com_x, r.com_y]).collect(),
            kinetic_energy: rows.iter().map(|r| r.kinetic_energy).collect(),
            energy_injected: rows.iter().map(|r| r.energy_injected).collect(),
            rows,
        }
    }
}

/// Reads `timeseries.csv` (named columns; an unexpected header or a bad row is refused with the
/// file and line).
pub fn read(path: &Path) -> Result<Series> {
    let rows: Vec<SeriesRow> = crate::io::table::read(path).map_err(|e| match e {
        FormatError::Corrupt { path, what } if what.contains("unexpected header") => {
            FormatError::Corrupt { path, what: "not a granclust time series (unexpected header)".into() }
        }
        e => e,
    })?;
    Ok(Series::from_rows(rows))
}
