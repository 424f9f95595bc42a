//! The time series of a run (`timeseries.csv`): one typed row every `run.series_interval`
//! from t = 0, written by native and LAMMPS runs alike and read back by named column.

use super::observer::{Control, Observer};
use crate::edmd::Engine;
use crate::error::{FormatError, Result};
use crate::io::atomic::AtomicFile;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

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

/// Streams rows into `timeseries.csv` (through `timeseries.csv.partial`).
pub struct SeriesWriter {
    file: AtomicFile,
    buf: Vec<u8>,
}

impl SeriesWriter {
    /// Starts the file with its header.
    pub fn create(path: &Path) -> Result<SeriesWriter> {
        let mut file = AtomicFile::create(path)?;
        file.write_all(format!("{}\n", header()).as_bytes())?;
        Ok(SeriesWriter { file, buf: Vec::with_capacity(256) })
    }

    /// Reopens the `.partial` file of an interrupted run at the length a checkpoint recorded.
    pub fn resume(path: &Path, len: u64) -> Result<SeriesWriter> {
        Ok(SeriesWriter { file: AtomicFile::resume(path, len)?, buf: Vec::with_capacity(256) })
    }

    /// Appends one row (formatted by the csv crate: shortest round-trip floats).
    pub fn push(&mut self, row: &SeriesRow) -> Result<()> {
        self.buf.clear();
        {
            let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(&mut self.buf);
            w.serialize(row)?;
            w.flush()?;
        }
        Ok(self.file.write_all(&self.buf)?)
    }

    /// Flushes and fsyncs; returns the bytes written (what a checkpoint records).
    pub fn sync(&mut self) -> Result<u64> {
        Ok(self.file.sync()?)
    }

    /// Finishes the file under its final name.
    pub fn commit(self) -> Result<()> {
        Ok(self.file.commit()?)
    }
}

/// The time-series observer: a row every `interval` from t = 0 (times from an integer counter,
/// never from accumulated sums).
pub struct SeriesObserver {
    path: PathBuf,
    interval: f64,
    next: u64,
    writer: Option<SeriesWriter>,
}

impl SeriesObserver {
    /// Rows every `interval` into `dir/timeseries.csv`.
    pub fn new(dir: &Path, interval: f64) -> SeriesObserver {
        SeriesObserver { path: dir.join(FILE), interval, next: 0, writer: None }
    }

    fn writer(&mut self) -> Result<&mut SeriesWriter> {
        self.writer.as_mut().ok_or_else(|| crate::err!("{}: the time series was not started", self.path.display()))
    }
}

impl Observer for SeriesObserver {
    fn name(&self) -> &'static str {
        "series"
    }

    fn next_time(&self) -> f64 {
        self.next as f64 * self.interval
    }

    fn start(&mut self, _e: &Engine) -> Result<()> {
        self.writer = Some(SeriesWriter::create(&self.path)?);
        Ok(())
    }

    fn observe(&mut self, e: &Engine) -> Result<Control> {
        let row = SeriesRow::of(e);
        self.writer()?.push(&row)?;
        self.next += 1;
        Ok(Control::Continue)
    }

    fn save(&mut self) -> Result<Vec<u8>> {
        let len = self.writer()?.sync()?;
        let mut b = self.next.to_le_bytes().to_vec();
        b.extend_from_slice(&len.to_le_bytes());
        Ok(b)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let [next, len] = super::observer::words::<2>(bytes, "series")?;
        self.next = next;
        self.writer = Some(SeriesWriter::resume(&self.path, len)?);
        Ok(())
    }

    fn finish(&mut self, _e: &Engine, _summary: &mut super::Summary) -> Result<()> {
        if let Some(w) = self.writer.take() {
            w.commit()?;
        }
        Ok(())
    }
}
