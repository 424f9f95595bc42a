//! A native run of a scene into a run directory: the engine built from the scene, the
//! standard observers, checkpoints, the final state, `summary.json`, and the analysis.

use super::observers::{CheckObserver, CheckpointTrigger, ProgressObserver, SnapshotObserver};
use super::precision::{PrecisionObserver, predicted_core};
use super::series::SeriesObserver;
use super::{Report, Run};
use crate::edmd::{self, Engine};
use crate::error::{EngineError, Error, Result, ResultExt};
use crate::io::lock::DirLock;
use crate::io::snapshot;
use crate::observe::analysis::Analysis;
use crate::record::EngineKind;
use crate::record::{RunCheckpoint, Status, Summary, checkpoint};
use crate::scene::{Container, Neighbours, Scene, SceneSource};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Wall-clock seconds between checkpoints unless asked otherwise.
pub const DEFAULT_CHECKPOINT_INTERVAL: f64 = 300.0;

/// Checkpoints of a run: where its scene came from (written into them), how often, and
/// whether to continue from the one in the output directory.
pub struct Checkpointing {
    /// The scene's source, recorded in every checkpoint.
    pub source: SceneSource,
    /// Wall-clock seconds between checkpoints (0: only on SIGINT/SIGTERM).
    pub interval: f64,
    /// Continue from this checkpoint (read from `out/checkpoint.bin`).
    pub resume: Option<RunCheckpoint>,
    /// Stop as if interrupted at the first time-series row at or after this simulated time.
    pub stop_at: Option<f64>,
}

impl Checkpointing {
    /// Checkpoints every [`DEFAULT_CHECKPOINT_INTERVAL`] seconds and on a signal.
    pub fn every_default(source: SceneSource) -> Checkpointing {
        Checkpointing { source, interval: DEFAULT_CHECKPOINT_INTERVAL, resume: None, stop_at: None }
    }
}

/// What [`run_scene`] needs besides the scene.
pub struct RunOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Replace an earlier run there.
    pub force: bool,
    /// Check the invariants at every time-series row (else every `engine.check_interval`).
    pub check: bool,
    /// Analyse the run at the end (a circle with snapshots).
    pub analyze: bool,
    /// Show progress on stderr (a bar, or plain lines in a log).
    pub progress: bool,
    /// Called with the simulated time at every time-series row (a sweep's shared display).
    pub report: Option<Report>,
    /// Checkpoints and signal handling; `None` runs without them.
    pub checkpoints: Option<Checkpointing>,
    /// The planner's prediction of the run's wall-clock seconds, recorded in `summary.json`
    /// (`plan::predict_run_seconds`; the caller above the planner passes it in).
    pub predicted_wall_clock_seconds: Option<f64>,
    /// How a fresh run is priced before it starts (`Inside` for a run of a larger job; the
    /// command line's is a limit of [`crate::cost::DEFAULT_MAX_HOURS`]).
    pub pricing: crate::cost::Pricing,
}

impl RunOptions {
    /// The same options, recording the planner's prediction of the run's wall-clock seconds.
    pub fn with_predicted_seconds(mut self, seconds: Option<f64>) -> RunOptions {
        self.predicted_wall_clock_seconds = seconds;
        self
    }

    /// A run into `out` with the analysis, quiet, without checkpoints, refusing to overwrite.
    pub fn new(out: impl Into<PathBuf>) -> RunOptions {
        RunOptions {
            out: out.into(),
            force: false,
            check: false,
            analyze: true,
            progress: false,
            report: None,
            checkpoints: None,
            predicted_wall_clock_seconds: None,
            pricing: crate::cost::Pricing::Inside,
        }
    }

    /// A run inside a larger job (sweep, study): into `out`, replacing what is there, no
    /// analysis, silent (the caller reports through `report`).
    pub fn quiet(out: PathBuf, report: Option<Report>, checkpoints: Option<Checkpointing>) -> RunOptions {
        RunOptions {
            out,
            force: true,
            check: false,
            analyze: false,
            progress: false,
            report,
            checkpoints,
            predicted_wall_clock_seconds: None,
            pricing: crate::cost::Pricing::Inside,
        }
    }
}

/// What a finished run produced.
pub struct RunReport {
    /// `summary.json` as written.
    pub summary: Summary,
    /// The analysis, when the run was analysed.
    pub analysis: Option<Analysis>,
    /// Why the analysis was skipped, when it was asked for and failed.
    pub analysis_error: Option<String>,
    /// Wall-clock seconds of the simulation (over all sessions).
    pub wall_seconds: f64,
}

/// The snapshot-file header of a scene at `precision` bytes per number (4 snapshots, 8 states).
pub fn snapshot_header(s: &Scene, precision: u32) -> snapshot::Header {
    let (periodic, size) = match s.container {
        Container::Circle { radius } => (false, radius),
        Container::Periodic { side } => (true, side),
    };
    let run_tag = crate::record::identity::tag(&crate::record::identity::run_id(EngineKind::Native, 1, s));
    snapshot::Header { precision, n: s.particles.n as u64, diameter: s.particles.diameter, periodic, size, run_tag }
}

/// A native run's price: its predicted seconds and what would make it cheaper.
pub fn price(scene: &Scene, seconds: Option<f64>) -> crate::cost::Price {
    crate::cost::Price {
        job: "run".into(),
        what: format!("N = {}, {} time units", scene.particles.n, scene.run.warmup + scene.run.production),
        seconds,
        cheaper: "shorten the scene key run.production (σ/R to 5 % needs about 100 relaxation times, `granclust plan --target sigma:0.05` says how long), or run seeds in parallel on Slurm (`granclust sweep --executor slurm`)".into(),
    }
}

/// Refuses to overwrite a finished or interrupted run without `force`.
fn refuse_finished(dir: &Path, force: bool) -> Result<()> {
    if dir.join(crate::record::summary::FILE).exists() && !force {
        crate::fail!(
            "{} already holds a run (summary.json); choose another {} or pass {} to replace it",
            dir.display(),
            crate::error::opt("out"),
            crate::error::switch("force")
        );
    }
    if dir.join(checkpoint::FILE).exists() && !force {
        crate::fail!(
            "{} holds an interrupted run ({}): continue it with {}, or pass {} to start afresh",
            dir.display(),
            checkpoint::FILE,
            crate::error::resume_run_hint(&dir.display().to_string()),
            crate::error::switch("force")
        );
    }
    Ok(())
}

/// The standard observers of a native run of `scene` into `out`.
fn build_run(scene: &Scene, engine: Engine, a: &RunOptions, report: Option<Report>) -> Run {
    let rc = &scene.run;
    let total = rc.warmup + rc.production;
    let ke0 = engine.kinetic_energy();
    let mut run = Run::new(engine, total).with(SeriesObserver::new(&a.out, rc.series_interval));
    if rc.snapshots {
        let header = snapshot_header(scene, 4);
        run = run.with(SnapshotObserver::new(&a.out, header, rc.warmup, rc.production, rc.snapshot_interval));
    }
    let check_every = if a.check { rc.series_interval } else { scene.engine.check_interval };
    if check_every > 0.0 {
        run = run.with(CheckObserver::new(check_every, ke0));
    }
    run = run.with(PrecisionObserver::new(rc.series_interval, a.out.display().to_string(), predicted_core(scene)));
    if a.progress || report.is_some() {
        run = run.with(ProgressObserver::new(rc.series_interval, total, report));
    }
    if let Some(cp) = &a.checkpoints {
        run = run
            .with(CheckpointTrigger::new(rc.series_interval, cp.interval, cp.stop_at))
            .checkpoint_to(a.out.clone(), cp.source.clone());
    }
    run
}

/// The scene a run is built from, and its engine (a state file read, the disks placed). A run
/// resumed under `engine.neighbours = "auto"` continues in the way of finding neighbours its
/// checkpoint was written in, which the rule for "auto" may resolve differently in another
/// version: when the engine built from the scene does not take the checkpoint and one built
/// with the other mode fixed does, that scene and engine (a checkpoint that fits neither is
/// reported when it is restored). The flag says whether the engine already holds the
/// checkpoint's state, so that it is not restored twice.
fn scene_and_engine<'s>(scene: &'s Scene, resume: Option<&RunCheckpoint>) -> Result<(Cow<'s, Scene>, Engine, bool)> {
    let mut engine: Engine = edmd::from_scene(scene)?;
    let Some(c) = resume.filter(|_| scene.engine.neighbours == Neighbours::Auto) else {
        return Ok((Cow::Borrowed(scene), engine, false));
    };
    if engine.restore(&c.engine).is_ok() {
        return Ok((Cow::Borrowed(scene), engine, true));
    }
    let mut other = scene.clone();
    other.engine.neighbours = if engine.uses_lists() { Neighbours::Cells } else { Neighbours::Lists };
    let pinned = other.validated().ok().and_then(|s| {
        let mut e: Engine = edmd::from_scene(&s).ok()?;
        e.restore(&c.engine).ok()?;
        Some((Cow::Owned(s), e, true))
    });
    Ok(pinned.unwrap_or((Cow::Borrowed(scene), engine, false)))
}

/// Runs the native engine on a scene into `a.out`: `timeseries.csv`, `snapshots.bin`,
/// `final_state.bin` (or `collapse_state.bin`), `summary.json`, and the analysis when asked.
/// After an error the series, the snapshots so far and the state are still written; after a
/// signal the checkpoint is, and [`Error::Interrupted`] is returned.
pub fn run_scene(scene: &Scene, a: &RunOptions) -> Result<RunReport> {
    let resume = a.checkpoints.as_ref().and_then(|c| c.resume.as_ref());
    if resume.is_none() {
        refuse_finished(&a.out, a.force)?;
        price(scene, a.predicted_wall_clock_seconds).apply(a.pricing)?;
    }
    // The engine is built before the output directory exists, so bad inputs leave nothing
    // behind.
    let (scene, engine, restored) = scene_and_engine(scene, resume)?;
    let scene = scene.as_ref();
    // One writer: a second run, or a resume while this one runs, is refused here.
    let live = serde_json::json!({ "engine": EngineKind::Native, "scene": scene });
    let mut lock = DirLock::acquire_run(&a.out, "run", a.force, Some(live))?;
    if resume.is_none() {
        // Checked again under the lock (another run may have finished meanwhile).
        refuse_finished(&a.out, a.force)?;
        // A fresh run must never be continued from an older run's checkpoint, and the run it
        // replaces is no longer finished: readers see an unfinished directory until it is.
        let _ = std::fs::remove_file(a.out.join(checkpoint::FILE));
        let _ = std::fs::remove_file(a.out.join(crate::record::summary::FILE));
    }
    lock.announce();
    let mut run = build_run(scene, engine, a, a.report.clone());
    match resume {
        Some(c) => {
            if restored { run.resume_around_engine(c) } else { run.resume(c) }
                .with_context(|| format!("{}/{}", a.out.display(), checkpoint::FILE))?;
            if a.progress {
                eprintln!(
                    "granclust: resuming {} at t = {} ({} collisions so far)",
                    a.out.display(),
                    run.engine().now(),
                    run.engine().counts().pair_collisions
                );
            }
        }
        None => run.start()?,
    }
    let outcome = run.advance();
    if let Err(e) = &outcome
        && e.is_interrupted()
    {
        // The checkpoint covers the output so far; the .partial files stay for a resume.
        return Err(outcome.expect_err("checked"));
    }
    let wall = run.wall_seconds();
    let (status, error) = match &outcome {
        Ok(()) => (Status::Completed, None),
        Err(Error::Engine(EngineError::Collapse { .. })) => (Status::InelasticCollapse, Some(outcome_text(&outcome))),
        Err(_) => (Status::Failed, Some(outcome_text(&outcome))),
    };
    let mut summary = Summary::new(EngineKind::Native, scene, status, error);
    summary.predicted_wall_clock_seconds = a.predicted_wall_clock_seconds;
    // Whatever happened, keep what was measured: the series, the snapshots so far, the state.
    run.finish(&mut summary)?;
    let e = run.engine();
    let (x, v) = e.state();
    let state_name = if outcome.is_ok() { "final_state.bin" } else { "collapse_state.bin" };
    snapshot::write_state(&a.out.join(state_name), snapshot_header(scene, 8), e.now(), &x, &v)?;
    let c = e.counts();
    let ke0 = run.initial_kinetic_energy();
    summary.events = Some(c);
    summary.collisions = Some(c.pair_collisions);
    summary.wall_hits = Some(c.wall_hits);
    summary.cell_crossings = Some(c.cell_crossings);
    summary.neighbours = Some(if e.uses_lists() { "lists" } else { "cells" }.to_string());
    summary.simulated_time = e.now();
    summary.kinetic_energy_initial = Some(ke0);
    summary.kinetic_energy_final = Some(e.kinetic_energy());
    summary.energy_injected = e.energy_injected();
    summary.energy_dissipated = Some(e.energy_dissipated());
    summary.energy_budget_residual = Some(e.energy_budget_residual(ke0));
    summary.tc_elastic_collisions = Some(e.tc_elastic_collisions());
    summary.checks.get_or_insert_with(Default::default);
    summary.set_wall_clock(wall);
    // The run is over: its checkpoint has served.
    let _ = std::fs::remove_file(a.out.join(checkpoint::FILE));
    summary.seal(&a.out, 1)?;
    summary.write(&a.out)?;
    crate::record::readme::write_run_readme(&a.out, &summary)?;
    if let Err(err) = outcome {
        let saved = a.out.join(state_name);
        return Err(err).with_context(|| format!("run stopped (state saved to {})", saved.display()));
    }
    let mut report = RunReport { summary, analysis: None, analysis_error: None, wall_seconds: wall };
    if a.analyze && matches!(scene.container, Container::Circle { .. }) && scene.run.snapshots {
        match super::analyze_and_record(&a.out, super::DEFAULT_PROFILE_BINS) {
            Ok(an) => {
                report.summary.set_analysis(&an);
                report.analysis = Some(an);
            }
            Err(e) => report.analysis_error = Some(e.to_string()),
        }
    }
    Ok(report)
}

fn outcome_text(o: &Result<()>) -> String {
    o.as_ref().err().map(|e| e.to_string()).unwrap_or_default()
}
