//! The snapshot format (positions and velocities of all disks at given times) and its reader.
//! Saved states (`final_state.bin`, `collapse_state.bin`) are snapshot files with one frame
//! in double precision, loadable with `particles.placement = "file"`.
//!
//! Layout, all little-endian:
//! - header, 48 bytes: magic `GRANSNAP` (8 bytes); format version u32 = 1; precision u32
//!   (4: f32 records, 8: f64 records); N u64; diameter f64; container u32 (0 circle of radius
//!   `size` centred at the origin, 1 periodic square [0, size)²); run tag u32 (the low 32 bits of
//!   the run's `run_id` in `summary.json`, 0 when the file names no run); size f64.
//! - frames, each 8 + 4·N·precision bytes: time f64, then for each disk x, y, vx, vy.
//!
//! f32 snapshots resolve positions to ~1e-5 d at R = 100, ample for analysis; states are f64.

use crate::error::FormatError;
use crate::io::atomic::AtomicFile;
use std::io::Read;
use std::path::{Path, PathBuf};

const MAGIC: &[u8; 8] = b"GRANSNAP";
const VERSION: u32 = 1;
/// Bytes of the header, before the first frame.
pub const HEADER_LEN: usize = 48;

/// What a snapshot file describes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header {
    /// Bytes per stored number: 4 or 8.
    pub precision: u32,
    /// Number of disks.
    pub n: u64,
    /// Disk diameter.
    pub diameter: f64,
    /// True for the periodic box, false for the circle.
    pub periodic: bool,
    /// Radius of the circle or side of the periodic box.
    pub size: f64,
    /// The writing run's tag ([`crate::record::identity::tag`] of its `run_id`; 0: none).
    pub run_tag: u32,
}

/// One stored time.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Simulated time.
    pub time: f64,
    /// Positions.
    pub x: Vec<[f64; 2]>,
    /// Velocities.
    pub v: Vec<[f64; 2]>,
}

impl Header {
    fn encode(&self) -> [u8; HEADER_LEN] {
        let mut b = [0u8; HEADER_LEN];
        b[0..8].copy_from_slice(MAGIC);
        b[8..12].copy_from_slice(&VERSION.to_le_bytes());
        b[12..16].copy_from_slice(&self.precision.to_le_bytes());
        b[16..24].copy_from_slice(&self.n.to_le_bytes());
        b[24..32].copy_from_slice(&self.diameter.to_le_bytes());
        b[32..36].copy_from_slice(&(self.periodic as u32).to_le_bytes());
        b[36..40].copy_from_slice(&self.run_tag.to_le_bytes());
        b[40..48].copy_from_slice(&self.size.to_le_bytes());
        b
    }

    fn decode(b: &[u8], path: &Path) -> Result<Header, FormatError> {
        let corrupt = |what: String| FormatError::Corrupt { path: path.to_path_buf(), what };
        if b.len() < HEADER_LEN || &b[0..8] != MAGIC {
            return Err(corrupt("not a granclust snapshot file (bad magic)".into()));
        }
        let u32_at = |o: usize| u32::from_le_bytes(b[o..o + 4].try_into().expect("4 bytes"));
        let f64_at = |o: usize| f64::from_le_bytes(b[o..o + 8].try_into().expect("8 bytes"));
        let version = u32_at(8);
        if version != VERSION {
            return Err(corrupt(format!("snapshot format version {version}, this build reads {VERSION}")));
        }
        let precision = u32_at(12);
        if precision != 4 && precision != 8 {
            return Err(corrupt(format!("precision {precision}: must be 4 or 8")));
        }
        let container = u32_at(32);
        if container > 1 {
            return Err(corrupt(format!("container code {container}: must be 0 or 1")));
        }
        let h = Header {
            precision,
            n: u64::from_le_bytes(b[16..24].try_into().expect("8 bytes")),
            diameter: f64_at(24),
            periodic: container == 1,
            size: f64_at(40),
            run_tag: u32_at(36),
        };
        if !(h.diameter > 0.0 && h.size > 0.0 && h.diameter.is_finite() && h.size.is_finite()) || h.n > u32::MAX as u64
        {
            return Err(corrupt("header holds impossible values".into()));
        }
        Ok(h)
    }

    /// Bytes of one frame.
    pub fn frame_len(&self) -> usize {
        8 + 4 * self.n as usize * self.precision as usize
    }
}

/// Writes frames to a snapshot file atomically (visible under its name once finished).
pub struct SnapshotWriter {
    header: Header,
    file: AtomicFile,
    buf: Vec<u8>,
    frames: u64,
}

impl SnapshotWriter {
    /// Starts a file.
    pub fn create(path: &Path, header: Header) -> Result<SnapshotWriter, FormatError> {
        let mut file = AtomicFile::create(path)?;
        file.write_all(&header.encode())?;
        Ok(SnapshotWriter { header, file, buf: Vec::with_capacity(header.frame_len()), frames: 0 })
    }

    /// Reopens the `.partial` snapshot file of an interrupted run at the `len` bytes and
    /// `frames` frames a checkpoint recorded.
    pub fn resume(path: &Path, header: Header, len: u64, frames: u64) -> Result<SnapshotWriter, FormatError> {
        let want = HEADER_LEN as u64 + frames * header.frame_len() as u64;
        if want != len {
            return Err(FormatError::Corrupt {
                path: path.to_path_buf(),
                what: format!("checkpoint records {frames} frames but {len} bytes (expected {want})"),
            });
        }
        let file = AtomicFile::resume(path, len)?;
        Ok(SnapshotWriter { header, file, buf: Vec::with_capacity(header.frame_len()), frames })
    }

    /// Flushes and fsyncs; returns the bytes written so far.
    pub fn sync(&mut self) -> Result<u64, FormatError> {
        self.file.sync()
    }

    /// Appends one frame.
    pub fn push(&mut self, time: f64, x: &[[f64; 2]], v: &[[f64; 2]]) -> Result<(), FormatError> {
        assert_eq!(x.len() as u64, self.header.n, "frame size matches header");
        self.buf.clear();
        self.buf.extend_from_slice(&time.to_le_bytes());
        for (p, u) in x.iter().zip(v) {
            for val in [p[0], p[1], u[0], u[1]] {
                if self.header.precision == 4 {
                    self.buf.extend_from_slice(&(val as f32).to_le_bytes());
                } else {
                    self.buf.extend_from_slice(&val.to_le_bytes());
                }
            }
        }
        self.frames += 1;
        self.file.write_all(&self.buf)
    }

    /// Frames written so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Finishes the file.
    pub fn commit(self) -> Result<(), FormatError> {
        self.file.commit()
    }
}

/// All frames of a snapshot file, and whether a truncated trailing frame was dropped.
#[derive(Debug, Clone)]
pub struct Snapshots {
    /// The header.
    pub header: Header,
    /// Complete frames.
    pub frames: Vec<Frame>,
    /// True if the file ended inside a frame (a crashed writer); that frame is dropped.
    pub truncated: bool,
}

/// Reads a whole snapshot file. A trailing partial frame is dropped and reported, so that the
/// output of an interrupted run stays analysable.
pub fn read(path: &Path) -> Result<Snapshots, FormatError> {
    let mut r = SnapshotReader::open(path)?;
    let mut frames = Vec::with_capacity(r.frames());
    for k in 0..r.frames() {
        frames.push(r.frame(k)?);
    }
    Ok(Snapshots { header: r.header, frames, truncated: r.truncated })
}

/// Frames of a snapshot file read one at a time (a file of any size in the memory of a frame),
/// as stored: each number is the f32 or f64 of the file, widened to f64 exactly.
pub struct SnapshotReader {
    /// The header.
    pub header: Header,
    /// True if the file ends inside a frame (that frame is not offered).
    pub truncated: bool,
    path: PathBuf,
    file: std::io::BufReader<std::fs::File>,
    complete: usize,
    buf: Vec<u8>,
}

impl SnapshotReader {
    /// Opens a snapshot (or state) file and reads its header.
    pub fn open(path: &Path) -> Result<SnapshotReader, FormatError> {
        let io = |error| FormatError::Io { path: path.to_path_buf(), error };
        let f = std::fs::File::open(path).map_err(io)?;
        let len = f.metadata().map_err(io)?.len();
        let mut file = std::io::BufReader::with_capacity(1 << 20, f);
        let mut head = vec![0u8; HEADER_LEN.min(len as usize)];
        file.read_exact(&mut head).map_err(io)?;
        let header = Header::decode(&head, path)?;
        let flen = header.frame_len() as u64;
        let body = len - HEADER_LEN as u64;
        Ok(SnapshotReader {
            header,
            truncated: !body.is_multiple_of(flen),
            path: path.to_path_buf(),
            file,
            complete: (body / flen) as usize,
            buf: vec![0u8; flen as usize],
        })
    }

    /// Complete frames in the file.
    pub fn frames(&self) -> usize {
        self.complete
    }

    /// A format error unless frame `k` is complete in the file.
    fn check_index(&self, k: usize) -> Result<(), FormatError> {
        if k >= self.complete {
            return Err(FormatError::Corrupt {
                path: self.path.clone(),
                what: format!("no frame {k}: it holds {}", self.complete),
            });
        }
        Ok(())
    }

    /// The time of frame `k` (< [`frames`](Self::frames)), reading only its first 8 bytes.
    pub fn time(&mut self, k: usize) -> Result<f64, FormatError> {
        use std::io::{Seek, SeekFrom};
        self.check_index(k)?;
        let path = &self.path;
        let io = |error| FormatError::Io { path: path.clone(), error };
        self.file.seek(SeekFrom::Start(HEADER_LEN as u64 + k as u64 * self.buf.len() as u64)).map_err(io)?;
        let mut b = [0u8; 8];
        self.file.read_exact(&mut b).map_err(io)?;
        Ok(f64::from_le_bytes(b))
    }

    /// Frame `k` (< [`frames`](Self::frames)); non-finite numbers are a format error.
    pub fn frame(&mut self, k: usize) -> Result<Frame, FormatError> {
        use std::io::{Seek, SeekFrom};
        self.check_index(k)?;
        let path = &self.path;
        let flen = self.buf.len() as u64;
        let io = |error| FormatError::Io { path: path.clone(), error };
        self.file.seek(SeekFrom::Start(HEADER_LEN as u64 + k as u64 * flen)).map_err(io)?;
        self.file.read_exact(&mut self.buf).map_err(io)?;
        decode_frame(&self.header, &self.buf, path, k)
    }
}

/// Frame `k` from its bytes (`header.frame_len()` of them); non-finite numbers are a format
/// error.
fn decode_frame(header: &Header, f: &[u8], path: &Path, k: usize) -> Result<Frame, FormatError> {
    let time = f64::from_le_bytes(f[0..8].try_into().expect("8 bytes"));
    let mut vals = f[8..].chunks_exact(header.precision as usize).map(|c| {
        if header.precision == 4 {
            f32::from_le_bytes(c.try_into().expect("4 bytes")) as f64
        } else {
            f64::from_le_bytes(c.try_into().expect("8 bytes"))
        }
    });
    let n = header.n as usize;
    let (mut x, mut v) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for _ in 0..n {
        let mut next = || vals.next().expect("frame length checked");
        x.push([next(), next()]);
        v.push([next(), next()]);
    }
    if !time.is_finite() || x.iter().chain(&v).any(|p| !p[0].is_finite() || !p[1].is_finite()) {
        return Err(FormatError::Corrupt {
            path: path.to_path_buf(),
            what: format!("frame {k} holds non-finite numbers"),
        });
    }
    Ok(Frame { time, x, v })
}

/// A state file's header and its one frame from the file's bytes (a state built into the
/// program); `name` names it in errors.
pub fn state_from_bytes(bytes: &[u8], name: &Path) -> Result<(Header, Frame), FormatError> {
    let corrupt = |what: &str| FormatError::Corrupt { path: name.to_path_buf(), what: what.into() };
    let header = Header::decode(&bytes[..HEADER_LEN.min(bytes.len())], name)?;
    let flen = header.frame_len();
    if header.precision != 8 || bytes.len() != HEADER_LEN + flen {
        return Err(corrupt("not a one-frame double-precision state"));
    }
    Ok((header, decode_frame(&header, &bytes[HEADER_LEN..], name, 0)?))
}

/// Writes a one-frame double-precision state file.
pub fn write_state(path: &Path, header: Header, time: f64, x: &[[f64; 2]], v: &[[f64; 2]]) -> Result<(), FormatError> {
    let mut w = SnapshotWriter::create(path, Header { precision: 8, ..header })?;
    w.push(time, x, v)?;
    w.commit()
}

/// Reads a state file: its header and its last complete frame.
pub fn read_state(path: &Path) -> Result<(Header, Frame), FormatError> {
    let s = read(path)?;
    let corrupt = |what: &str| FormatError::Corrupt { path: PathBuf::from(path), what: what.into() };
    if s.header.precision != 8 {
        return Err(corrupt("a state must be stored in double precision (a snapshot file is not a state)"));
    }
    let frame = s.frames.into_iter().last().ok_or_else(|| corrupt("holds no complete frame"))?;
    Ok((s.header, frame))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_state_reads_the_same_from_its_bytes_as_from_its_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("state.bin");
        let header = Header { n: 3, periodic: false, size: 10.0, diameter: 1.0, precision: 8, run_tag: 7 };
        let x = [[0.5, -1.0], [2.0, 3.25], [-4.0, 0.0]];
        let v = [[0.1, 0.2], [-0.3, 0.4], [1e-9, -5.0]];
        write_state(&path, header, 12.5, &x, &v).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let (h, f) = state_from_bytes(&bytes, &path).unwrap();
        let (h2, f2) = read_state(&path).unwrap();
        assert_eq!((h, f.time, &f.x, &f.v), (h2, f2.time, &f2.x, &f2.v));
        assert_eq!(f.x, x.to_vec());
        for cut in [0, 10, bytes.len() - 1] {
            assert!(state_from_bytes(&bytes[..cut], &path).is_err(), "cut at {cut}");
        }
    }

    #[test]
    fn round_trip_and_truncation() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let path = dir.join("s.bin");
        let h = Header { precision: 8, n: 2, diameter: 1.0, periodic: false, size: 10.0, run_tag: 7 };
        let x = [[1.0, 2.0], [-3.0, 0.5]];
        let v = [[0.1, 0.2], [0.3, -0.4]];
        let mut w = SnapshotWriter::create(&path, h).unwrap();
        w.push(0.0, &x, &v).unwrap();
        w.push(1.5, &x, &v).unwrap();
        w.commit().unwrap();
        let s = read(&path).unwrap();
        assert_eq!(s.header, h);
        assert_eq!(s.frames.len(), 2);
        assert_eq!(s.frames[1].time, 1.5);
        assert_eq!(s.frames[1].x, x.to_vec());
        assert!(!s.truncated);
        // Cut the file inside the second frame: one frame survives, truncation reported.
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 5]).unwrap();
        let s = read(&path).unwrap();
        assert_eq!(s.frames.len(), 1);
        assert!(s.truncated);
        std::fs::write(&path, b"not a snapshot at all, clearly").unwrap();
        assert!(read(&path).unwrap_err().to_string().contains("bad magic"));
    }
}
