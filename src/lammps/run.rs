//! A LAMMPS run of a scene into a run directory: the deck written, `lmp` run, and its output
//! converted into the native formats (`snapshots.bin`, `timeseries.csv`, `summary.json`) so
//! that the analysis, sweeps and the cross-check read both engines the same way.

use super::{deck, parse, runner};
use crate::error::{Result, ResultExt};
use crate::io::{atomic, snapshot};
use crate::progress::Progress;
use crate::run::observers::Checks;
use crate::run::series::{SeriesRow, SeriesWriter};
use crate::run::summary::LammpsInfo;
use crate::run::{Report, Status, Summary};
use crate::scene::{Container, Scene};
use crate::sweep::EngineKind;
use std::path::{Path, PathBuf};

/// How to run LAMMPS.
#[derive(Clone)]
pub struct LammpsRunOptions {
    /// Output directory (deck, LAMMPS's files, the native-format outputs).
    pub out: PathBuf,
    /// The `lmp` binary (see [`runner::find`]).
    pub lmp: PathBuf,
    /// Ranks: through `mpirun -np N` when above 1.
    pub np: Option<u32>,
    /// Stop LAMMPS after this many wall-clock seconds (its partial output is kept).
    pub time_limit: Option<f64>,
    /// Replace an earlier run in `out`.
    pub force: bool,
    /// Draw a progress bar (plain lines in a log).
    pub progress: bool,
    /// Called with the simulated time as LAMMPS advances (a sweep's shared display).
    pub report: Option<Report>,
}

impl LammpsRunOptions {
    /// A run inside a larger job: into `out`, replacing what is there, serial, silent.
    pub fn quiet(out: PathBuf, lmp: PathBuf) -> LammpsRunOptions {
        LammpsRunOptions { out, lmp, np: None, time_limit: None, force: true, progress: false, report: None }
    }
}

/// What a LAMMPS run produced, in native terms.
#[derive(Debug, Clone)]
pub struct LammpsOutcome {
    /// `summary.json` as written.
    pub summary: Summary,
    /// The deck that was run.
    pub deck_dt: f64,
    /// Wall-clock seconds of LAMMPS itself.
    pub wall_seconds: f64,
    /// The largest overlap seen in the series, in d.
    pub max_overlap: f64,
    /// Energy injected by the thermostat over the run.
    pub injected: f64,
    /// Simulated time reached.
    pub simulated_time: f64,
    /// Seconds inside LAMMPS's run loops (no start-up), from log.lammps.
    pub loop_seconds: Option<f64>,
}

/// Checks a rank count given as `flag` (`--np`, `--lmp-np`): 1 to 4096 ranks.
pub fn check_ranks(flag: &str, np: Option<u32>) -> Result<()> {
    if let Some(n) = np
        && !(1..=4096).contains(&n)
    {
        crate::fail!("{flag} = {n}: allowed: 1 to 4096 MPI ranks");
    }
    Ok(())
}

/// Writes the deck (`in.granclust`, `data.granclust`) into `dir`; returns it.
pub fn write_deck(scene: &Scene, dir: &Path) -> Result<deck::Deck> {
    let d = deck::build(scene).map_err(|e| crate::err!("{e}"))?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    atomic::write(&dir.join("in.granclust"), d.input.as_bytes())?;
    atomic::write(&dir.join("data.granclust"), d.data.as_bytes())?;
    Ok(d)
}

/// Writes the deck, runs LAMMPS, converts its output into `snapshots.bin`, `timeseries.csv`
/// and `summary.json` in `a.out`. On failure the partial output is still converted, then the
/// error is returned.
pub fn run_lammps(scene: &Scene, a: &LammpsRunOptions) -> Result<LammpsOutcome> {
    let dir = &a.out;
    if dir.join(crate::run::summary::FILE).exists() && !a.force {
        crate::fail!(
            "{} already holds a run (summary.json); choose another --out or pass --force to replace it",
            dir.display()
        );
    }
    check_ranks("--np", a.np)?;
    let ranks = a.np.unwrap_or(1).max(1);
    runner::catch_interrupts();
    let d = write_deck(scene, dir)?;
    let total = d.warmup_steps + d.production_steps;
    let pb = if a.progress { Progress::new("LAMMPS", "steps", total.max(1) as f64) } else { Progress::hidden() };
    let result = runner::run(&a.lmp, dir, a.np, a.time_limit, |step| {
        let step = step.min(total);
        pb.set(step as f64, String::new);
        if let Some(r) = &a.report {
            r(step as f64 * d.dt);
        }
    });
    pb.finish();
    let converted = convert(scene, &d, dir)?;
    let mut summary = Summary::new(
        EngineKind::Lammps,
        scene,
        if result.is_ok() { Status::Completed } else { Status::Failed },
        result.as_ref().err().map(|e| e.to_string()),
    );
    let loop_seconds = runner::loop_seconds(dir);
    summary.lammps = Some(LammpsInfo {
        binary: a.lmp.display().to_string(),
        kn: d.contact.kn,
        gamma_n: d.contact.gamma_n,
        contact_time: d.contact.contact_time,
        dt: d.dt,
        steps: total,
        typical_overlap_over_d: d.contact.typical_overlap,
        thermostat_layer: d.thermostat && !d.exact_wall,
        loop_seconds,
        warnings: d.warnings.clone(),
        ranks,
        core_ns_per_atom_step: loop_seconds
            .map(|s| 1e9 * s * ranks as f64 / (total.max(1) as f64 * scene.particles.n as f64)),
    });
    summary.simulated_time = converted.simulated_time;
    summary.snapshots_written = converted.frames;
    summary.snapshots_truncated = converted.truncated;
    summary.energy_injected = converted.injected;
    summary.checks = Some(Checks { max_overlap_over_d: converted.max_overlap, ..Checks::default() });
    summary.set_wall_clock(result.as_ref().copied().unwrap_or(f64::NAN));
    summary.write(dir)?;
    let wall_seconds = result?;
    Ok(LammpsOutcome {
        summary,
        deck_dt: d.dt,
        wall_seconds,
        max_overlap: converted.max_overlap,
        injected: converted.injected,
        simulated_time: converted.simulated_time,
        loop_seconds,
    })
}

/// What the conversion of LAMMPS's files found.
struct Converted {
    frames: u64,
    truncated: bool,
    max_overlap: f64,
    injected: f64,
    simulated_time: f64,
}

/// Converts whatever LAMMPS wrote (series and dump) into the native formats.
fn convert(scene: &Scene, d: &deck::Deck, dir: &Path) -> Result<Converted> {
    let series_path = dir.join("series.granclust.txt");
    let rows = if series_path.exists() { parse::read_series(&series_path)? } else { vec![] };
    let dump_path = dir.join("dump.granclust.txt");
    let (frames, truncated) = if dump_path.exists() { parse::read_dump(&dump_path)? } else { (vec![], false) };
    let (periodic, size) = match scene.container {
        Container::Circle { radius } => (false, radius),
        Container::Periodic { side } => (true, side),
    };
    let header = snapshot::Header {
        precision: 4,
        n: scene.particles.n as u64,
        diameter: scene.particles.diameter,
        periodic,
        size,
    };
    let mut w = snapshot::SnapshotWriter::create(&dir.join(crate::run::observers::SNAPSHOTS_FILE), header)?;
    for f in &frames {
        w.push(f.step as f64 * d.dt, &f.x, &f.v)?;
    }
    let nframes = w.frames();
    w.commit()?;
    let mut series = SeriesWriter::create(&dir.join(crate::run::series::FILE))?;
    let ke0 = rows.first().map_or(0.0, |r| r.kinetic_energy);
    let mut max_overlap: f64 = 0.0;
    for r in &rows {
        // No collision counts in a soft-disk run; the dissipated energy follows from the budget.
        series.push(&SeriesRow {
            time: r.time,
            com_x: r.com[0],
            com_y: r.com[1],
            kinetic_energy: r.kinetic_energy,
            collisions: 0,
            wall_hits: 0,
            cell_crossings: 0,
            energy_injected: r.injected,
            energy_dissipated: r.injected - (r.kinetic_energy - ke0),
        })?;
        if r.min_distance < 1e19 {
            max_overlap = max_overlap.max(scene.particles.diameter - r.min_distance);
        }
    }
    series.commit()?;
    Ok(Converted {
        frames: nframes,
        truncated,
        max_overlap,
        injected: rows.last().map_or(0.0, |r| r.injected),
        simulated_time: rows.last().map_or(0.0, |r| r.time),
    })
}
