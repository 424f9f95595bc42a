//! `granclust run`: build the engine from a scene, run warm-up and production, write
//! summary.json, snapshots.bin, timeseries.csv and final_state.bin into the output directory.

use super::checkpoint::{self as ckpt, Checks, LoopState, RunCheckpoint, SceneSource};
use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::{Context, Result, bail};
use granclust::edmd::{self, Engine, EventCounts, TournamentTree};
use granclust::error::EngineError;
use granclust::io::{atomic, snapshot};
use granclust::observe::series;
use granclust::progress::Progress;
use granclust::scene::{Container, Placement, Scene};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct RunArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output directory.
    #[arg(long, default_value = "granclust-out")]
    out: PathBuf,
    /// Replace the outputs of an earlier run in the output directory.
    #[arg(long)]
    force: bool,
    /// Check invariants (overlaps, wall, cells, NaN, energy budget) at every time-series row.
    #[arg(long)]
    check: bool,
    /// Skip the steady-state analysis that otherwise follows a circle run with snapshots.
    #[arg(long)]
    no_analyze: bool,
    /// Continue the interrupted run in --out from its checkpoint.bin (the scene is the
    /// checkpoint's; a SCENE or --set given too must agree with it).
    #[arg(long)]
    resume: bool,
    /// Wall-clock seconds between checkpoints (0: only on SIGINT/SIGTERM).
    #[arg(long, default_value_t = 300.0)]
    checkpoint_interval: f64,
    /// Testing aid: behave as if interrupted at the first time-series row at or after this
    /// simulated time.
    #[arg(long, hide = true)]
    stop_at: Option<f64>,
}

/// Everything `summary.json` holds.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    status: &'a str,
    error: Option<String>,
    crate_version: &'a str,
    scene: &'a Scene,
    seed: u64,
    n: usize,
    events: EventCounts,
    collisions: u64,
    wall_hits: u64,
    cell_crossings: u64,
    simulated_time: f64,
    warmup_time: f64,
    production_time: f64,
    snapshots_written: u64,
    kinetic_energy_initial: f64,
    kinetic_energy_final: f64,
    energy_injected: f64,
    energy_dissipated: f64,
    energy_budget_residual: f64,
    tc_elastic_collisions: u64,
    checks: Checks,
    wall_clock_seconds: f64,
    collisions_per_second: f64,
    events_per_second: f64,
    simulated_time_per_wall_second: f64,
}

fn snapshot_header(s: &Scene, precision: u32) -> snapshot::Header {
    let (periodic, size) = match s.container {
        Container::Circle { radius } => (false, radius),
        Container::Periodic { side } => (true, side),
    };
    snapshot::Header { precision, n: s.particles.n as u64, diameter: s.particles.diameter, periodic, size }
}

/// Builds the engine: a fresh placement, or the state saved in a file.
fn build(s: &Scene) -> Result<Engine<TournamentTree>> {
    match &s.particles.placement {
        Placement::File(path) => {
            let (h, f) = snapshot::read_state(path)?;
            let want = snapshot_header(s, 8);
            if h.n != want.n {
                bail!(
                    "scene key `particles.state` = {:?}: holds {} disks but particles.n = {}",
                    path.display().to_string(),
                    h.n,
                    want.n
                );
            }
            if h.periodic != want.periodic || h.size != want.size || h.diameter != want.diameter {
                bail!(
                    "scene key `particles.state` = {:?}: saved for another container or diameter \
                     (periodic {}, size {}, d {}) than the scene's (periodic {}, size {}, d {})",
                    path.display().to_string(),
                    h.periodic,
                    h.size,
                    h.diameter,
                    want.periodic,
                    want.size,
                    want.diameter
                );
            }
            Ok(edmd::build(s, &f.x, &f.v, edmd::rng_for(s))?)
        }
        _ => Ok(edmd::build_fresh(s)?),
    }
}

/// Refuses to overwrite a finished or interrupted run without `--force`.
fn refuse_finished(dir: &Path, force: bool) -> Result<()> {
    if dir.join("summary.json").exists() && !force {
        bail!(
            "{} already holds a run (summary.json); choose another --out or pass --force to replace it",
            dir.display()
        );
    }
    if dir.join(ckpt::FILE).exists() && !force {
        bail!(
            "{} holds an interrupted run ({}): continue it with `granclust run --resume --out {}`, or pass --force to start afresh",
            dir.display(),
            ckpt::FILE,
            dir.display()
        );
    }
    Ok(())
}

/// A run stopped by SIGINT/SIGTERM (or `--stop-at`) after writing its checkpoint.
#[derive(Debug, thiserror::Error)]
#[error("interrupted at t = {time}: checkpoint written to {path}; continue with `granclust run --resume --out {dir}`")]
pub struct Interrupted {
    /// Simulated time reached.
    pub time: f64,
    /// The checkpoint.
    pub path: String,
    /// The run directory.
    pub dir: String,
}

pub fn run(a: RunArgs) -> Result<u8> {
    if !(a.checkpoint_interval.is_finite() && a.checkpoint_interval >= 0.0) {
        bail!("--checkpoint-interval = {}: allowed: seconds ≥ 0 (0 = only on a signal)", a.checkpoint_interval);
    }
    let (scene, source, resume) = if a.resume {
        let c = RunCheckpoint::read(&a.out)?;
        let scene = c.scene()?;
        if a.scene.scene.is_some() || !a.scene.set.is_empty() {
            // A scene file is compared as given; bare --set overrides on top of the
            // checkpoint's own scene, so the message names the key the user changed.
            let given = if a.scene.scene.is_some() {
                load_scene(&a.scene)?
            } else {
                let mut o = c.source.overrides.clone();
                o.extend(a.scene.set.iter().cloned());
                Scene::parse(&c.source.text, &o).map_err(|e| anyhow::anyhow!("{e}"))?
            };
            if let Some(d) = ckpt::first_difference(&scene, &given) {
                bail!(
                    "{}: the checkpoint was written for another scene (scene key `{d}`); resume without a scene or --set, or start afresh with --force",
                    a.out.display()
                );
            }
        }
        (scene, c.source.clone(), Some(c))
    } else {
        let src = super::read_source(&a.scene)?;
        (super::parse_source(&a.scene, &src)?, src, None)
    };
    let opts = RunOptions {
        out: a.out.clone(),
        force: a.force,
        check: a.check,
        no_analyze: a.no_analyze,
        report: None,
        checkpoints: Some(Checkpointing { source, interval: a.checkpoint_interval, resume, stop_at: a.stop_at }),
    };
    run_scene(&scene, &opts)?;
    Ok(EXIT_OK)
}

/// Checkpoints of a run: where its scene came from (written into them), how often, and
/// whether to start from the one in the output directory.
pub struct Checkpointing {
    /// The scene's text and overrides.
    pub source: SceneSource,
    /// Wall-clock seconds between checkpoints (0: only on a signal).
    pub interval: f64,
    /// Continue from this checkpoint (read from `out/checkpoint.bin`).
    pub resume: Option<RunCheckpoint>,
    /// Stop as if interrupted at this simulated time (tests).
    pub stop_at: Option<f64>,
}

/// What `run_scene` needs besides the scene.
pub struct RunOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Replace an earlier run.
    pub force: bool,
    /// Check invariants at every series row.
    pub check: bool,
    /// Skip the analysis.
    pub no_analyze: bool,
    /// When set, the run draws no progress bar and prints nothing: it calls this with its
    /// simulated time at every time-series row instead (a sweep's one shared display).
    pub report: Option<Report>,
    /// Checkpoints and signal handling; `None` runs without them (short internal runs).
    pub checkpoints: Option<Checkpointing>,
}

impl RunOptions {
    /// A run inside a larger job (sweep, trade-off study): into `out`, replacing what is
    /// there, no invariant checks, no analysis, silent (the caller reports).
    pub fn quiet(out: PathBuf, report: Option<Report>, checkpoints: Option<Checkpointing>) -> RunOptions {
        let report = report.or_else(|| Some(Box::new(|_| {})));
        RunOptions { out, force: true, check: false, no_analyze: true, report, checkpoints }
    }
}

/// Progress callback of a run inside a larger job: receives the run's simulated time.
pub type Report = Box<dyn Fn(f64) + Send + Sync>;

/// Runs the native engine on a scene into `a.out` (the whole `granclust run`); returns the
/// wall-clock seconds of the simulation.
pub fn run_scene(scene: &Scene, a: &RunOptions) -> Result<f64> {
    let scene = scene.clone();
    let resume = a.checkpoints.as_ref().and_then(|c| c.resume.as_ref());
    if resume.is_none() {
        refuse_finished(&a.out, a.force)?;
    }
    let started = Instant::now();
    // The engine is built (a state file read, the disks placed) before the output directory
    // exists, so bad inputs leave nothing behind.
    let mut e = build(&scene)?;
    if resume.is_none() {
        std::fs::create_dir_all(&a.out)
            .with_context(|| format!("cannot create output directory {}", a.out.display()))?;
        // A fresh run must never be continued from an older run's checkpoint.
        let _ = std::fs::remove_file(a.out.join(ckpt::FILE));
    }
    if a.checkpoints.is_some() {
        granclust::interrupt::install();
    }
    let rc = &scene.run;
    let total = rc.warmup + rc.production;
    let pb = if a.report.is_some() { Progress::hidden() } else { Progress::new("granclust run", "t", total) };
    let snap_path = a.out.join("snapshots.bin");
    let series_path = a.out.join("timeseries.csv");
    let (mut st, mut snaps, mut csv_file) = if let Some(c) = resume {
        let mut r = granclust::io::bytes::ByteReader::new(&c.engine);
        e.restore_state(&mut r).with_context(|| format!("{}/{}", a.out.display(), ckpt::FILE))?;
        let snaps = match (rc.snapshots, c.snapshots) {
            (true, Some((len, frames))) => {
                Some(snapshot::SnapshotWriter::resume(&snap_path, snapshot_header(&scene, 4), len, frames)?)
            }
            (false, None) => None,
            _ => bail!("{}: the checkpoint and the scene disagree on run.snapshots", a.out.display()),
        };
        let csv = atomic::AtomicFile::resume(&series_path, c.series_len)?;
        if a.report.is_none() {
            eprintln!(
                "granclust: resuming {} at t = {} ({} collisions so far)",
                a.out.display(),
                e.now(),
                e.counts().pair_collisions
            );
        }
        (c.state.clone(), snaps, csv)
    } else {
        let snaps = if rc.snapshots {
            Some(snapshot::SnapshotWriter::create(&snap_path, snapshot_header(&scene, 4))?)
        } else {
            None
        };
        let mut csv = atomic::AtomicFile::create(&series_path)?;
        csv.write_all(series::HEADER.as_bytes())?;
        (LoopState { k_check: 1, ke0: e.kinetic_energy(), ..Default::default() }, snaps, csv)
    };
    let ke0 = st.ke0;
    let collisions_at_start = e.counts().pair_collisions;
    let mut csv = String::new();
    let check_every = if a.check { rc.series_interval } else { scene.engine.check_interval };
    let n_snap = if rc.snapshots { (rc.production / rc.snapshot_interval).floor() as u64 + 1 } else { 0 };
    let mut last_checkpoint = Instant::now();
    let outcome: Result<()> = (|| {
        loop {
            // Times come from integer counters, never from accumulated sums.
            let t_series = st.k_series as f64 * rc.series_interval;
            let t_snap =
                if st.k_snap < n_snap { rc.warmup + st.k_snap as f64 * rc.snapshot_interval } else { f64::INFINITY };
            let t_check = if check_every > 0.0 { st.k_check as f64 * check_every } else { f64::INFINITY };
            let t = t_series.min(t_snap).min(t_check);
            if t > total {
                break;
            }
            e.advance_to(t)?;
            if t == t_series {
                csv.clear();
                series::row(&e, &mut csv);
                csv_file.write_all(csv.as_bytes())?;
                st.k_series += 1;
                if let Some(r) = &a.report {
                    r(t);
                } else {
                    pb.set(t, || {
                        let c = e.counts().pair_collisions;
                        let wall = started.elapsed().as_secs_f64().max(1e-9);
                        format!("{c} collisions, {:.2e} collisions/s", (c - collisions_at_start) as f64 / wall)
                    });
                }
            }
            if t == t_snap {
                if let Some(w) = snaps.as_mut() {
                    let (x, v) = e.state();
                    w.push(t, &x, &v)?;
                }
                st.k_snap += 1;
            }
            if t == t_check {
                check(&e, ke0, &mut st.checks)?;
                st.k_check += 1;
            }
            // Checkpoints only between fully handled rows: the loop state is then exact.
            if let Some(cp) = &a.checkpoints {
                let stop = granclust::interrupt::requested() || cp.stop_at.is_some_and(|s| t >= s);
                let due = cp.interval > 0.0 && last_checkpoint.elapsed().as_secs_f64() >= cp.interval;
                if stop || due {
                    let mut saved = st.clone();
                    saved.wall_before += started.elapsed().as_secs_f64();
                    let series_len = csv_file.sync()?;
                    let snap = match snaps.as_mut() {
                        Some(w) => Some((w.sync()?, w.frames())),
                        None => None,
                    };
                    let mut w = granclust::io::bytes::ByteWriter::default();
                    e.save_state(&mut w);
                    RunCheckpoint {
                        source: cp.source.clone(),
                        state: saved,
                        series_len,
                        snapshots: snap,
                        engine: w.buf,
                    }
                    .write(&a.out)?;
                    last_checkpoint = Instant::now();
                    if stop {
                        return Err(Interrupted {
                            time: e.now(),
                            path: a.out.join(ckpt::FILE).display().to_string(),
                            dir: a.out.display().to_string(),
                        }
                        .into());
                    }
                }
            }
        }
        e.advance_to(total)?;
        Ok(())
    })();
    pb.finish();
    let wall = st.wall_before + started.elapsed().as_secs_f64();
    if let Err(err) = &outcome
        && err.downcast_ref::<Interrupted>().is_some()
    {
        // The checkpoint covers the output so far; the .partial files stay for --resume.
        return Err(outcome.expect_err("checked"));
    }
    let checks = st.checks;

    let (status, error) = match &outcome {
        Ok(()) => ("completed", None),
        Err(err) => match err.downcast_ref::<EngineError>() {
            Some(EngineError::Collapse { .. }) => ("inelastic_collapse", Some(err.to_string())),
            _ => ("failed", Some(err.to_string())),
        },
    };
    // Whatever happened, keep what was measured: the series, the snapshots so far, the state.
    csv_file.commit()?;
    let snapshots_written = snaps.as_ref().map_or(0, |w| w.frames());
    if let Some(w) = snaps {
        w.commit()?;
    }
    let (x, v) = e.state();
    let state_name = if outcome.is_ok() { "final_state.bin" } else { "collapse_state.bin" };
    snapshot::write_state(&a.out.join(state_name), snapshot_header(&scene, 8), e.now(), &x, &v)?;

    let c = e.counts();
    let ke1 = e.kinetic_energy();
    // The run is over: its checkpoint has served.
    let _ = std::fs::remove_file(a.out.join(ckpt::FILE));
    let summary = Summary {
        status,
        error: error.clone(),
        crate_version: env!("CARGO_PKG_VERSION"),
        scene: &scene,
        seed: scene.run.seed,
        n: e.len(),
        events: c,
        collisions: c.pair_collisions,
        wall_hits: c.wall_hits,
        cell_crossings: c.cell_crossings,
        simulated_time: e.now(),
        warmup_time: rc.warmup,
        production_time: rc.production,
        snapshots_written,
        kinetic_energy_initial: ke0,
        kinetic_energy_final: ke1,
        energy_injected: e.energy_injected(),
        energy_dissipated: e.energy_dissipated(),
        energy_budget_residual: e.energy_budget_residual(ke0),
        tc_elastic_collisions: e.tc_elastic_collisions(),
        checks,
        wall_clock_seconds: wall,
        collisions_per_second: c.pair_collisions as f64 / wall,
        events_per_second: c.total() as f64 / wall,
        simulated_time_per_wall_second: e.now() / wall,
    };
    atomic::write(&a.out.join("summary.json"), serde_json::to_string_pretty(&summary)?.as_bytes())?;
    if let Err(err) = outcome {
        let saved = a.out.join(state_name);
        return Err(err.context(format!("run stopped (state saved to {})", saved.display())));
    }
    let quiet = a.report.is_some();
    if matches!(scene.container, Container::Circle { .. }) && rc.snapshots && !a.no_analyze && !quiet {
        match super::analyze::analyze_dir(&a.out, 50) {
            Ok(an) => {
                eprintln!(
                    "granclust: n_max/n_c = {:.4} ± {:.4}, sigma/R = {:.5} ± {:.5}, h/k = {:.1} ± {:.1} (analysis.md)",
                    an.n_max_over_nc,
                    an.n_max_over_nc_error,
                    an.com.sigma_over_r,
                    an.com.sigma_over_r_error,
                    an.com.relaxation_time,
                    an.com.relaxation_time_error
                );
                for w in &an.warnings {
                    eprintln!("granclust: warning: {w}");
                }
            }
            Err(err) => eprintln!("granclust: analysis skipped: {err:#}"),
        }
    }
    if quiet {
        return Ok(wall);
    }
    eprintln!(
        "granclust: {} collisions, {} wall hits, {} cell crossings in {:.1} s ({:.3e} collisions/s, {:.1} time units/s); outputs in {}",
        c.pair_collisions,
        c.wall_hits,
        c.cell_crossings,
        wall,
        summary.collisions_per_second,
        summary.simulated_time_per_wall_second,
        a.out.display()
    );
    Ok(wall)
}

fn check(e: &Engine<TournamentTree>, ke0: f64, acc: &mut Checks) -> Result<(), EngineError> {
    let r = e.check();
    acc.count += 1;
    acc.max_overlap_over_d = acc.max_overlap_over_d.max(r.max_overlap);
    acc.max_wall_excess_over_d = acc.max_wall_excess_over_d.max(r.max_wall_excess);
    let res = e.energy_budget_residual(ke0).abs();
    acc.max_energy_budget_residual = acc.max_energy_budget_residual.max(res);
    if !r.ok(1e-9) {
        return Err(EngineError::Invariant { time: r.time, what: format!("{r:?}") });
    }
    if res > 1e-9 {
        return Err(EngineError::Invariant { time: r.time, what: format!("energy budget residual {res:e} > 1e-9") });
    }
    Ok(())
}
