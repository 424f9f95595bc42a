//! `granclust._native`: the PyO3 layer under the `granclust` Python package. Every function is
//! a library call; structured results cross as JSON text (the same keys as the files the CLI
//! writes), arrays as flat lists that the Python side turns into numpy arrays. Errors are
//! subclasses of `granclust.GranclustError`, one per kind of the library's errors, with its
//! one-line message (options spelt as Python keywords). A run releases the GIL and turns
//! Ctrl-C into the library's stop request, so it ends through the CLI's checkpoint path.

use granclust::error::{Error, ErrorKind};
use granclust::record::{RunCheckpoint, RunDir};
use granclust::run::{Checkpointing, RunOptions, analyze};
use granclust::scene::{Scene, SceneSource};
use pyo3::exceptions::{PyException, PyKeyboardInterrupt};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

pyo3::create_exception!(_native, GranclustError, PyException, "A granclust error: the library's one-line message.");
pyo3::create_exception!(
    _native,
    InputError,
    GranclustError,
    "A scene key, an argument or a combination of them that cannot be run."
);
pyo3::create_exception!(
    _native,
    FileSystemError,
    GranclustError,
    "A file or directory that cannot be read or written."
);
pyo3::create_exception!(
    _native,
    DamagedDataError,
    GranclustError,
    "Data on disk that is damaged, incomplete or of another run."
);
pyo3::create_exception!(
    _native,
    EngineError,
    GranclustError,
    "The engine failed (inelastic collapse, a non-finite state, a violated invariant)."
);
pyo3::create_exception!(_native, LammpsError, GranclustError, "LAMMPS ran and failed.");
pyo3::create_exception!(
    _native,
    LammpsNotFoundError,
    LammpsError,
    "LAMMPS is not installed, or the binary named does not run."
);
pyo3::create_exception!(
    _native,
    InUseError,
    GranclustError,
    "Another process holds the directory or is still writing it."
);
pyo3::create_exception!(
    _native,
    FailedError,
    GranclustError,
    "An outside tool (ffmpeg, sbatch) or a numerical solver failed."
);
pyo3::create_exception!(
    _native,
    RunInterrupted,
    PyKeyboardInterrupt,
    "Ctrl-C (or a stop request) ended a run after its checkpoint was written."
);

/// The library's error as the Python exception of its kind.
fn py_err(e: impl Into<Error>) -> PyErr {
    let e: Error = e.into();
    let m = e.to_string();
    match e.kind() {
        ErrorKind::Input => InputError::new_err(m),
        ErrorKind::Io => FileSystemError::new_err(m),
        ErrorKind::Damaged => DamagedDataError::new_err(m),
        ErrorKind::Engine => EngineError::new_err(m),
        ErrorKind::LammpsMissing => LammpsNotFoundError::new_err(m),
        ErrorKind::Lammps => LammpsError::new_err(m),
        ErrorKind::Interrupted => RunInterrupted::new_err(m),
        ErrorKind::InUse => InUseError::new_err(m),
        ErrorKind::Failed => FailedError::new_err(m),
    }
}

fn json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| GranclustError::new_err(e.to_string()))
}

/// The embedded default scene (commented TOML).
#[pyfunction]
fn default_scene_text() -> &'static str {
    granclust::scene::DEFAULT_SCENE
}

/// The scene `text` with `overrides` (`key=value`), validated; as JSON.
#[pyfunction]
fn resolve_scene(text: &str, overrides: Vec<String>) -> PyResult<String> {
    json(&Scene::parse(text, &overrides).map_err(py_err)?)
}

/// Runs `work` on its own thread with the GIL released; Python's signal handlers run every
/// 50 ms, and a KeyboardInterrupt becomes the library's stop request (the run writes its
/// checkpoint and returns `Error::Interrupted`).
fn detached<T: Send + 'static>(py: Python<'_>, work: impl FnOnce() -> T + Send + 'static) -> T {
    let handle = std::thread::spawn(work);
    loop {
        py.detach(|| {
            for _ in 0..5 {
                if handle.is_finished() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(10));
            }
        });
        if handle.is_finished() {
            break;
        }
        if py.check_signals().is_err() {
            granclust::interrupt::request();
        }
    }
    let out = match handle.join() {
        Ok(v) => v,
        Err(panic) => std::panic::resume_unwind(panic),
    };
    granclust::interrupt::clear();
    out
}

/// Runs the scene into `out` as `granclust run` does (checkpoints every 300 s and on Ctrl-C,
/// the analysis at the end unless `analyze` is false); `summary.json` as JSON.
#[pyfunction]
#[pyo3(signature = (text, overrides, out, progress = false, force = false, analyze = true, max_hours = Some(granclust::cost::DEFAULT_MAX_HOURS)))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    text: String,
    overrides: Vec<String>,
    out: PathBuf,
    progress: bool,
    force: bool,
    analyze: bool,
    max_hours: Option<f64>,
) -> PyResult<String> {
    let scene = Scene::parse(&text, &overrides).map_err(py_err)?;
    let source = SceneSource { text, overrides };
    let opts = RunOptions {
        out,
        force,
        check: false,
        analyze,
        progress,
        report: None,
        checkpoints: Some(Checkpointing::every_default(source)),
        predicted_wall_clock_seconds: granclust::plan::predict_native_seconds(&scene),
        pricing: granclust::cost::Pricing::top_level(max_hours),
    };
    let report = detached(py, move || granclust::run::run_scene(&scene, &opts)).map_err(py_err)?;
    json(&report.summary)
}

/// Continues the interrupted run in `out` (`granclust run --resume --out OUT`).
#[pyfunction]
#[pyo3(signature = (out, progress = false))]
fn resume(py: Python<'_>, out: PathBuf, progress: bool) -> PyResult<String> {
    let c = RunCheckpoint::read(&out).map_err(py_err)?;
    let scene = c.scene().map_err(py_err)?;
    let source = c.source.clone();
    let opts = RunOptions {
        out,
        force: false,
        check: false,
        analyze: true,
        progress,
        report: None,
        checkpoints: Some(Checkpointing { resume: Some(c), ..Checkpointing::every_default(source) }),
        predicted_wall_clock_seconds: granclust::plan::predict_native_seconds(&scene),
        pricing: granclust::cost::Pricing::Inside,
    };
    let report = detached(py, move || granclust::run::run_scene(&scene, &opts)).map_err(py_err)?;
    json(&report.summary)
}

/// The `summary.json` of a finished run, after the checks every reader makes (not in
/// progress, not interrupted, every data file the one the run recorded).
#[pyfunction]
fn open_run(dir: PathBuf) -> PyResult<String> {
    json(&RunDir::finished_summary(&dir).map_err(py_err)?)
}

/// The steady-state analysis of a finished run with `bins` radial bins, writing nothing:
/// (analysis, profile rows, COM-PDF rows) as JSON, the rows with the CSV files' columns.
#[pyfunction]
#[pyo3(signature = (dir, bins = granclust::run::DEFAULT_PROFILE_BINS))]
fn analysis(py: Python<'_>, dir: PathBuf, bins: usize) -> PyResult<(String, String, String)> {
    if !(2..=10_000).contains(&bins) {
        return Err(InputError::new_err(format!("bins = {bins}: must be between 2 and 10000")));
    }
    let an = detached(py, move || -> granclust::error::Result<_> {
        let data = RunDir::load(&dir)?;
        Ok(granclust::observe::analysis::analyse(&data.input(bins, f64::INFINITY))?)
    })
    .map_err(py_err)?;
    Ok((json(&an)?, json(&analyze::profile_rows(&an))?, json(&analyze::com_pdf_rows(&an))?))
}

/// Frame `k` of a snapshot file as the Rust reader returns it: (time, [x, y, vx, vy] per disk
/// flattened).
#[pyfunction]
fn read_frame(path: PathBuf, k: usize) -> PyResult<(f64, Vec<f64>)> {
    let mut r = granclust::io::snapshot::SnapshotReader::open(&path).map_err(py_err)?;
    let f = r.frame(k).map_err(py_err)?;
    Ok((f.time, f.x.iter().zip(&f.v).flat_map(|(x, v)| [x[0], x[1], v[0], v[1]]).collect()))
}

/// ψ₆ of every disk of one frame (positions flattened x, y, …), neighbours closer than
/// `cutoff`, by the minimum image in a periodic box of side `periodic`: [re, im] flattened.
#[pyfunction]
#[pyo3(signature = (x, cutoff, periodic = None))]
fn psi6(x: Vec<f64>, cutoff: f64, periodic: Option<f64>) -> PyResult<Vec<f64>> {
    let valid = x.len().is_multiple_of(2) && cutoff.is_finite() && cutoff > 0.0;
    if !valid || periodic.is_some_and(|l| !(l.is_finite() && l > 0.0)) {
        return Err(py_err(granclust::err!(
            "psi6: positions must come in (x, y) pairs, cutoff = {cutoff} and periodic = {periodic:?} finite and > 0"
        )));
    }
    let pts: Vec<[f64; 2]> = x.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
    let (psi, _) = granclust::observe::hexatic::psi6(&pts, cutoff, periodic);
    Ok(psi.iter().flat_map(|z| [z.re, z.im]).collect())
}

/// `granclust export`: the snapshots of run directory `dir` as `format` (extxyz, lammps-dump,
/// gsd) into `out`, frames as a Python slice string ("" for all): the number of frames written.
#[pyfunction]
#[pyo3(signature = (dir, out, format, frames = None))]
fn export(dir: PathBuf, out: PathBuf, format: &str, frames: Option<&str>) -> PyResult<usize> {
    use granclust::io::export::{self, Format, FrameRange};
    let format = Format::parse(format).map_err(py_err)?;
    let range = frames.map(FrameRange::parse).transpose().map_err(py_err)?.unwrap_or(FrameRange::ALL);
    let snapshots = RunDir::verified_snapshots(&dir).map_err(py_err)?;
    Ok(export::export(&snapshots, &out, format, range, |_, _| {}).map_err(py_err)?.frames)
}

/// The hydrostatic profiles for the scene (or the given Λ, f): JSON of the theory report and,
/// per relation, `r_over_R`, `n_over_nc`, `T_over_T0`.
#[pyfunction]
#[pyo3(signature = (text, overrides, relations = "both", lambda_ = None, f = None, points = 400))]
fn theory(
    text: &str,
    overrides: Vec<String>,
    relations: &str,
    lambda_: Option<f64>,
    f: Option<f64>,
    points: usize,
) -> PyResult<String> {
    use granclust::study::theory::Relations;
    let scene = Scene::parse(text, &overrides).map_err(py_err)?;
    let rel = match relations {
        "grossman" => Relations::Grossman,
        "enskog" => Relations::Enskog,
        "both" => Relations::Both,
        other => {
            return Err(GranclustError::new_err(format!(
                "relations = {other:?}: allowed: \"grossman\", \"enskog\" or \"both\""
            )));
        }
    };
    let (report, profiles) = granclust::study::theory::solve(&scene, rel, lambda_, f, points).map_err(py_err)?;
    let profiles: Vec<_> = profiles
        .iter()
        .map(|p| {
            serde_json::json!({
                "relation": p.relation, "r_over_R": p.r, "n_over_nc": p.density, "T_over_T0": p.temperature,
            })
        })
        .collect();
    json(&serde_json::json!({ "report": report, "profiles": profiles }))
}

/// The marginal-stability wave number k at Λ for each f (None where no marginal solution
/// exists), by the shooting method of `granclust stability`.
#[pyfunction]
fn marginal_k(lambda_: f64, f: Vec<f64>) -> PyResult<Vec<Option<f64>>> {
    f.iter().map(|&f| granclust::theory::stability::k_shooting(lambda_, f).map_err(py_err)).collect()
}

/// The largest marginal k over f at Λ and the f where it is reached (None: stable for all k).
#[pyfunction]
#[pyo3(signature = (lambda_, scan = 240))]
fn k_max(lambda_: f64, scan: usize) -> PyResult<Option<(f64, f64)>> {
    granclust::theory::stability::k_max(lambda_, scan).map_err(py_err)
}

/// A job's pricing from Python's `max_hours` (None: no limit), checked as `--max-hours` is.
fn pricing(max_hours: Option<f64>) -> PyResult<granclust::cost::Pricing> {
    if let Some(h) = max_hours
        && !(h.is_finite() && h > 0.0)
    {
        return Err(InputError::new_err(format!(
            "max_hours = {h}: allowed: a positive number of hours (or None for no limit)"
        )));
    }
    Ok(granclust::cost::Pricing::top_level(max_hours))
}

/// The N values of a sweep or plan: "150,315" or "150:5055:165".
fn n_list(ns: &str) -> PyResult<Vec<usize>> {
    granclust::sweep::parse_n_list(ns).map_err(py_err)
}

/// `granclust lammps-run`: the scene through LAMMPS into `out` (on `np` ranks through
/// `mpirun`), analysed as the CLI does; `summary.json` as JSON. With `resume`, the scene is the
/// interrupted run's unless one is given (it must then agree).
#[pyfunction]
#[pyo3(signature = (text, overrides, out, lmp = None, np = None, time_limit = None, force = false, resume = false, checkpoint_interval = None, progress = false, max_hours = Some(granclust::cost::DEFAULT_MAX_HOURS)))]
#[allow(clippy::too_many_arguments)]
fn lammps_run(
    py: Python<'_>,
    text: Option<String>,
    overrides: Vec<String>,
    out: PathBuf,
    lmp: Option<PathBuf>,
    np: Option<u32>,
    time_limit: Option<f64>,
    force: bool,
    resume: bool,
    checkpoint_interval: Option<f64>,
    progress: bool,
    max_hours: Option<f64>,
) -> PyResult<String> {
    use granclust::lammps::run::{LammpsRunOptions, check_ranks, run_lammps};
    check_ranks("np", np).map_err(py_err)?;
    if resume && force {
        return Err(InputError::new_err(
            "resume=True and force=True: choose one (force starts afresh, resume continues)",
        ));
    }
    let scene = match text {
        Some(t) => Scene::parse(&t, &overrides).map_err(py_err)?,
        None if resume => granclust::lammps::segments::SegmentLog::read(&out).map_err(py_err)?.scene,
        None => Scene::parse(granclust::scene::DEFAULT_SCENE, &overrides).map_err(py_err)?,
    };
    let lmp = granclust::lammps::runner::find(lmp.as_deref()).map_err(py_err)?;
    let opts = LammpsRunOptions {
        checkpoint_interval,
        resume,
        out: out.clone(),
        lmp,
        np,
        time_limit,
        force,
        progress,
        report: None,
        predicted_wall_clock_seconds: granclust::plan::predict_lammps_seconds(&scene, np),
        pricing: pricing(max_hours)?,
    };
    let circle = matches!(scene.container, granclust::scene::Container::Circle { .. });
    detached(py, move || -> granclust::error::Result<()> {
        run_lammps(&scene, &opts)?;
        if circle && let Err(e) = granclust::run::analyze_and_record(&opts.out, granclust::run::DEFAULT_PROFILE_BINS) {
            eprintln!("granclust.lammps_run: analysis skipped: {e}");
        }
        Ok(())
    })
    .map_err(py_err)?;
    json(&RunDir::finished_summary(&out).map_err(py_err)?)
}

/// `granclust cross-check`: the native engine against LAMMPS (and the theory) into `out`;
/// `crosscheck.json` as JSON and the profile's comparison rows (`crosscheck.csv`) as JSON.
#[pyfunction]
#[pyo3(signature = (text, overrides, scene_given, out, lmp = None, time_limit = None, z = 3.0, force = false, seeds = 1, jobs = None, native = vec![], lammps = vec![], engine = "native", progress = false, max_hours = Some(granclust::cost::DEFAULT_MAX_HOURS)))]
#[allow(clippy::too_many_arguments)]
fn cross_check(
    py: Python<'_>,
    text: String,
    overrides: Vec<String>,
    scene_given: bool,
    out: PathBuf,
    lmp: Option<PathBuf>,
    time_limit: Option<f64>,
    z: f64,
    force: bool,
    seeds: usize,
    jobs: Option<usize>,
    native: Vec<PathBuf>,
    lammps: Vec<PathBuf>,
    engine: &str,
    progress: bool,
    max_hours: Option<f64>,
) -> PyResult<(String, String)> {
    use granclust::crosscheck::{CrossCheckOptions, NativeEngine, cross_check};
    let scene = Scene::parse(&text, &overrides).map_err(py_err)?;
    let native_engine = match engine {
        "native" => NativeEngine::AsGiven,
        "auto" => NativeEngine::Auto { calibration: vec![] },
        other => return Err(InputError::new_err(format!("engine = {other:?}: allowed: \"native\" or \"auto\""))),
    };
    // As the CLI: an explicit lmp that does not run is an error; a missing `lmp` on PATH
    // compares the engine with the theory only.
    let lmp = if lammps.is_empty() {
        granclust::lammps::runner::find_or_skip(lmp.as_deref()).map_err(py_err)?.ok()
    } else {
        None
    };
    let opts = CrossCheckOptions {
        out: out.clone(),
        lmp,
        time_limit,
        z,
        force,
        progress,
        seeds,
        jobs: jobs.unwrap_or_else(granclust::pool::cores),
        model_errors: None,
        wall_runs: None,
        native_dirs: native,
        lammps_dirs: lammps,
        native_engine,
        scene_given,
        pricing: pricing(max_hours)?,
    };
    let report = detached(py, move || cross_check(&scene, &opts)).map_err(py_err)?;
    let rows =
        granclust::io::table::read::<granclust::record::crosscheck::ProfileComparisonRow>(&out.join("crosscheck.csv"))
            .map_err(py_err)?;
    Ok((json(&report)?, json(&rows)?))
}

/// `granclust sweep` on this machine: every (engine, N, seed) run into `out` (finished runs
/// skipped, interrupted ones continued), `sweep.csv` and `sweep_by_n.csv` written; JSON of the
/// rows, the rows by N, the failures and whether a stop request ended it.
#[pyfunction]
#[pyo3(signature = (text, overrides, origin, n, out, seeds = 1, jobs = None, engine = "native", target = None, lmp = None, lmp_np = None, force = false, max_hours = Some(granclust::cost::DEFAULT_MAX_HOURS)))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    text: String,
    overrides: Vec<String>,
    origin: String,
    n: &str,
    out: PathBuf,
    seeds: u64,
    jobs: Option<usize>,
    engine: &str,
    target: Option<&str>,
    lmp: Option<PathBuf>,
    lmp_np: Option<u32>,
    force: bool,
    max_hours: Option<f64>,
) -> PyResult<String> {
    use granclust::sweep::exec::{self, EngineRequest, SweepOptions};
    let ns = n_list(n)?;
    let source = SceneSource { text, overrides };
    if engine != "auto" && target.is_some() {
        return Err(InputError::new_err("target chooses the engine: it needs engine=\"auto\""));
    }
    let mut first = source.clone();
    first.overrides.push(format!("particles.n={}", ns.first().copied().unwrap_or(1)));
    let scene = Scene::parse(&first.text, &first.overrides).map_err(py_err)?;
    let request = if engine == "auto" {
        let cores = lmp_np.unwrap_or(granclust::pool::cores() as u32);
        EngineRequest::Auto { target, calibration: Box::new(granclust::plan::Calibration::embedded()), cores }
    } else {
        EngineRequest::Fixed(engine)
    };
    let chosen = exec::select_engines(&scene, &ns, request, lmp.as_deref(), lmp_np).map_err(py_err)?;
    let report = chosen.plan.map(|(report, _)| report);
    let opts = SweepOptions {
        source,
        origin,
        ns,
        seeds,
        engines: chosen.engines,
        engine_per_n: chosen.engine_per_n,
        out,
        lmp: chosen.lmp,
        lmp_np: chosen.lmp_np,
        force,
    };
    let pricing = pricing(max_hours)?;
    let o = detached(py, move || exec::sweep_local(&opts, report.as_ref(), jobs, pricing)).map_err(py_err)?;
    let by_n = granclust::sweep::aggregate_rows(&granclust::sweep::aggregate(&o.rows));
    json(&serde_json::json!({
        "rows": o.rows, "by_n": by_n, "failures": o.failures, "interrupted": o.interrupted,
    }))
}

/// `granclust plan`: each engine's predicted cost to reach `target` at each N on `cores`, and
/// the choice; (`plan.json` as JSON, `plan.md`).
#[pyfunction]
#[pyo3(signature = (text, overrides, n, target = None, cores = None))]
fn plan(
    text: &str,
    overrides: Vec<String>,
    n: &str,
    target: Option<&str>,
    cores: Option<u32>,
) -> PyResult<(String, String)> {
    use granclust::plan::{Calibration, PlanOptions, Target};
    let scene = Scene::parse(text, &overrides).map_err(py_err)?;
    let ns = n_list(n)?;
    let target = match target {
        Some(t) => Target::parse(t).map_err(py_err)?,
        None => Target::Production(scene.run.production),
    };
    let cores = cores.unwrap_or(granclust::pool::cores() as u32);
    if cores == 0 {
        return Err(InputError::new_err("cores = 0: allowed: 1 or more"));
    }
    let report =
        granclust::plan::plan(&scene, &PlanOptions { ns, target, cores, calibration: Calibration::embedded() })
            .map_err(py_err)?;
    Ok((json(&report)?, granclust::plan::markdown(&report)))
}

/// `granclust coverage`: K seeds of the scene into `out`, each estimate's coverage of the
/// ensemble mean by its own error bar; the rows of `coverage.csv` as JSON.
#[pyfunction]
#[pyo3(signature = (text, overrides, out, seeds = 16, jobs = None, force = false, progress = false, max_hours = Some(granclust::cost::DEFAULT_MAX_HOURS)))]
#[allow(clippy::too_many_arguments)]
fn coverage(
    py: Python<'_>,
    text: String,
    overrides: Vec<String>,
    out: PathBuf,
    seeds: usize,
    jobs: Option<usize>,
    force: bool,
    progress: bool,
    max_hours: Option<f64>,
) -> PyResult<String> {
    use granclust::study::coverage::{CoverageOptions, coverage};
    let scene = Scene::parse(&text, &overrides).map_err(py_err)?;
    let opts = CoverageOptions {
        scene,
        seeds,
        out,
        jobs: jobs.unwrap_or_else(granclust::pool::cores),
        force,
        progress,
        pricing: pricing(max_hours)?,
    };
    json(&detached(py, move || coverage(&opts)).map_err(py_err)?)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Ctrl-C stays Python's: the library never installs its own signal handler here.
    granclust::interrupt::leave_signals_to_host();
    // The library's messages spell options as Python keywords (`force=True`, `seeds`).
    granclust::error::set_frontend(granclust::error::Frontend::Python);
    let py = m.py();
    m.add("GranclustError", py.get_type::<GranclustError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("FileSystemError", py.get_type::<FileSystemError>())?;
    m.add("DamagedDataError", py.get_type::<DamagedDataError>())?;
    m.add("EngineError", py.get_type::<EngineError>())?;
    m.add("LammpsError", py.get_type::<LammpsError>())?;
    m.add("LammpsNotFoundError", py.get_type::<LammpsNotFoundError>())?;
    m.add("InUseError", py.get_type::<InUseError>())?;
    m.add("FailedError", py.get_type::<FailedError>())?;
    m.add("RunInterrupted", py.get_type::<RunInterrupted>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(default_scene_text, m)?)?;
    m.add_function(wrap_pyfunction!(resolve_scene, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(resume, m)?)?;
    m.add_function(wrap_pyfunction!(open_run, m)?)?;
    m.add_function(wrap_pyfunction!(analysis, m)?)?;
    m.add_function(wrap_pyfunction!(read_frame, m)?)?;
    m.add_function(wrap_pyfunction!(psi6, m)?)?;
    m.add_function(wrap_pyfunction!(export, m)?)?;
    m.add_function(wrap_pyfunction!(theory, m)?)?;
    m.add_function(wrap_pyfunction!(marginal_k, m)?)?;
    m.add_function(wrap_pyfunction!(k_max, m)?)?;
    m.add_function(wrap_pyfunction!(lammps_run, m)?)?;
    m.add_function(wrap_pyfunction!(cross_check, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(coverage, m)?)?;
    Ok(())
}
