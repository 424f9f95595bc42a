//! `granclust export`: a run directory's snapshots as extended XYZ, a LAMMPS text dump or GSD.

use super::EXIT_OK;
use anyhow::Result;
use granclust::io::export::{Format, FrameRange, export};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// A run directory (native or LAMMPS) holding snapshots.bin.
    dir: PathBuf,
    /// extxyz (ASE, OVITO), lammps-dump (LAMMPS text dump with radius) or gsd (HOOMD schema:
    /// gsd.hoomd, freud, OVITO).
    #[arg(long)]
    format: String,
    /// Frames: K, or a:b:step as a Python slice (default: all).
    #[arg(long)]
    frames: Option<String>,
    /// Output file (default: DIR/trajectory.extxyz, DIR/trajectory.lammpstrj or DIR/trajectory.gsd).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: ExportArgs) -> Result<u8> {
    let format = Format::parse(&a.format)?;
    let range = a.frames.as_deref().map(FrameRange::parse).transpose()?.unwrap_or(FrameRange::ALL);
    // A run in progress, unfinished, damaged or mixed is refused as `analyze` refuses it.
    let snapshots = granclust::record::RunDir::verified_snapshots(&a.dir)?;
    let out = a.out.clone().unwrap_or_else(|| a.dir.join(format.default_name()));
    let out_dir = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    let _lock = granclust::io::lock::DirLock::acquire(out_dir, "export", false)?;
    let bar = std::cell::OnceCell::new();
    let e = export(&snapshots, &out, format, range, |done, total| {
        bar.get_or_init(|| granclust::progress::Progress::new("granclust export", "frames", total as f64))
            .set(done as f64, String::new)
    })?;
    if let Some(b) = bar.get() {
        b.finish();
    }
    if e.source_truncated {
        eprintln!(
            "granclust export: note: snapshots.bin ends inside a frame (a killed writer); that frame is left out"
        );
    }
    eprintln!("granclust export: {} frames, {:.1} MB into {}", e.frames, e.bytes as f64 / 1e6, out.display());
    Ok(EXIT_OK)
}
