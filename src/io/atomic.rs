//! Atomic file output: write to `NAME.partial`, flush, fsync, rename over `NAME`.

use crate::error::FormatError;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file that appears under its final name only once complete.
pub struct AtomicFile {
    path: PathBuf,
    partial: PathBuf,
    out: BufWriter<File>,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> FormatError + '_ {
    move |source| FormatError::Io { path: path.to_path_buf(), source }
}

impl AtomicFile {
    /// Starts writing `path` (into `path.partial`).
    pub fn create(path: &Path) -> Result<AtomicFile, FormatError> {
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let f = File::create(&partial).map_err(io_err(&partial))?;
        Ok(AtomicFile { path: path.to_path_buf(), partial, out: BufWriter::with_capacity(1 << 20, f) })
    }

    /// Appends bytes.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), FormatError> {
        self.out.write_all(bytes).map_err(io_err(&self.partial))
    }

    /// Flushes, fsyncs and renames into place.
    pub fn commit(self) -> Result<(), FormatError> {
        let AtomicFile { path, partial, out } = self;
        let f = out.into_inner().map_err(|e| FormatError::Io { path: partial.clone(), source: e.into_error() })?;
        f.sync_all().map_err(io_err(&partial))?;
        drop(f);
        std::fs::rename(&partial, &path).map_err(io_err(&path))?;
        Ok(())
    }
}

/// Writes a whole file atomically.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}
