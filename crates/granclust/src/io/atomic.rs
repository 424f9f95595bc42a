//! Atomic file output: write to `NAME.partial`, flush, fsync, rename over `NAME`, fsync the
//! directory. A checkpointed run can reopen its `.partial` files at a recorded length.

use crate::error::FormatError;
use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// A file that appears under its final name only once complete.
pub struct AtomicFile {
    path: PathBuf,
    partial: PathBuf,
    out: BufWriter<File>,
    written: u64,
    flushed: std::time::Instant,
}

/// Wall-clock seconds between flushes of a file being written, so that a reader's live look
/// (`analyze --live`) sees rows at most this old.
const FLUSH_EVERY: std::time::Duration = std::time::Duration::from_secs(2);

fn partial_of(path: &Path) -> PathBuf {
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    PathBuf::from(partial)
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> FormatError + '_ {
    move |source| FormatError::Io { path: path.to_path_buf(), error: source }
}

impl AtomicFile {
    /// Starts writing `path` (into `path.partial`).
    pub fn create(path: &Path) -> Result<AtomicFile, FormatError> {
        let partial = partial_of(path);
        let f = File::create(&partial).map_err(io_err(&partial))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            partial,
            out: BufWriter::with_capacity(1 << 20, f),
            written: 0,
            flushed: std::time::Instant::now(),
        })
    }

    /// Reopens `path.partial` of an interrupted run, cut back to the `len` bytes a checkpoint
    /// recorded; refuses a missing or shorter file.
    pub fn resume(path: &Path, len: u64) -> Result<AtomicFile, FormatError> {
        let partial = partial_of(path);
        let mut f = std::fs::OpenOptions::new().read(true).write(true).open(&partial).map_err(io_err(&partial))?;
        let have = f.metadata().map_err(io_err(&partial))?.len();
        if have < len {
            return Err(FormatError::Corrupt {
                path: partial,
                what: format!("holds {have} bytes but the checkpoint recorded {len}: the run's output was lost"),
            });
        }
        f.set_len(len).map_err(io_err(&partial))?;
        f.seek(SeekFrom::End(0)).map_err(io_err(&partial))?;
        Ok(AtomicFile {
            path: path.to_path_buf(),
            partial,
            out: BufWriter::with_capacity(1 << 20, f),
            written: len,
            flushed: std::time::Instant::now(),
        })
    }

    /// Bytes written so far.
    pub fn len(&self) -> u64 {
        self.written
    }

    /// Whether nothing was written.
    pub fn is_empty(&self) -> bool {
        self.written == 0
    }

    /// Flushes and fsyncs what was written so far (before a checkpoint records the length).
    pub fn sync(&mut self) -> Result<u64, FormatError> {
        self.out.flush().map_err(io_err(&self.partial))?;
        self.out.get_ref().sync_data().map_err(io_err(&self.partial))?;
        Ok(self.written)
    }

    /// Appends bytes (whole records: the periodic flush follows a complete call).
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), FormatError> {
        self.written += bytes.len() as u64;
        self.out.write_all(bytes).map_err(io_err(&self.partial))?;
        if self.flushed.elapsed() >= FLUSH_EVERY {
            self.flushed = std::time::Instant::now();
            self.out.flush().map_err(io_err(&self.partial))?;
        }
        Ok(())
    }

    /// Flushes, fsyncs and renames into place.
    pub fn commit(self) -> Result<(), FormatError> {
        let AtomicFile { path, partial, out, .. } = self;
        let f = out.into_inner().map_err(|e| FormatError::Io { path: partial.clone(), error: e.into_error() })?;
        f.sync_all().map_err(io_err(&partial))?;
        drop(f);
        std::fs::rename(&partial, &path).map_err(io_err(&path))?;
        // The rename itself is durable once the directory is synced.
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
            && let Ok(d) = File::open(dir)
        {
            let _ = d.sync_all();
        }
        Ok(())
    }
}

/// Lets writers such as `csv::Writer` stream into the file; the byte count stays exact.
impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.out.write(buf)?;
        self.written += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

/// Writes a whole file atomically.
pub fn write(path: &Path, bytes: &[u8]) -> Result<(), FormatError> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}
