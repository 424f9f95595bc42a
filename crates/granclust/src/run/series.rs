//! Writing the time series of a native run (`timeseries.csv`, the record in
//! [`crate::record::series`]): a streaming writer and the observer that feeds it.

use super::observer::{Control, Observer, RunObserver};
use crate::edmd::Engine;
use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;
use crate::record::series::{FILE, SeriesRow, header};
use std::path::{Path, PathBuf};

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
        self.writer.as_mut().ok_or_else(|| crate::failed!("{}: the time series was not started", self.path.display()))
    }
}

impl Observer<Error> for SeriesObserver {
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
}

impl RunObserver for SeriesObserver {
    fn finish(&mut self, _e: &Engine, _summary: &mut crate::record::Summary) -> Result<()> {
        if let Some(w) = self.writer.take() {
            w.commit()?;
        }
        Ok(())
    }
}
