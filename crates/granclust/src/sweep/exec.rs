//! Running a sweep: the plan made from typed options, each job run into its directory (a
//! killed native run continued from its checkpoint, a killed LAMMPS run from its restart file), locally on worker threads with one shared
//! progress display, or as one Slurm array task (the arrays themselves: `sweep::slurm`); `sweep.csv`
//! and `sweep_by_n.csv` rewritten as runs finish.

pub use super::slurm::{SlurmOutcome, submit_slurm};
use super::{EngineKind, Job, PLAN_FILE, Row, RunState, SweepPlan, run_state};
use crate::error::{Result, ResultExt};
use crate::io::atomic;
use crate::io::lock::{self, DirLock, LockOptions};
use crate::lammps::run::{LammpsRunOptions, run_lammps};
use crate::progress::Progress;
use crate::record::RunCheckpoint;
use crate::run::{Checkpointing, DEFAULT_PROFILE_BINS, Report, RunOptions, analyze_and_record, run_scene};
use crate::scene::{Container, Scene, SceneSource};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A failed analysis's message, kept in the run directory for `sweep.csv`.
pub const ANALYSIS_ERROR: &str = "analysis_error.txt";

/// What `--engine auto` planned for one N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlannedRun {
    /// The simulator.
    pub engine: EngineKind,
    /// The TC model's t_c where the native engine runs with it.
    pub tc: Option<f64>,
    /// The production the target needs (`run.production` of these runs), where it differs
    /// from the scene's.
    pub production: Option<f64>,
    /// The LAMMPS wall in place of the scene's (`lammps.wall` of these runs).
    pub lammps_wall: Option<crate::scene::LammpsWall>,
}

/// One planned run per N.
pub type EnginePerN = Vec<PlannedRun>;

/// What a sweep is asked to do.
pub struct SweepOptions {
    /// The scene text and the overrides applied to every run (before N and the seed).
    pub source: SceneSource,
    /// Where the scene came from ("(default)" or its path), for the record.
    pub origin: String,
    /// The N values.
    pub ns: Vec<usize>,
    /// Seeds per N: run.seed, run.seed + 1, …
    pub seeds: u64,
    /// Which simulators.
    pub engines: Vec<EngineKind>,
    /// One simulator per N instead (`--engine auto`: the planner's choice, with the TC model's
    /// t_c where it chose the native engine with it), in the order of `ns`.
    pub engine_per_n: Option<EnginePerN>,
    /// The sweep directory.
    pub out: PathBuf,
    /// The LAMMPS binary, when LAMMPS runs are part of the sweep.
    pub lmp: Option<PathBuf>,
    /// MPI ranks of every LAMMPS run (`--lmp-np`).
    pub lmp_np: Option<u32>,
    /// Replace a stored plan of another scene and rerun every run.
    pub force: bool,
}

/// The scene of one job.
pub fn job_scene(plan: &SweepPlan, j: &Job) -> Result<Scene> {
    Ok(Scene::parse(&plan.scene_source, &plan.job_overrides(j))?)
}

/// Builds the requested plan, validates every run's scene (and LAMMPS deck), and merges it with
/// a plan already stored in the directory; writes `sweep.json`.
pub fn make_plan(o: &SweepOptions) -> Result<SweepPlan> {
    if o.ns.is_empty() {
        crate::fail!(
            "{} is required: the N values of the sweep, e.g. {} 150,315,480 (or {} DIR)",
            crate::error::opt("n"),
            crate::error::opt("n"),
            crate::error::opt("collect")
        );
    }
    if !(1..=10_000).contains(&o.seeds) {
        crate::fail!("{} = {}: allowed: 1 to 10000", crate::error::opt("seeds"), o.seeds);
    }
    // The scene's own N may not fit where the sweep's do: check it with the sweep's first N.
    let mut first = o.source.clone();
    first.overrides.push(format!("particles.n={}", o.ns[0]));
    let base = first.parse()?;
    if !matches!(base.container, Container::Circle { .. }) {
        crate::fail!(
            "scene key `container.kind` = \"periodic\": a sweep measures radial profiles, it needs the circle"
        );
    }
    let seeds: Vec<u64> = (0..o.seeds).map(|k| base.run.seed + k).collect();
    let mut plan = match &o.engine_per_n {
        None => SweepPlan::new(
            o.source.text.clone(),
            o.origin.clone(),
            o.source.overrides.clone(),
            &o.engines,
            &o.ns,
            &seeds,
        ),
        Some(per_n) => {
            if per_n.len() != o.ns.len() {
                crate::fail!("one engine per N: {} engines for {} N values", per_n.len(), o.ns.len());
            }
            let mut p =
                SweepPlan::new(o.source.text.clone(), o.origin.clone(), o.source.overrides.clone(), &[], &[], &seeds);
            for (&n, r) in o.ns.iter().zip(per_n) {
                p.jobs.extend(seeds.iter().map(|&s| {
                    let mut j = match r.tc {
                        Some(tc) => Job::with_tc(n, s, tc),
                        None => Job::new(r.engine, n, s),
                    };
                    if let Some(t) = r.production {
                        j.set.push(format!("run.production={t}"));
                    }
                    if let Some(w) = r.lammps_wall {
                        j.set.push(format!("lammps.wall={}", w.key()));
                    }
                    j
                }));
            }
            p
        }
    };
    let has_lammps = plan.jobs.iter().any(|j| j.engine == EngineKind::Lammps);
    if has_lammps {
        let Some(lmp) = &o.lmp else { crate::fail!("LAMMPS runs need the lmp binary") };
        plan.lmp = Some(std::fs::canonicalize(lmp).unwrap_or_else(|_| lmp.clone()));
    }
    if let Some(k) = o.lmp_np {
        crate::lammps::run::check_ranks(&crate::error::opt("lmp_np"), Some(k))?;
        if !has_lammps {
            crate::fail!(
                "{} = {k}: only LAMMPS runs take ranks; add {} lammps or both",
                crate::error::opt("lmp_np"),
                crate::error::opt("engine")
            );
        }
        plan.lmp_np = Some(k);
    }
    for j in &plan.jobs {
        let s = job_scene(&plan, j).with_context(|| format!("run N = {}, seed {}", j.n, j.seed))?;
        if j.engine == EngineKind::Lammps {
            crate::lammps::deck::build(&s).map_err(|e| crate::err!("LAMMPS deck for N = {}: {e}", j.n))?;
        }
    }
    std::fs::create_dir_all(&o.out).with_context(|| format!("cannot create {}", o.out.display()))?;
    let stored = o.out.join(PLAN_FILE);
    if stored.exists() && !o.force {
        let mut old = SweepPlan::read(&o.out)?;
        let added = old.merge(&plan, &o.out)?;
        if added > 0 {
            eprintln!("granclust sweep: {added} runs added to the sweep in {}", o.out.display());
        }
        plan = old;
    }
    atomic::write(&stored, serde_json::to_string_pretty(&plan)?.as_bytes())?;
    atomic::write(&o.out.join(crate::record::readme::FILE), crate::record::readme::sweep_readme().as_bytes())?;
    Ok(plan)
}

/// Runs one job into its directory (restarting it cleanly when a killed run left files that
/// cannot be continued) and analyses it. `report` gets the run's simulated time.
pub fn run_job(dir: &Path, plan: &SweepPlan, j: &Job, report: Option<Report>) -> Result<()> {
    let scene = job_scene(plan, j)?;
    let out = dir.join(&j.dir);
    // This task's run directory is its own: another task or coordinator on it is refused here,
    // before anything in it is cleared.
    let _lock = DirLock::acquire(&out, "sweep run", false)?;
    let mut resume = None;
    let mut lammps_resume = false;
    if run_state(&out) == RunState::Unfinished {
        match j.engine {
            EngineKind::Native => resume = RunCheckpoint::read(&out).ok(),
            EngineKind::Lammps => lammps_resume = crate::lammps::run::can_resume(&out),
        }
        if resume.is_none() && !lammps_resume {
            lock::clear_dir(&out).with_context(|| format!("cannot clear unfinished run {}", out.display()))?;
        }
    }
    let _ = std::fs::remove_file(out.join(ANALYSIS_ERROR));
    match j.engine {
        EngineKind::Native => {
            let mut cp = Checkpointing::every_default(SceneSource {
                text: plan.scene_source.clone(),
                overrides: plan.job_overrides(j),
            });
            cp.resume = resume;
            run_scene(
                &scene,
                &RunOptions::quiet(out.clone(), report, Some(cp))
                    .with_predicted_seconds(crate::plan::predict_native_seconds(&scene)),
            )?;
        }
        EngineKind::Lammps => {
            let Some(lmp) = &plan.lmp else { crate::fail!("{}: the plan names no LAMMPS binary", dir.display()) };
            let mut lo = LammpsRunOptions::quiet(out.clone(), lmp.clone());
            lo.report = report;
            lo.np = plan.lmp_np;
            lo.resume = lammps_resume;
            lo.predicted_wall_clock_seconds = crate::plan::predict_lammps_seconds(&scene, lo.np);
            lo.force = !lammps_resume;
            run_lammps(&scene, &lo)?;
        }
    }
    if scene.run.snapshots
        && let Err(e) = analyze_and_record(&out, DEFAULT_PROFILE_BINS)
    {
        atomic::write(&out.join(ANALYSIS_ERROR), format!("{e}\n").as_bytes())?;
    }
    Ok(())
}

/// Rows of every job, with analysis errors folded into the note.
pub fn rows(dir: &Path, plan: &SweepPlan) -> Result<Vec<Row>> {
    plan.jobs
        .iter()
        .map(|j| {
            let mut r = super::read_row(dir, j)?;
            if let Ok(msg) = std::fs::read_to_string(dir.join(&j.dir).join(ANALYSIS_ERROR)) {
                r.note = format!("analysis failed: {}", msg.trim().replace('\n', " "));
            }
            Ok(r)
        })
        .collect()
}

/// How long a writer of the tables waits for another (each rewrite takes well under a second).
pub const TABLE_WAIT: Duration = Duration::from_secs(120);

/// Writes `sweep.csv` and `sweep_by_n.csv` from every run's directory, under the sweep's table
/// lock (coordinator threads, Slurm array tasks and `--collect` take turns); returns the rows.
pub fn write_tables(dir: &Path, plan: &SweepPlan) -> Result<Vec<Row>> {
    let opts = LockOptions { wait: Some(TABLE_WAIT), ..LockOptions::default() };
    let _lock = DirLock::acquire_file(dir, lock::TABLE_FILE, "sweep tables", &opts)?;
    let rows = rows(dir, plan)?;
    crate::io::table::write(&dir.join("sweep.csv"), &rows)?;
    crate::io::table::write(&dir.join("sweep_by_n.csv"), &super::aggregate_rows(&super::aggregate(&rows)))?;
    Ok(rows)
}

/// Jobs whose run directory holds no finished run (all with `force`).
pub fn pending(dir: &Path, plan: &SweepPlan, force: bool) -> Vec<usize> {
    (0..plan.jobs.len()).filter(|&i| force || run_state(&dir.join(&plan.jobs[i].dir)) != RunState::Finished).collect()
}

/// The price of the runs left in a sweep on `jobs` workers.
pub fn price(plan: &SweepPlan, todo: &[usize], jobs: usize) -> crate::cost::Price {
    let each: Vec<Option<f64>> = todo.iter().map(|&i| super::slurm::predicted_seconds(plan, i)).collect();
    crate::cost::Price {
        job: "sweep".into(),
        what: format!("{} runs on {} workers", todo.len(), jobs.min(todo.len().max(1))),
        seconds: crate::cost::on_workers(&each, jobs),
        cheaper: "run it on Slurm (executor slurm), or fewer N, seeds or a shorter run.production".into(),
    }
}

/// `--engine auto`'s runs from the plan's choices, in the order of `ns`, and the LAMMPS ranks
/// when the plan picks LAMMPS on more than one rank somewhere.
pub fn engine_per_n(choices: &[crate::plan::EngineChoice]) -> (EnginePerN, Option<u32>) {
    let ranks = choices.iter().filter(|c| c.engine == EngineKind::Lammps && c.ranks > 1).map(|c| c.ranks).max();
    let per_n = choices
        .iter()
        .map(|c| PlannedRun { engine: c.engine, tc: c.tc, production: c.production, lammps_wall: c.lammps_wall })
        .collect();
    (per_n, ranks)
}

/// Which simulators a sweep is asked for, in either front end's words.
pub enum EngineRequest<'a> {
    /// The same simulators at every N: "native", "lammps" or "both".
    Fixed(&'a str),
    /// The planner's choice per N (`--engine auto`).
    Auto {
        /// What the runs must reach (`plan --target`); `None`: the scene's production.
        target: Option<&'a str>,
        /// The planner's calibration (boxed: it is large beside `Fixed`).
        calibration: Box<crate::plan::Calibration>,
        /// The cores it plans for.
        cores: u32,
    },
}

/// The simulators chosen for a sweep: the fields of [`SweepOptions`] they decide, and the
/// planner's report and reasons when it chose.
pub struct EngineSelection {
    /// [`SweepOptions::engines`].
    pub engines: Vec<EngineKind>,
    /// [`SweepOptions::engine_per_n`].
    pub engine_per_n: Option<EnginePerN>,
    /// [`SweepOptions::lmp_np`]: as asked, else the ranks the planner picked.
    pub lmp_np: Option<u32>,
    /// [`SweepOptions::lmp`]: found (an explicit path, else PATH) when a LAMMPS run is planned.
    pub lmp: Option<PathBuf>,
    /// The planner's report and its choice per N (with `EngineRequest::Auto`).
    pub plan: Option<(crate::plan::PlanReport, Vec<crate::plan::EngineChoice>)>,
}

/// The simulators of a sweep of `ns` over `scene` (the scene at the first N, for the planner),
/// as the CLI's `--engine/--target/--calibration/--lmp/--lmp-np` and Python's `sweep` ask:
/// the planner consulted for `Auto`, and `lmp` looked for only when a LAMMPS run is planned
/// (an explicit `lmp` that is missing or does not run is then the error).
pub fn select_engines(
    scene: &Scene,
    ns: &[usize],
    request: EngineRequest<'_>,
    lmp: Option<&Path>,
    lmp_np: Option<u32>,
) -> Result<EngineSelection> {
    let (engines, engine_per_n, lmp_np, plan) = match request {
        EngineRequest::Fixed(text) => (super::parse_engines(text)?, None, lmp_np, None),
        EngineRequest::Auto { target, calibration, cores } => {
            let target = match target {
                Some(t) => crate::plan::Target::parse(t)?,
                None => crate::plan::Target::Production(scene.run.production),
            };
            let (report, choices) = crate::plan::choose(scene, ns, target, cores, *calibration)?;
            let (per_n, ranks) = engine_per_n(&choices);
            (vec![], Some(per_n), lmp_np.or(ranks), Some((report, choices)))
        }
    };
    let wants_lammps = engines.contains(&EngineKind::Lammps)
        || engine_per_n.as_ref().is_some_and(|e| e.iter().any(|r| r.engine == EngineKind::Lammps));
    let lmp = if wants_lammps { Some(crate::lammps::runner::find(lmp)?) } else { None };
    Ok(EngineSelection { engines, engine_per_n, lmp_np, lmp, plan })
}

/// The start of a sweep, on either executor: the directory locked for its one coordinator
/// (Slurm array tasks lock only their own runs and, briefly, the tables), the planner's report
/// written when `--engine auto` made one, and the plan built ([`make_plan`]). Bad input leaves
/// no new directory behind.
pub fn begin(o: &SweepOptions, report: Option<&crate::plan::PlanReport>) -> Result<(DirLock, SweepPlan)> {
    let existed = o.out.exists();
    let lock = DirLock::acquire(&o.out, "sweep", o.force)?;
    let made = report.map_or(Ok(()), |r| crate::plan::write(&o.out, r)).and_then(|()| make_plan(o));
    match made {
        Ok(plan) => Ok((lock, plan)),
        Err(e) => {
            drop(lock);
            if !existed {
                let _ = std::fs::remove_dir_all(&o.out);
            }
            Err(e)
        }
    }
}

/// A whole local sweep, as `granclust sweep --executor local` runs it: [`begin`], then the
/// pending runs on `jobs` workers (default: the cores over the LAMMPS ranks) by [`run_local`].
pub fn sweep_local(
    o: &SweepOptions,
    report: Option<&crate::plan::PlanReport>,
    jobs: Option<usize>,
    pricing: crate::cost::Pricing,
) -> Result<LocalOutcome> {
    let (_lock, plan) = begin(o, report)?;
    let ranks = plan.lmp_np.unwrap_or(1).max(1) as usize;
    let jobs = jobs.unwrap_or((crate::pool::cores() / ranks).max(1));
    run_local(&o.out, &plan, jobs, o.force, pricing)
}

/// How a local sweep ended.
pub struct LocalOutcome {
    /// The rows of every job.
    pub rows: Vec<Row>,
    /// Runs that failed, one line each.
    pub failures: Vec<String>,
    /// A signal stopped the sweep (the running runs wrote checkpoints).
    pub interrupted: bool,
}

/// Runs the pending jobs of a plan on `jobs` worker threads, longest first, with one progress
/// display over all of them and a line per finished run; rewrites the tables after each.
pub fn run_local(
    dir: &Path,
    plan: &SweepPlan,
    jobs: usize,
    force: bool,
    pricing: crate::cost::Pricing,
) -> Result<LocalOutcome> {
    crate::interrupt::install();
    let mut todo = pending(dir, plan, force);
    if !(1..=1024).contains(&jobs) {
        crate::fail!("{} = {jobs}: allowed: 1 to 1024", crate::error::opt("jobs"));
    }
    price(plan, &todo, jobs).apply(pricing)?;
    eprintln!(
        "granclust sweep: {} runs, {} already finished (skipped), {} to run on {} workers",
        plan.jobs.len(),
        plan.jobs.len() - todo.len(),
        todo.len(),
        jobs.min(todo.len().max(1))
    );
    // Longest first (cost grows with N): the workers finish together.
    todo.sort_by_key(|&i| std::cmp::Reverse((plan.jobs[i].engine == EngineKind::Lammps, plan.jobs[i].n)));
    let scenes: Vec<Scene> = todo.iter().map(|&i| job_scene(plan, &plan.jobs[i])).collect::<Result<_>>()?;
    let total: f64 = scenes.iter().map(|s| s.run.warmup + s.run.production).sum();
    let pb = Progress::new("granclust sweep", "t", total);
    let done_time = AtomicU64::new(0); // milli time units of finished runs
    let running: Vec<Arc<AtomicU64>> = todo.iter().map(|_| Arc::new(AtomicU64::new(0))).collect();
    // Where each run's first report found it (milli time units; u64::MAX until it reports):
    // t = 0 for a fresh run, its checkpoint's time for a resumed one, which this process did
    // not simulate and the time left must not be estimated from.
    let resumed_at: Vec<Arc<AtomicU64>> = todo.iter().map(|_| Arc::new(AtomicU64::new(u64::MAX))).collect();
    let finished = AtomicUsize::new(0);
    let table_lock = Mutex::new(());
    let failures = Mutex::new(Vec::<String>::new());
    let n_todo = todo.len();
    let show = || {
        let live: u64 = running.iter().map(|r| r.load(Ordering::Relaxed)).sum();
        let t = (done_time.load(Ordering::Relaxed) + live) as f64 / 1000.0;
        let before: u64 = resumed_at.iter().map(|r| r.load(Ordering::Relaxed)).filter(|&r| r != u64::MAX).sum();
        pb.set_resumed(before as f64 / 1000.0);
        pb.set(t, || format!("{}/{} runs", finished.load(Ordering::Relaxed), n_todo));
    };
    show();
    let run_one = |k: usize| {
        // After a signal the runs in progress checkpoint and stop; no new one starts.
        if crate::interrupt::requested() {
            return;
        }
        let j = &plan.jobs[todo[k]];
        let slot = Arc::clone(&running[k]);
        let start = Arc::clone(&resumed_at[k]);
        let report: Report = Arc::new(move |t: f64| {
            let milli = (t * 1000.0) as u64;
            let _ = start.compare_exchange(u64::MAX, milli, Ordering::Relaxed, Ordering::Relaxed);
            slot.store(milli, Ordering::Relaxed)
        });
        let run_started = std::time::Instant::now();
        let result = run_job(dir, plan, j, Some(report));
        let s = &scenes[k];
        running[k].store(0, Ordering::Relaxed);
        done_time.fetch_add(((s.run.warmup + s.run.production) * 1000.0) as u64, Ordering::Relaxed);
        let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
        // One line per finished run, printed also when stderr is a log file.
        let line = match (&result, super::read_row(dir, j)) {
            (Ok(()), Ok(r)) => format!(
                "{}, n_max/n_c = {}, sigma/R = {}",
                r.status,
                r.n_max_over_nc
                    .map_or("-".into(), |v| format!("{v:.4} ± {:.4}", r.n_max_over_nc_error.unwrap_or(f64::NAN))),
                r.sigma_over_r
                    .map_or("-".into(), |v| format!("{v:.4} ± {:.4}", r.sigma_over_r_error.unwrap_or(f64::NAN)))
            ),
            (Err(e), _) => e.to_string(),
            (Ok(()), Err(e)) => e.to_string(),
        };
        pb.println(&format!(
            "granclust sweep: [{done}/{n_todo}] {} N = {} seed {} ({:.0} s): {line}",
            j.engine,
            j.n,
            j.seed,
            run_started.elapsed().as_secs_f64()
        ));
        if let Err(e) = result
            && !e.is_interrupted()
        {
            failures
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .push(format!("{} N = {} seed {}: {e}", j.engine, j.n, j.seed));
        }
        {
            let _g = table_lock.lock().unwrap_or_else(|p| p.into_inner());
            if let Err(e) = write_tables(dir, plan) {
                pb.println(&format!("granclust sweep: cannot update sweep.csv: {e}"));
            }
        }
        show();
    };
    std::thread::scope(|sc| {
        let workers = sc.spawn(|| crate::pool::pool(jobs, (0..n_todo).collect(), run_one));
        // The display is refreshed from the runs' reports by this thread, twice a second.
        while !workers.is_finished() {
            show();
            std::thread::sleep(std::time::Duration::from_millis(500));
        }
    });
    pb.finish();
    let rows = write_tables(dir, plan)?;
    Ok(LocalOutcome {
        rows,
        failures: failures.into_inner().unwrap_or_else(|p| p.into_inner()),
        interrupted: crate::interrupt::requested(),
    })
}

/// What one Slurm array task did.
pub enum TaskOutcome {
    /// The run was already finished.
    AlreadyFinished(String),
    /// It ran, in this many seconds.
    Ran(f64),
}

/// What each Slurm array task runs: job `i` of the plan in `dir`.
pub fn run_task(dir: &Path, i: usize) -> Result<TaskOutcome> {
    let plan = SweepPlan::read(dir)?;
    let Some(j) = plan.jobs.get(i) else {
        crate::fail!(
            "{} = {i}: the sweep in {} has jobs 0 to {}",
            crate::error::opt("task"),
            dir.display(),
            plan.jobs.len().saturating_sub(1)
        );
    };
    if run_state(&dir.join(&j.dir)) == RunState::Finished {
        return Ok(TaskOutcome::AlreadyFinished(j.dir.clone()));
    }
    eprintln!("granclust sweep: task {i}: {} N = {} seed {} into {}", j.engine, j.n, j.seed, j.dir);
    let started = std::time::Instant::now();
    run_job(dir, &plan, j, Some(Arc::new(|_| {})))?;
    // Every task rewrites the tables from all finished runs after its own: the last to take
    // the table lock has seen every run finish, so the table ends whole.
    if let Err(e) = write_tables(dir, &plan) {
        eprintln!("granclust sweep: task {i}: sweep.csv left to `granclust sweep --collect {}`: {e}", dir.display());
    }
    Ok(TaskOutcome::Ran(started.elapsed().as_secs_f64()))
}
