//! `granclust sweep`: one run per (engine, N, seed), in parallel on local cores or as a Slurm
//! job array; resumable; `sweep.csv` and `sweep_by_n.csv` collect every run's summary.

use super::pool::pool;
use super::{EXIT_OK, SceneArgs};
use anyhow::{Context, Result, anyhow, bail};
use granclust::io::atomic;
use granclust::scene::{Container, Scene};
use granclust::sweep::{self, EngineKind, Job, Plan, RunState, SlurmResources};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Exit code when some run of the sweep did not complete.
const EXIT_INCOMPLETE: u8 = 1;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SweepArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// N values: comma-separated, or ranges START:END:STEP (e.g. 150,315,480 or 150:5055:165).
    #[arg(long)]
    n: Option<String>,
    /// Seeds per N: run.seed, run.seed + 1, ...
    #[arg(long, default_value_t = 1)]
    seeds: u64,
    /// Sweep directory (sweep.json, runs/, sweep.csv).
    #[arg(long, default_value = "granclust-sweep")]
    out: PathBuf,
    /// Runs at once on this machine (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Which simulator: native, lammps or both.
    #[arg(long, default_value = "native")]
    engine: String,
    /// Where the runs go: local (threads here) or slurm (an sbatch job array).
    #[arg(long, default_value = "local")]
    executor: String,
    /// The LAMMPS binary for --engine lammps|both (default: `lmp` on PATH).
    #[arg(long)]
    lmp: Option<PathBuf>,
    /// Replace a stored plan of another scene and rerun every run of the new plan.
    #[arg(long)]
    force: bool,
    /// Gather the results of a sweep directory into sweep.csv and sweep_by_n.csv, and report
    /// runs that are missing or failed (exit 1 then).
    #[arg(long, value_name = "DIR")]
    collect: Option<PathBuf>,
    /// Slurm: partition.
    #[arg(long)]
    partition: Option<String>,
    /// Slurm: time limit per task (Slurm syntax, e.g. 02:00:00).
    #[arg(long)]
    slurm_time: Option<String>,
    /// Slurm: memory per task (e.g. 2G).
    #[arg(long)]
    mem: Option<String>,
    /// Slurm: CPUs per task.
    #[arg(long, default_value_t = 1)]
    cpus_per_task: u32,
    /// Slurm: extra `#SBATCH` option, verbatim (repeatable), e.g. --sbatch-arg=--account=phys.
    #[arg(long, allow_hyphen_values = true)]
    sbatch_arg: Vec<String>,
    /// Slurm: wait for the job array to finish (sbatch --wait), then collect.
    #[arg(long)]
    wait: bool,
    /// Slurm: write the script but do not submit it.
    #[arg(long)]
    no_submit: bool,
    /// Internal: run job number I of the plan in --out (what each Slurm array task does).
    #[arg(long, hide = true)]
    task: Option<usize>,
}

pub fn run(a: SweepArgs) -> Result<u8> {
    if let Some(dir) = &a.collect {
        return collect(dir);
    }
    if let Some(i) = a.task {
        return task(&a.out, i);
    }
    let plan = make_plan(&a)?;
    match a.executor.as_str() {
        "local" => local(&a, plan),
        "slurm" => slurm(&a, plan),
        other => bail!("--executor = {other:?}: allowed: local or slurm"),
    }
}

/// Builds the requested plan, validates every run's scene, merges with a stored plan.
fn make_plan(a: &SweepArgs) -> Result<Plan> {
    let Some(n_text) = &a.n else {
        bail!("--n is required: the N values of the sweep, e.g. --n 150,315,480 (or --collect DIR)");
    };
    let ns = sweep::parse_n_list(n_text)?;
    if !(1..=10_000).contains(&a.seeds) {
        bail!("--seeds = {}: allowed: 1 to 10000", a.seeds);
    }
    let engines = sweep::parse_engines(&a.engine)?;
    let src = super::read_source(&a.scene)?;
    let origin = a.scene.scene.as_ref().map_or_else(|| "(default)".to_string(), |p| p.display().to_string());
    // The scene's own N may not fit where the sweep's do: check it with the sweep's first N.
    let mut first = src.clone();
    first.overrides.push(format!("particles.n={}", ns[0]));
    let base = super::parse_source(&a.scene, &first)?;
    if !matches!(base.container, Container::Circle { .. }) {
        bail!("scene key `container.kind` = \"periodic\": a sweep measures radial profiles, it needs the circle");
    }
    let seeds: Vec<u64> = (0..a.seeds).map(|k| base.run.seed + k).collect();
    let mut plan = Plan::new(src.text, origin, src.overrides, &engines, &ns, &seeds);
    if engines.contains(&EngineKind::Lammps) {
        let lmp = granclust::lammps::runner::find(a.lmp.as_deref())?;
        plan.lmp = Some(std::fs::canonicalize(&lmp).unwrap_or(lmp));
    }
    // Every run's scene is checked before anything starts.
    for j in &plan.jobs {
        let s = job_scene(&plan, j).with_context(|| format!("run N = {}, seed {}", j.n, j.seed))?;
        if j.engine == EngineKind::Lammps {
            granclust::lammps::deck::build(&s).with_context(|| format!("LAMMPS deck for N = {}", j.n))?;
        }
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let stored = a.out.join(sweep::PLAN_FILE);
    if stored.exists() && !a.force {
        let mut old = Plan::read(&a.out)?;
        let added = old.merge(&plan, &a.out)?;
        if added > 0 {
            eprintln!("granclust sweep: {added} runs added to the sweep in {}", a.out.display());
        }
        plan = old;
    }
    atomic::write(&stored, serde_json::to_string_pretty(&plan)?.as_bytes())?;
    Ok(plan)
}

pub(super) fn job_scene(plan: &Plan, j: &Job) -> Result<Scene> {
    Scene::parse(&plan.scene_source, &plan.job_overrides(j)).map_err(|e| anyhow!("{e}"))
}

/// Runs one job into its directory (restarting it cleanly when a killed run left files) and
/// analyses it. `report` gets the run's simulated time.
fn run_job(dir: &Path, plan: &Plan, j: &Job, report: Option<super::run::Report>) -> Result<()> {
    let scene = job_scene(plan, j)?;
    let out = dir.join(&j.dir);
    // A killed or interrupted native run continues from its checkpoint when it has a sound
    // one; otherwise (files but no summary.json) it starts again from nothing.
    let mut resume = None;
    if sweep::run_state(&out) == RunState::Unfinished {
        if j.engine == EngineKind::Native {
            resume = super::checkpoint::RunCheckpoint::read(&out).ok();
        }
        if resume.is_none() {
            std::fs::remove_dir_all(&out).with_context(|| format!("cannot clear unfinished run {}", out.display()))?;
        }
    }
    std::fs::create_dir_all(&out)?;
    let _ = std::fs::remove_file(out.join(ANALYSIS_ERROR));
    let result = match j.engine {
        EngineKind::Native => {
            let checkpoints = Some(super::run::Checkpointing {
                source: super::checkpoint::SceneSource {
                    text: plan.scene_source.clone(),
                    overrides: plan.job_overrides(j),
                },
                interval: 300.0,
                resume,
                stop_at: None,
            });
            super::run::run_scene(&scene, &super::run::RunOptions::quiet(out.clone(), report, checkpoints)).map(|_| ())
        }
        EngineKind::Lammps => {
            let args = super::lammps_cmd::RunArgs::quiet(out.clone(), plan.lmp.clone());
            let quiet = |_: f64| {};
            let r: &(dyn Fn(f64) + Sync) = report.as_deref().map_or(&quiet, |f| f);
            super::lammps_cmd::run_lammps(&scene, &args, Some(r)).map(|_| ())
        }
    };
    result?;
    if scene.run.snapshots
        && let Err(e) = super::analyze::analyze_dir(&out, 50)
    {
        atomic::write(&out.join(ANALYSIS_ERROR), format!("{e:#}\n").as_bytes())?;
    }
    Ok(())
}

/// A failed analysis's message, kept in the run directory for `sweep.csv`.
const ANALYSIS_ERROR: &str = "analysis_error.txt";

/// Rows of every job, with analysis errors folded into the note.
pub(super) fn rows(dir: &Path, plan: &Plan) -> Result<Vec<sweep::Row>> {
    plan.jobs
        .iter()
        .map(|j| {
            let mut r = sweep::read_row(dir, j)?;
            if let Ok(msg) = std::fs::read_to_string(dir.join(&j.dir).join(ANALYSIS_ERROR)) {
                r.note = format!("analysis failed: {}", msg.trim().replace(['\n', ','], " "));
            }
            Ok(r)
        })
        .collect()
}

/// Writes sweep.csv and sweep_by_n.csv; returns the rows.
fn write_tables(dir: &Path, plan: &Plan) -> Result<Vec<sweep::Row>> {
    let rows = rows(dir, plan)?;
    atomic::write(&dir.join("sweep.csv"), sweep::write_rows_csv(&rows).as_bytes())?;
    atomic::write(&dir.join("sweep_by_n.csv"), sweep::write_aggregate_csv(&sweep::aggregate(&rows)).as_bytes())?;
    Ok(rows)
}

/// Prints one line per (engine, N) and the runs that did not complete; the exit code.
fn print_summary(dir: &Path, rows: &[sweep::Row]) -> u8 {
    for g in sweep::aggregate(rows) {
        let f = |c: Option<sweep::Combined>| {
            c.map_or_else(|| "-".to_string(), |c| format!("{:.4} ± {:.4}", c.mean, c.error))
        };
        eprintln!(
            "granclust sweep: {} N = {}: {}/{} runs, n_max/n_c = {}, sigma/R = {}, h/k = {}",
            g.engine,
            g.n,
            g.completed,
            g.runs,
            f(g.n_max_over_nc),
            f(g.sigma_over_r),
            f(g.relaxation_time)
        );
    }
    let bad: Vec<&sweep::Row> = rows.iter().filter(|r| r.status != "completed").collect();
    for r in &bad {
        eprintln!("granclust sweep: {} N = {} seed {}: {} {}", r.engine, r.n, r.seed, r.status, r.note);
    }
    eprintln!(
        "granclust sweep: {} of {} runs completed; {}/sweep.csv, {}/sweep_by_n.csv",
        rows.len() - bad.len(),
        rows.len(),
        dir.display(),
        dir.display()
    );
    if bad.is_empty() { EXIT_OK } else { EXIT_INCOMPLETE }
}

fn collect(dir: &Path) -> Result<u8> {
    let plan = Plan::read(dir)?;
    let rows = write_tables(dir, &plan)?;
    Ok(print_summary(dir, &rows))
}

fn pending(dir: &Path, plan: &Plan, force: bool) -> Vec<usize> {
    (0..plan.jobs.len())
        .filter(|&i| force || sweep::run_state(&dir.join(&plan.jobs[i].dir)) != RunState::Finished)
        .collect()
}

fn local(a: &SweepArgs, plan: Plan) -> Result<u8> {
    let dir = &a.out;
    granclust::interrupt::install();
    let mut todo = pending(dir, &plan, a.force);
    let jobs = a.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !(1..=1024).contains(&jobs) {
        bail!("--jobs = {jobs}: allowed: 1 to 1024");
    }
    let skipped = plan.jobs.len() - todo.len();
    eprintln!(
        "granclust sweep: {} runs, {} already finished (skipped), {} to run on {} workers",
        plan.jobs.len(),
        skipped,
        todo.len(),
        jobs.min(todo.len().max(1))
    );
    // Longest first (cost grows with N): the workers finish together.
    todo.sort_by_key(|&i| std::cmp::Reverse((plan.jobs[i].engine == EngineKind::Lammps, plan.jobs[i].n)));
    let scenes: Vec<Scene> = todo.iter().map(|&i| job_scene(&plan, &plan.jobs[i])).collect::<Result<_>>()?;
    let total: f64 = scenes.iter().map(|s| s.run.warmup + s.run.production).sum();
    let pb = ProgressBar::with_draw_target(Some((total * 1000.0).ceil() as u64), ProgressDrawTarget::stderr());
    pb.set_style(
        ProgressStyle::with_template("sweep {bar:30} {msg} [{elapsed_precise}, eta {eta}]")
            .expect("static template")
            .progress_chars("=> "),
    );
    let done_time = AtomicU64::new(0); // milli time units of finished runs
    let running: Vec<Arc<AtomicU64>> = todo.iter().map(|_| Arc::new(AtomicU64::new(0))).collect();
    let finished = AtomicUsize::new(0);
    let table_lock = Mutex::new(());
    let failures = Mutex::new(Vec::<String>::new());
    let n_todo = todo.len();
    let show = |pb: &ProgressBar| {
        let live: u64 = running.iter().map(|r| r.load(Ordering::Relaxed)).sum();
        pb.set_position(done_time.load(Ordering::Relaxed) + live);
        pb.set_message(format!("{}/{} runs", finished.load(Ordering::Relaxed), n_todo));
    };
    show(&pb);
    let run_one = |k: usize| {
        // After a signal the runs in progress checkpoint and stop; no new one starts.
        if granclust::interrupt::requested() {
            return;
        }
        let j = &plan.jobs[todo[k]];
        let slot = Arc::clone(&running[k]);
        let report: super::run::Report = Box::new(move |t: f64| slot.store((t * 1000.0) as u64, Ordering::Relaxed));
        let run_started = std::time::Instant::now();
        let result = run_job(dir, &plan, j, Some(report));
        let s = &scenes[k];
        running[k].store(0, Ordering::Relaxed);
        done_time.fetch_add(((s.run.warmup + s.run.production) * 1000.0) as u64, Ordering::Relaxed);
        let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
        // One line per finished run, printed also when stderr is a log file.
        let line = match (&result, sweep::read_row(dir, j)) {
            (Ok(()), Ok(r)) => format!(
                "{}, n_max/n_c = {}, sigma/R = {}",
                r.status,
                r.n_max_over_nc.map_or("-".into(), |v| format!("{:.4} ± {:.4}", v.0, v.1)),
                r.sigma_over_r.map_or("-".into(), |v| format!("{:.4} ± {:.4}", v.0, v.1))
            ),
            (Err(e), _) => format!("{e:#}"),
            (Ok(()), Err(e)) => format!("{e}"),
        };
        pb.suspend(|| {
            eprintln!(
                "granclust sweep: [{done}/{n_todo}] {} N = {} seed {} ({:.0} s): {line}",
                j.engine,
                j.n,
                j.seed,
                run_started.elapsed().as_secs_f64()
            )
        });
        if let Err(e) = result {
            failures
                .lock()
                .expect("no panics hold this lock")
                .push(format!("{} N = {} seed {}: {e:#}", j.engine, j.n, j.seed));
        }
        {
            let _g = table_lock.lock().expect("no panics hold this lock");
            if let Err(e) = write_tables(dir, &plan) {
                pb.suspend(|| eprintln!("granclust sweep: cannot update sweep.csv: {e:#}"));
            }
        }
        show(&pb);
    };
    std::thread::scope(|sc| {
        let workers = sc.spawn(|| pool(jobs, (0..n_todo).collect(), run_one));
        // The display is refreshed from the runs' reports by this thread, twice a second.
        while !workers.is_finished() {
            show(&pb);
            std::thread::sleep(std::time::Duration::from_millis(500));
        }
    });
    pb.finish_and_clear();
    if granclust::interrupt::requested() {
        write_tables(dir, &plan)?;
        eprintln!(
            "granclust sweep: interrupted; running runs wrote checkpoints. Rerun the same command to continue the sweep"
        );
        return Ok(super::EXIT_INTERRUPTED);
    }
    for f in failures.into_inner().expect("no panics hold this lock") {
        eprintln!("granclust sweep: run failed: {f}");
    }
    let rows = write_tables(dir, &plan)?;
    Ok(print_summary(dir, &rows))
}

/// What each Slurm array task runs: job `i` of the plan in `dir`.
fn task(dir: &Path, i: usize) -> Result<u8> {
    let plan = Plan::read(dir)?;
    let Some(j) = plan.jobs.get(i) else {
        bail!("--task = {i}: the sweep in {} has jobs 0 to {}", dir.display(), plan.jobs.len().saturating_sub(1));
    };
    if sweep::run_state(&dir.join(&j.dir)) == RunState::Finished {
        eprintln!("granclust sweep: task {i} ({}) already finished; nothing to do", j.dir);
        return Ok(EXIT_OK);
    }
    eprintln!("granclust sweep: task {i}: {} N = {} seed {} into {}", j.engine, j.n, j.seed, j.dir);
    let started = std::time::Instant::now();
    run_job(dir, &plan, j, Some(Box::new(|_| {})))?;
    eprintln!("granclust sweep: task {i} finished in {:.1} s", started.elapsed().as_secs_f64());
    Ok(EXIT_OK)
}

fn slurm(a: &SweepArgs, plan: Plan) -> Result<u8> {
    let dir = std::fs::canonicalize(&a.out).with_context(|| format!("cannot resolve {}", a.out.display()))?;
    if a.force {
        // Rerun everything: clear the finished runs' summaries so the tasks do not skip them.
        for j in &plan.jobs {
            let _ = std::fs::remove_file(dir.join(&j.dir).join("summary.json"));
        }
    }
    let todo = pending(&dir, &plan, false);
    if todo.is_empty() {
        eprintln!("granclust sweep: all {} runs already finished; collecting", plan.jobs.len());
        return collect(&dir);
    }
    if a.cpus_per_task == 0 {
        bail!("--cpus-per-task = 0: allowed: 1 or more");
    }
    let res = SlurmResources {
        partition: a.partition.clone(),
        time: a.slurm_time.clone(),
        mem: a.mem.clone(),
        cpus_per_task: a.cpus_per_task,
        max_parallel: a.jobs,
        extra: a.sbatch_arg.clone(),
    };
    let exe = std::env::current_exe().context("cannot locate the granclust binary for the job script")?;
    let exe = std::fs::canonicalize(&exe).unwrap_or(exe);
    std::fs::create_dir_all(dir.join("slurm"))?;
    let script_path = dir.join("slurm").join("sweep.sbatch");
    atomic::write(&script_path, sweep::sbatch_script(&dir, &exe, &todo, &res).as_bytes())?;
    if a.no_submit {
        eprintln!(
            "granclust sweep: wrote {} ({} array tasks); submit it with `sbatch {}`, then `granclust sweep --collect {}`",
            script_path.display(),
            todo.len(),
            script_path.display(),
            dir.display()
        );
        return Ok(EXIT_OK);
    }
    let mut cmd = std::process::Command::new("sbatch");
    cmd.arg("--parsable");
    if a.wait {
        cmd.arg("--wait");
    }
    cmd.arg(&script_path);
    let out = cmd.output().map_err(|e| {
        anyhow!(
            "cannot run sbatch ({e}); is Slurm installed? The script is in {}: submit it yourself",
            script_path.display()
        )
    })?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let job_id = stdout.lines().next().unwrap_or("").split(';').next().unwrap_or("").trim().to_string();
    if job_id.is_empty() || !job_id.chars().all(|c| c.is_ascii_digit()) {
        bail!(
            "sbatch refused the job array: {}",
            String::from_utf8_lossy(&out.stderr).trim().lines().last().unwrap_or("no message")
        );
    }
    let mut log = std::fs::read_to_string(dir.join("slurm").join("jobs.txt")).unwrap_or_default();
    log.push_str(&format!("{job_id} {}\n", sweep::compress_indices(&todo)));
    atomic::write(&dir.join("slurm").join("jobs.txt"), log.as_bytes())?;
    eprintln!(
        "granclust sweep: submitted Slurm job array {job_id} ({} tasks; logs in {}/slurm/)",
        todo.len(),
        dir.display()
    );
    if a.wait {
        if !out.status.success() {
            eprintln!("granclust sweep: sbatch --wait reports that some tasks failed; collecting what there is");
        }
        return collect(&dir);
    }
    eprintln!("granclust sweep: when it is done: granclust sweep --collect {}", dir.display());
    Ok(EXIT_OK)
}
