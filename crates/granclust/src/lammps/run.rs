//! A LAMMPS run of a scene into a run directory: the deck written, `lmp` run, and its output
//! converted into the native formats (`snapshots.bin`, `timeseries.csv`, `summary.json`) so
//! that the analysis, sweeps and the cross-check read both engines the same way. A stopped or
//! killed run continues from LAMMPS's restart files (`--resume`, see [`super::segments`]).

use super::segments::{self, SegmentLog, SegmentRecord};
use super::{deck, runner};
use crate::error::{LammpsError, Result, ResultExt};
use crate::io::{atomic, snapshot};
use crate::progress::Progress;
use crate::record::EngineKind;
use crate::record::series::SeriesRow;
use crate::record::summary::Checks;
use crate::record::summary::LammpsInfo;
use crate::record::{Status, Summary};
use crate::run::Report;
use crate::run::series::SeriesWriter;
use crate::scene::{Container, Scene};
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
    /// Simulated time between restart files (`None`: a twentieth of the run; 0: only on a
    /// stop).
    pub checkpoint_interval: Option<f64>,
    /// Continue the interrupted run in `out` from its newest complete restart file.
    pub resume: bool,
    /// The planner's prediction of the run's wall-clock seconds, recorded in `summary.json`
    /// (`plan::predict_run_seconds`; the caller above the planner passes it in).
    pub predicted_wall_clock_seconds: Option<f64>,
    /// How a fresh run is priced before it starts (`Inside` for a run of a larger job; the
    /// command line's is a limit of [`crate::cost::DEFAULT_MAX_HOURS`]).
    pub pricing: crate::cost::Pricing,
}

impl LammpsRunOptions {
    /// The same options, recording the planner's prediction of the run's wall-clock seconds.
    pub fn with_predicted_seconds(mut self, seconds: Option<f64>) -> LammpsRunOptions {
        self.predicted_wall_clock_seconds = seconds;
        self
    }

    /// A run inside a larger job: into `out`, replacing what is there, serial, silent.
    pub fn quiet(out: PathBuf, lmp: PathBuf) -> LammpsRunOptions {
        LammpsRunOptions {
            out,
            lmp,
            np: None,
            time_limit: None,
            force: true,
            progress: false,
            report: None,
            checkpoint_interval: None,
            resume: false,
            predicted_wall_clock_seconds: None,
            pricing: crate::cost::Pricing::Inside,
        }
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
    write_segment_deck(scene, dir, &deck::Segment::FRESH)
}

/// Writes the input script of a segment (and, for segment 0, the data file) into `dir`.
fn write_segment_deck(scene: &Scene, dir: &Path, seg: &deck::Segment) -> Result<deck::Deck> {
    let d = deck::build_segment(scene, seg).map_err(|e| crate::err!("{e}"))?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    atomic::write(&dir.join(seg.input()), d.input.as_bytes())?;
    if seg.index == 0 {
        atomic::write(&dir.join("data.granclust"), d.data.as_bytes())?;
    }
    Ok(d)
}

/// Whether `dir` holds an interrupted LAMMPS run that can continue: a segment record, no
/// summary, and a complete restart file.
pub fn can_resume(dir: &Path) -> bool {
    !dir.join(crate::record::summary::FILE).exists()
        && SegmentLog::read(dir).and_then(|l| l.newest_complete_restart(dir)).is_ok_and(|s| s.is_some())
}

/// The segment record of this run: a fresh one (after refusing to overwrite a run without
/// `force`), or the interrupted run's with a new segment that continues from its newest
/// complete restart file.
fn segments_for(scene: &Scene, a: &LammpsRunOptions) -> Result<SegmentLog> {
    let dir = &a.out;
    let finished = dir.join(crate::record::summary::FILE).exists();
    if a.resume {
        if finished {
            crate::fail!("{} holds a finished LAMMPS run (summary.json): nothing to resume", dir.display());
        }
        let mut log = SegmentLog::read(dir)?;
        if let Some(k) = crate::record::checkpoint::first_difference(&log.scene, scene) {
            crate::fail!(
                "{}: the interrupted run is of another scene (scene key `{k}`); resume without a scene or {}, or start afresh with {}",
                dir.display(),
                crate::error::opt("set"),
                crate::error::switch("force")
            );
        }
        let Some(step) = log.newest_complete_restart(dir)? else {
            crate::fail!(
                "{}: no complete LAMMPS restart file (restart.granclust.STEP) to continue from; start afresh with {}",
                dir.display(),
                crate::error::switch("force")
            );
        };
        // Restart files after it are half-written or from a future that is redone.
        segments::remove_restarts(dir, Some(step));
        let index = log.segments.last().map_or(0, |s| s.index) + 1;
        log.segments.push(SegmentRecord { index, restart_step: step, wall_seconds: 0.0 });
        return Ok(log);
    }
    refuse_occupied(dir, a.force)?;
    segments::clear(dir);
    // The run it replaces is no longer finished (readers see an unfinished directory).
    let _ = std::fs::remove_file(dir.join(crate::record::summary::FILE));
    Ok(SegmentLog::fresh(scene))
}

/// Refuses a fresh run into a directory that holds a finished or an interrupted LAMMPS run,
/// unless `force`. Checked before the price (the more specific reason comes first) and again
/// under the directory's lock.
fn refuse_occupied(dir: &std::path::Path, force: bool) -> Result<()> {
    if force {
        return Ok(());
    }
    let finished = dir.join(crate::record::summary::FILE).exists();
    if finished {
        crate::fail!(
            "{} already holds a run (summary.json); choose another {} or pass {} to replace it",
            dir.display(),
            crate::error::opt("out"),
            crate::error::switch("force")
        );
    }
    if dir.join(segments::FILE).exists() {
        crate::fail!(
            "{} holds an interrupted LAMMPS run ({}, no summary.json): continue it with {}, or pass {} to start afresh",
            dir.display(),
            segments::FILE,
            crate::error::resume_lammps_hint(&dir.display().to_string()),
            crate::error::switch("force")
        );
    }
    Ok(())
}

/// A LAMMPS run's price: its predicted seconds and what would make it cheaper.
pub fn price(scene: &Scene, ranks: u32, seconds: Option<f64>) -> crate::cost::Price {
    crate::cost::Price {
        job: "lammps-run".into(),
        what: format!(
            "N = {}, {} time units at kn = {:e} on {ranks} rank{}",
            scene.particles.n,
            scene.run.warmup + scene.run.production,
            scene.lammps.kn,
            if ranks == 1 { "" } else { "s" }
        ),
        seconds,
        cheaper: "shorten the scene key run.production, lower lammps.kn (its cost grows as √kn; the model errors say what it costs in accuracy), run it on more ranks (np), or use the native engine".into(),
    }
}

/// Writes the deck, runs LAMMPS, converts its output into `snapshots.bin`, `timeseries.csv`
/// and `summary.json` in `a.out`. On failure the partial output is still converted, then the
/// error is returned. A run stopped by a signal or the time limit, or killed, writes no
/// summary when a restart file lets it continue: `--resume` (`a.resume`) does.
pub fn run_lammps(scene: &Scene, a: &LammpsRunOptions) -> Result<LammpsOutcome> {
    let dir = &a.out;
    check_ranks(&crate::error::opt("np"), a.np)?;
    let ranks = a.np.unwrap_or(1).max(1);
    if !a.resume {
        refuse_occupied(dir, a.force)?;
        price(scene, ranks, a.predicted_wall_clock_seconds).apply(a.pricing)?;
    }
    let mut lock = crate::io::lock::DirLock::acquire_run(dir, "lammps-run", a.force, None)?;
    let mut log = segments_for(scene, a)?;
    lock.announce();
    runner::catch_interrupts();
    let rec = *log.segments.last().expect("a segment");
    let seg =
        deck::Segment { index: rec.index, restart_step: rec.restart_step, checkpoint_interval: a.checkpoint_interval };
    let d = write_segment_deck(scene, dir, &seg)?;
    log.write(dir)?;
    let total = d.warmup_steps + d.production_steps;
    let pb = if a.progress { Progress::new("LAMMPS", "steps", total.max(1) as f64) } else { Progress::hidden() };
    pb.set(rec.restart_step as f64, String::new);
    let (input, lammps_log) = (seg.input(), seg.log());
    let inv =
        runner::Invocation { input: &input, log: &lammps_log, np: a.np, time_limit: a.time_limit, stoppable: true };
    let started = std::time::Instant::now();
    let result = runner::run_input(&a.lmp, dir, &inv, |step| {
        let step = step.min(total);
        pb.set(step as f64, String::new);
        if let Some(r) = &a.report {
            r(step as f64 * d.dt);
        }
        // At every thermo line and every 2 s: the newest two restart files are enough.
        segments::prune_restarts(dir, 2);
    })
    .map(|(s, _)| s);
    pb.finish();
    log.segments.last_mut().expect("a segment").wall_seconds = started.elapsed().as_secs_f64();
    log.write(dir)?;
    let converted = convert(scene, &d, dir, &log, ranks)?;
    let stopped = matches!(result, Err(LammpsError::Interrupted { .. } | LammpsError::TimeLimit { .. }));
    if stopped && let Some(step) = log.newest_complete_restart(dir)? {
        segments::prune_restarts(dir, 2);
        let restart_time = step as f64 * d.dt;
        match result.expect_err("stopped") {
            LammpsError::Interrupted { .. } => {
                return Err(crate::error::Error::LammpsInterrupted {
                    time: converted.simulated_time,
                    restart_time,
                    dir: dir.display().to_string(),
                });
            }
            e => crate::fail!(
                "{e}. {} holds the output up to t = {} (restart file at t = {restart_time}); continue it with {}",
                dir.display(),
                converted.simulated_time,
                crate::error::resume_lammps_hint(&dir.display().to_string())
            ),
        }
    }
    let mut summary = Summary::new(
        EngineKind::Lammps,
        scene,
        if result.is_ok() { Status::Completed } else { Status::Failed },
        result.as_ref().err().map(|e| e.to_string()),
    );
    summary.predicted_wall_clock_seconds = a.predicted_wall_clock_seconds;
    let (info, loop_seconds) = lammps_info(scene, a, &d, &log, &seg, ranks, total);
    summary.lammps = Some(info);
    summary.simulated_time = converted.simulated_time;
    summary.snapshots_written = converted.frames;
    summary.snapshots_truncated = converted.truncated;
    summary.energy_injected = converted.injected;
    summary.checks = Some(Checks { max_overlap_over_d: converted.max_overlap, ..Checks::default() });
    summary.set_wall_clock(if result.is_ok() { log.wall_seconds() } else { f64::NAN });
    summary.seal(dir, ranks)?;
    summary.write(dir)?;
    crate::record::readme::write_run_readme(dir, &summary)?;
    let wall_seconds = result?;
    // A finished run needs no restart files (a few MB each at large N).
    segments::remove_restarts(dir, None);
    Ok(LammpsOutcome {
        summary,
        deck_dt: d.dt,
        wall_seconds: if log.segments.len() > 1 { log.wall_seconds() } else { wall_seconds },
        max_overlap: converted.max_overlap,
        injected: converted.injected,
        simulated_time: converted.simulated_time,
        loop_seconds,
    })
}

/// What LAMMPS was asked to do and what it cost (`summary.json`'s `lammps`), and the seconds of
/// its run loops over all segments (steps a continuation redid count too).
fn lammps_info(
    scene: &Scene,
    a: &LammpsRunOptions,
    d: &deck::Deck,
    log: &SegmentLog,
    seg: &deck::Segment,
    ranks: u32,
    total: u64,
) -> (LammpsInfo, Option<f64>) {
    let dir = &a.out;
    let per_segment: Vec<Option<(f64, u64)>> =
        log.segments.iter().map(|s| runner::loop_seconds(dir, &segments::segment_of(s).log())).collect();
    let last_loop = per_segment.last().copied().flatten().map(|l| l.0);
    let loops = per_segment.into_iter().flatten().reduce(|a, b| (a.0 + b.0, a.1 + b.1));
    let loop_seconds = loops.map(|l| l.0);
    let info = LammpsInfo {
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
        core_ns_per_atom_step: loops
            .map(|(s, k)| 1e9 * s * ranks as f64 / (k.max(1) as f64 * scene.particles.n as f64)),
        segments: log.segments.len() as u32,
        exact_wall: d
            .exact_wall
            .then(|| crate::record::summary::ExactWallStats::read(&dir.join(seg.file("wall"))))
            .flatten()
            .map(|w| {
                let deps = crate::record::summary::read_departures(&dir.join(seg.file("wall_departures")));
                let mut w = w
                    .with_departures(&deps, d.wall_temperature, scene.particles.mass)
                    .with_realized_temperature(d.wall_temperature);
                w.python_share_of_loop = w.python_seconds.zip(last_loop).map(|(p, l)| p / l);
                w
            }),
    };
    (info, loop_seconds)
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
fn convert(scene: &Scene, d: &deck::Deck, dir: &Path, log: &SegmentLog, ranks: u32) -> Result<Converted> {
    let rows = log.series(dir)?;
    let (frames, truncated) = log.frames(dir)?;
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
        run_tag: crate::record::identity::tag(&crate::record::identity::run_id(EngineKind::Lammps, ranks, scene)),
    };
    let mut w = snapshot::SnapshotWriter::create(&dir.join(crate::record::identity::SNAPSHOTS_FILE), header)?;
    for f in &frames {
        w.push(f.step as f64 * d.dt, &f.x, &f.v)?;
    }
    let nframes = w.frames();
    w.commit()?;
    let mut series = SeriesWriter::create(&dir.join(crate::record::series::FILE))?;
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
