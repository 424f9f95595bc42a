//! Trajectories out: a run's `snapshots.bin` streamed, one frame at a time, to extended XYZ
//! (ASE, OVITO), a LAMMPS text dump (LAMMPS, OVITO, ASE) or GSD (`gsd.hoomd`, freud, OVITO,
//! HOOMD-blue; [`super::gsd`]), so native and LAMMPS trajectories open in the same tools.
//! In the text formats every number is written in its shortest round-trip form at the file's
//! own precision (f32 snapshots as f32, f64 states as f64): reading the text back gives the
//! stored values bit for bit, so the text adds no round-off.

use super::atomic::AtomicFile;
use super::gsd::GsdWriter;
use super::snapshot::{Frame, Header, SnapshotReader};
use crate::error::Result;
use std::io::Write;
use std::path::Path;

/// A trajectory format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Extended XYZ: `Lattice`, `Origin`, `Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1`,
    /// `Time`, `pbc`; the species `X` (ASE's dummy atom: ASE accepts only chemical symbols,
    /// OVITO any name).
    ExtXyz,
    /// LAMMPS text dump: `ITEM: TIME`, `ITEM: TIMESTEP`, `ITEM: NUMBER OF ATOMS`,
    /// `ITEM: BOX BOUNDS`, `ITEM: ATOMS id type x y z vx vy vz radius` (all of type 1: LAMMPS's
    /// own `read_dump` needs the type column to add atoms; `radius` as `atom_style sphere`
    /// and `pair gran` dumps carry it, which OVITO draws disks by).
    LammpsDump,
    /// GSD, HOOMD schema ([`super::gsd`]): positions and velocities as f32 in the centred box.
    Gsd,
}

impl Format {
    /// Parses `--format`.
    pub fn parse(s: &str) -> Result<Format> {
        match s {
            "extxyz" => Ok(Format::ExtXyz),
            "lammps-dump" => Ok(Format::LammpsDump),
            "gsd" => Ok(Format::Gsd),
            _ => crate::fail!("{} = {s:?}: allowed: extxyz, lammps-dump or gsd", crate::error::opt("format")),
        }
    }

    /// The default file name in the run directory.
    pub fn default_name(&self) -> &'static str {
        match self {
            Format::ExtXyz => "trajectory.extxyz",
            Format::LammpsDump => "trajectory.lammpstrj",
            Format::Gsd => "trajectory.gsd",
        }
    }
}

/// Frames chosen by `a:b:step` (Python's slice: from a, before b, every step-th; each part
/// may be empty) or a single index K.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    /// First frame.
    pub start: usize,
    /// One past the last frame (`None`: to the end).
    pub end: Option<usize>,
    /// Stride ≥ 1.
    pub step: usize,
}

impl FrameRange {
    /// Every frame.
    pub const ALL: FrameRange = FrameRange { start: 0, end: None, step: 1 };

    /// Parses `--frames`.
    pub fn parse(s: &str) -> Result<FrameRange> {
        let bad = |why: &str| {
            crate::err!(
                "{} = {s:?}: {why}; allowed: K, or a:b:step with a < b and step ≥ 1 (parts may be empty, e.g. ::10)",
                crate::error::opt("frames")
            )
        };
        let num = |t: &str| -> Result<Option<usize>> {
            let t = t.trim();
            if t.is_empty() {
                Ok(None)
            } else {
                t.parse::<usize>().map(Some).map_err(|_| bad(&format!("`{t}` is not a whole number")))
            }
        };
        let parts: Vec<&str> = s.split(':').collect();
        let r = match parts.as_slice() {
            [k] => {
                let k = num(k)?.ok_or_else(|| bad("empty"))?;
                FrameRange { start: k, end: Some(k + 1), step: 1 }
            }
            [a, b] => FrameRange { start: num(a)?.unwrap_or(0), end: num(b)?, step: 1 },
            [a, b, c] => FrameRange { start: num(a)?.unwrap_or(0), end: num(b)?, step: num(c)?.unwrap_or(1) },
            _ => return Err(bad("more than two colons")),
        };
        if r.step == 0 {
            return Err(bad("step 0"));
        }
        if r.end.is_some_and(|e| e <= r.start) {
            return Err(bad("an empty range"));
        }
        Ok(r)
    }

    /// The chosen indices among `frames` frames; an error when none is there.
    pub fn indices(&self, frames: usize) -> Result<Vec<usize>> {
        let end = self.end.unwrap_or(frames).min(frames);
        let ix: Vec<usize> = (self.start..end).step_by(self.step).collect();
        if ix.is_empty() {
            crate::fail!(
                "{} {}:{}:{} selects no frame: the file holds {frames} (0 to {})",
                crate::error::opt("frames"),
                self.start,
                self.end.map_or(String::new(), |e| e.to_string()),
                self.step,
                frames.saturating_sub(1)
            );
        }
        Ok(ix)
    }
}

/// A number at the file's precision, shortest round-trip.
fn num(v: f64, precision: u32) -> String {
    if precision == 4 { format!("{}", v as f32) } else { format!("{v}") }
}

/// Writes one frame in `format`.
fn write_frame(out: &mut impl Write, format: Format, h: &Header, f: &Frame, index: usize) -> std::io::Result<()> {
    let p = h.precision;
    let d = h.diameter;
    // The box: the periodic square [0, L)², or the square that holds the circle, one diameter thick.
    let (lo, hi) = if h.periodic { (0.0, h.size) } else { (-h.size, h.size) };
    match format {
        Format::ExtXyz => {
            let side = hi - lo;
            writeln!(out, "{}", h.n)?;
            writeln!(
                out,
                "Lattice=\"{side} 0 0 0 {side} 0 0 0 {d}\" Origin=\"{lo} {lo} {}\" Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 Time={} Frame={index} pbc=\"{}\"",
                -d / 2.0,
                f.time,
                if h.periodic { "T T F" } else { "F F F" }
            )?;
            let r = d / 2.0;
            for (x, v) in f.x.iter().zip(&f.v) {
                writeln!(out, "X {} {} 0 {} {} 0 {r}", num(x[0], p), num(x[1], p), num(v[0], p), num(v[1], p))?;
            }
        }
        Format::LammpsDump => {
            writeln!(out, "ITEM: TIME\n{}", f.time)?;
            writeln!(out, "ITEM: TIMESTEP\n{index}")?;
            writeln!(out, "ITEM: NUMBER OF ATOMS\n{}", h.n)?;
            let b = if h.periodic { "pp pp ff" } else { "ff ff ff" };
            writeln!(out, "ITEM: BOX BOUNDS {b}\n{lo} {hi}\n{lo} {hi}\n{} {}", -d / 2.0, d / 2.0)?;
            writeln!(out, "ITEM: ATOMS id type x y z vx vy vz radius")?;
            let r = d / 2.0;
            for (i, (x, v)) in f.x.iter().zip(&f.v).enumerate() {
                let (x0, x1, v0, v1) = (num(x[0], p), num(x[1], p), num(v[0], p), num(v[1], p));
                writeln!(out, "{} 1 {x0} {x1} 0 {v0} {v1} 0 {r}", i + 1)?;
            }
        }
        // (GSD is binary with an index ahead of the data: `export` writes it with a GsdWriter.)
        Format::Gsd => {}
    }
    Ok(())
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Exported {
    /// Frames written.
    pub frames: usize,
    /// Bytes written.
    pub bytes: u64,
    /// The snapshot file ended inside a frame (that frame is left out).
    pub source_truncated: bool,
}

/// Streams the chosen frames of the snapshot file `snapshots` to `out` (written atomically);
/// `progress` gets (frames done, frames chosen).
pub fn export(
    snapshots: &Path,
    out: &Path,
    format: Format,
    range: FrameRange,
    mut progress: impl FnMut(usize, usize),
) -> Result<Exported> {
    let mut r = SnapshotReader::open(snapshots)?;
    let ix = range.indices(r.frames())?;
    let mut f = AtomicFile::create(out)?;
    let header = r.header;
    let io = |e: std::io::Error| crate::err!("{}: {e}", out.display());
    let gsd = match format {
        Format::Gsd => Some(GsdWriter::start(&mut f, &header, ix.len()).map_err(io)?),
        _ => None,
    };
    for (done, &k) in ix.iter().enumerate() {
        let frame = r.frame(k)?;
        match &gsd {
            Some(g) => g.frame(&mut f, &frame, k, done == 0).map_err(io)?,
            None => write_frame(&mut f, format, &header, &frame, k).map_err(io)?,
        }
        progress(done + 1, ix.len());
    }
    let bytes = f.len();
    f.commit()?;
    Ok(Exported { frames: ix.len(), bytes, source_truncated: r.truncated })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges_are_python_slices() {
        assert_eq!(FrameRange::parse("::10").unwrap().indices(35).unwrap(), vec![0, 10, 20, 30]);
        assert_eq!(FrameRange::parse("5:8").unwrap().indices(100).unwrap(), vec![5, 6, 7]);
        assert_eq!(FrameRange::parse("7").unwrap().indices(10).unwrap(), vec![7]);
        assert_eq!(FrameRange::parse("2:").unwrap().indices(4).unwrap(), vec![2, 3]);
        assert_eq!(FrameRange::parse("0:1000").unwrap().indices(3).unwrap(), vec![0, 1, 2]);
        for bad in ["a:b", "1:2:0", "5:5", "1:2:3:4", ""] {
            let e = FrameRange::parse(bad).unwrap_err().to_string();
            assert!(e.starts_with(&format!("--frames = {bad:?}")), "{e}");
        }
        let e = FrameRange::parse("50:").unwrap().indices(10).unwrap_err().to_string();
        assert_eq!(e, "--frames 50::1 selects no frame: the file holds 10 (0 to 9)");
    }

    #[test]
    fn f32_numbers_print_in_their_shortest_round_trip_form() {
        for v in [0.1f32, -97.123_45, 1e-7, 3.402_823_5e38, 99.999_99] {
            let t = num(v as f64, 4);
            assert_eq!(t.parse::<f32>().unwrap().to_bits(), v.to_bits(), "{t}");
        }
        let w = 0.1f64 + 0.2;
        assert_eq!(num(w, 8).parse::<f64>().unwrap().to_bits(), w.to_bits());
    }
}
