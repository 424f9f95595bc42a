//! Helpers shared by the integration tests: scenes from TOML snippets, engines, sampling.

use granclust::edmd::{self, Calendar, Engine, EventQueue};
use granclust::scene::Scene;

/// A scene from TOML text (panics on invalid text: test scenes are fixed).
pub fn scene(text: &str) -> Scene {
    Scene::parse(text, &[]).unwrap_or_else(|e| panic!("test scene invalid: {e}"))
}

/// A fresh engine with the fast queue.
pub fn engine(s: &Scene) -> Engine<Calendar> {
    edmd::build_fresh(s).unwrap_or_else(|e| panic!("engine: {e}"))
}

/// A fresh engine with any queue.
pub fn engine_with<Q: EventQueue>(s: &Scene) -> Engine<Q> {
    edmd::build_fresh(s).unwrap_or_else(|e| panic!("engine: {e}"))
}

/// Samples the engine every `dt` for `k` samples, handing positions and velocities to `f`.
pub fn sample<F: FnMut(&[[f64; 2]], &[[f64; 2]])>(e: &mut Engine<Calendar>, dt: f64, k: usize, mut f: F) {
    for _ in 0..k {
        let t = e.now() + dt;
        e.advance_to(t).unwrap_or_else(|err| panic!("advance: {err}"));
        let (x, v) = e.state();
        f(&x, &v);
    }
}

/// Mean and standard error of the mean from `b` equal batches of a series.
pub fn batch_mean(series: &[f64], b: usize) -> (f64, f64) {
    let len = series.len() / b * b;
    let means: Vec<f64> = series[..len].chunks(len / b).map(|c| c.iter().sum::<f64>() / c.len() as f64).collect();
    let m = means.iter().sum::<f64>() / b as f64;
    (m, granclust::observe::stats::standard_error_of_mean(&means))
}

/// Kolmogorov–Smirnov statistic of `xs` against Normal(0, s²).
pub fn ks_normal(xs: &mut [f64], s: f64) -> f64 {
    xs.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = xs.len() as f64;
    let mut d: f64 = 0.0;
    for (k, &x) in xs.iter().enumerate() {
        let cdf = granclust::observe::com::normal_cdf(x / s);
        d = d.max((cdf - k as f64 / n).abs()).max(((k + 1) as f64 / n - cdf).abs());
    }
    d
}

pub use granclust::run::memory::Trajectory;

/// Runs a scene: the series every `series_dt` from t = 0, snapshots every `snap_dt` after
/// `warmup`, until `warmup + production` (the library's in-memory recorder).
pub fn simulate(s: &Scene, warmup: f64, production: f64, snap_dt: f64, series_dt: f64) -> Trajectory {
    granclust::run::memory::record(engine(s), warmup, production, snap_dt, series_dt)
        .unwrap_or_else(|e| panic!("simulate: {e}"))
}

/// Runs the analysis on a trajectory.
pub fn analyse(tr: &Trajectory, radius: f64, warmup: f64, bins: usize) -> granclust::observe::analysis::Analysis {
    tr.analyse(radius, warmup, bins).unwrap_or_else(|e| panic!("analysis: {e}"))
}

/// The granclust binary built for these tests. It starts in the OS temporary directory, so a
/// command that falls back to a default output directory never writes into the checkout.
pub fn bin() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_granclust"));
    c.current_dir(std::env::temp_dir());
    c
}

/// A path inside a fresh temporary directory that is removed (with everything in it) when the
/// value is dropped, even when the test fails. The path itself does not exist yet, so commands
/// that refuse an existing output directory can create it.
pub struct Tmp {
    _root: tempfile::TempDir,
    path: std::path::PathBuf,
}

impl std::ops::Deref for Tmp {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.path
    }
}

impl AsRef<std::path::Path> for Tmp {
    fn as_ref(&self) -> &std::path::Path {
        &self.path
    }
}

impl AsRef<std::ffi::OsStr> for Tmp {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.path.as_os_str()
    }
}

/// A not-yet-existing path `name` inside a fresh temporary directory (see [`Tmp`]).
pub fn tmp(name: &str) -> Tmp {
    let root = tempfile::Builder::new().prefix("granclust-it-").tempdir().expect("a temporary directory");
    let path = root.path().join(name);
    Tmp { _root: root, path }
}

/// Like [`tmp`], but the directory exists (empty).
pub fn tmp_dir(name: &str) -> Tmp {
    let t = tmp(name);
    std::fs::create_dir_all(&*t).expect("create the temporary directory");
    t
}

/// A CSV file (read with the csv crate: quoted fields, named columns) as rows of named fields.
pub fn csv_table(path: &std::path::Path) -> Vec<std::collections::HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let head: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    r.records().map(|rec| head.iter().cloned().zip(rec.unwrap().iter().map(String::from)).collect()).collect()
}

/// Whether `lmp` is on PATH; without it a LAMMPS test skips (and fails under scripts/test.sh,
/// which sets GRANCLUST_REQUIRE_LAMMPS).
pub fn have_lammps() -> bool {
    if granclust::lammps::runner::find(None).is_ok() {
        return true;
    }
    assert!(std::env::var_os("GRANCLUST_REQUIRE_LAMMPS").is_none(), "lmp not found");
    eprintln!("skipped: lmp not found");
    false
}

/// Data rows in a LAMMPS series file (0 while it does not exist).
pub fn rows_in(path: &std::path::Path) -> usize {
    std::fs::read_to_string(path).map_or(0, |t| t.lines().filter(|l| !l.starts_with('#')).count())
}

/// Waits until the LAMMPS series file `path` has `rows` rows while `child` still runs; fails if
/// the child ends first (a finite run always ends, so the wait is bounded by the run itself).
pub fn wait_for_rows(child: &mut std::process::Child, path: &std::path::Path, rows: usize) {
    while rows_in(path) < rows {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before row {rows} of {}", path.display());
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}
