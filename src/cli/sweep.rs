//! `granclust sweep`: the arguments turned into [`SweepOptions`] and the executor's calls,
//! the outcome into text and an exit code.

use super::{EXIT_OK, SceneArgs};
use anyhow::{Context, Result, bail};
use granclust::sweep::exec::{self, SweepOptions, TaskOutcome};
use granclust::sweep::{self, SlurmOutcome, SlurmResources, SweepPlan};
use std::path::{Path, PathBuf};

/// Exit code when some run of the sweep did not complete.
const EXIT_INCOMPLETE: u8 = 1;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct SweepArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    price: super::PriceArgs,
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
    /// Which simulators: native, lammps, both, or auto (per N, the cheapest that meets
    /// --target, as `granclust plan` predicts it; plan.json and plan.md go into --out).
    #[arg(long, default_value = "native")]
    engine: String,
    /// With --engine auto: what the runs are for, as `granclust plan --target` (default: the
    /// scene's run.production).
    #[arg(long)]
    target: Option<String>,
    /// With --engine auto: calibration files merged onto the embedded one (`plan --calibrate`).
    #[arg(long, value_name = "FILE")]
    calibration: Vec<PathBuf>,
    /// Where the runs go: local (threads here) or slurm (an sbatch job array).
    #[arg(long, default_value = "local")]
    executor: String,
    /// The LAMMPS binary for --engine lammps|both (default: `lmp` on PATH).
    #[arg(long)]
    lmp: Option<PathBuf>,
    /// MPI ranks of every LAMMPS run (through `mpirun -np K`); under --executor slurm the
    /// LAMMPS runs go in their own job array whose tasks ask for K tasks (`#SBATCH --ntasks=K`).
    /// Locally, --jobs defaults to the cores divided by K.
    #[arg(long, value_name = "K")]
    lmp_np: Option<u32>,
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
    /// Slurm: time limit of every task (Slurm syntax, e.g. 02:00:00). Default: per job array,
    /// the smallest 10 min x 4^k at least twice the plan's predicted wall-clock time of its
    /// longest run (runs are grouped so that each asks for no more than that).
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
        return match exec::run_task(&a.out, i)? {
            TaskOutcome::AlreadyFinished(d) => {
                eprintln!("granclust sweep: task {i} ({d}) already finished; nothing to do");
                Ok(EXIT_OK)
            }
            TaskOutcome::Ran(s) => {
                eprintln!("granclust sweep: task {i} finished in {s:.1} s");
                Ok(EXIT_OK)
            }
        };
    }
    if !matches!(a.executor.as_str(), "local" | "slurm") {
        bail!("--executor = {:?}: allowed: local or slurm", a.executor);
    }
    let (opts, report) = sweep_options(&a)?;
    // A scene file's parse errors name the file.
    let named = |e: granclust::error::Error| match &a.scene.scene {
        Some(p) if matches!(e.root(), granclust::error::Error::Scene(_)) => anyhow::anyhow!("{}: {e}", p.display()),
        _ => e.into(),
    };
    if a.executor == "local" {
        let o = exec::sweep_local(&opts, report.as_ref(), a.jobs, a.price.pricing()?).map_err(named)?;
        return Ok(local(&a, o));
    }
    let (_lock, plan) = exec::begin(&opts, report.as_ref()).map_err(named)?;
    slurm(&a, plan)
}

/// The sweep the arguments ask for, and with `--engine auto` the plan that chose its engines.
fn sweep_options(a: &SweepArgs) -> Result<(SweepOptions, Option<granclust::plan::PlanReport>)> {
    let Some(n_text) = &a.n else {
        bail!("--n is required: the N values of the sweep, e.g. --n 150,315,480 (or --collect DIR)");
    };
    let source = super::read_source(&a.scene)?;
    let ns = sweep::parse_n_list(n_text)?;
    if a.engine != "auto" && (a.target.is_some() || !a.calibration.is_empty()) {
        bail!("--target and --calibration choose the engine: they need --engine auto");
    }
    let mut first = source.clone();
    first.overrides.push(format!("particles.n={}", ns[0]));
    let scene = super::parse_source(&a.scene, &first)?;
    let request = if a.engine == "auto" {
        let cores = a.lmp_np.unwrap_or_else(super::plan::cores_here);
        let calibration = Box::new(granclust::plan::Calibration::embedded_with(&a.calibration)?);
        exec::EngineRequest::Auto { target: a.target.as_deref(), calibration, cores }
    } else {
        exec::EngineRequest::Fixed(&a.engine)
    };
    let chosen = exec::select_engines(&scene, &ns, request, a.lmp.as_deref(), a.lmp_np)?;
    let report = chosen.plan.map(|(report, choices)| {
        say_choices(&report, &choices, &a.out);
        report
    });
    let opts = SweepOptions {
        source,
        origin: a.scene.scene.as_ref().map_or_else(|| "(default)".to_string(), |p| p.display().to_string()),
        ns,
        seeds: a.seeds,
        engines: chosen.engines,
        engine_per_n: chosen.engine_per_n,
        out: a.out.clone(),
        lmp: chosen.lmp,
        lmp_np: chosen.lmp_np,
        force: a.force,
    };
    Ok((opts, report))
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

/// `--engine auto`: the planner's engine for each N said on stderr with the reason; the plan
/// goes into --out with the sweep.
fn say_choices(report: &granclust::plan::PlanReport, choices: &[granclust::plan::EngineChoice], out: &Path) {
    for c in choices {
        eprintln!("granclust sweep: --engine auto: N = {}: {}", c.n, c.reason);
    }
    eprintln!(
        "granclust sweep: --engine auto: the plan predicts {:.3} core-hours for one seed per N (plan.md in {})",
        report.total_core_hours,
        out.display()
    );
}

/// One line per job array: its script, engine, ranks, time limit and N values.
fn say_arrays(dir: &Path, arrays: &[sweep::SlurmArray]) {
    for a in arrays {
        let ns: Vec<String> = a.ns.iter().map(|n| n.to_string()).collect();
        eprintln!(
            "granclust sweep: {}/slurm/{}: {} task{} of {}, --ntasks={}, --time={}, N = {}",
            dir.display(),
            a.script,
            a.indices.len(),
            if a.indices.len() == 1 { "" } else { "s" },
            a.engine,
            a.ntasks,
            a.time.as_deref().unwrap_or("(partition default)"),
            ns.join(",")
        );
    }
}

fn collect(dir: &Path) -> Result<u8> {
    let plan = SweepPlan::read(dir)?;
    let rows = exec::write_tables(dir, &plan)?;
    Ok(print_summary(dir, &rows))
}

/// How a local sweep ended, said on stderr; the exit code.
fn local(a: &SweepArgs, o: exec::LocalOutcome) -> u8 {
    if o.interrupted {
        eprintln!(
            "granclust sweep: interrupted; running runs wrote checkpoints. Rerun the same command to continue the sweep"
        );
        return super::EXIT_INTERRUPTED;
    }
    for f in &o.failures {
        eprintln!("granclust sweep: run failed: {f}");
    }
    print_summary(&a.out, &o.rows)
}

fn slurm(a: &SweepArgs, plan: SweepPlan) -> Result<u8> {
    let dir = std::fs::canonicalize(&a.out).with_context(|| format!("cannot resolve {}", a.out.display()))?;
    let res = SlurmResources {
        partition: a.partition.clone(),
        time: a.slurm_time.clone(),
        mem: a.mem.clone(),
        cpus_per_task: a.cpus_per_task,
        max_parallel: a.jobs,
        extra: a.sbatch_arg.clone(),
        ntasks: 1,
    };
    let exe = std::env::current_exe().context("cannot locate the granclust binary for the job script")?;
    let exe = std::fs::canonicalize(&exe).unwrap_or(exe);
    match sweep::submit_slurm(&dir, &plan, &res, &exe, a.force, a.no_submit, a.wait)? {
        SlurmOutcome::NothingToDo => {
            eprintln!("granclust sweep: all {} runs already finished; collecting", plan.jobs.len());
            collect(&dir)
        }
        SlurmOutcome::Written { arrays, tasks } => {
            say_arrays(&dir, &arrays);
            let how = match arrays.as_slice() {
                [one] => format!("`sbatch {}`", dir.join("slurm").join(&one.script).display()),
                _ => format!("`bash {}`", dir.join("slurm/submit.sh").display()),
            };
            eprintln!(
                "granclust sweep: wrote {} job array{} ({tasks} array tasks); submit with {how}, then `granclust sweep --collect {}`",
                arrays.len(),
                if arrays.len() == 1 { "" } else { "s" },
                dir.display()
            );
            Ok(EXIT_OK)
        }
        SlurmOutcome::Submitted { arrays, job_ids, tasks, all_succeeded } => {
            say_arrays(&dir, &arrays);
            eprintln!(
                "granclust sweep: submitted Slurm job array{} {} ({tasks} tasks; logs in {}/slurm/)",
                if job_ids.len() == 1 { "" } else { "s" },
                job_ids.join(", "),
                dir.display()
            );
            match all_succeeded {
                Some(ok) => {
                    if !ok {
                        eprintln!(
                            "granclust sweep: sbatch --wait reports that some tasks failed; collecting what there is"
                        );
                    }
                    collect(&dir)
                }
                None => {
                    eprintln!("granclust sweep: when it is done: granclust sweep --collect {}", dir.display());
                    Ok(EXIT_OK)
                }
            }
        }
    }
}
