//! The cross-check as a library function: the native engine, LAMMPS and the Grossman theory
//! on one scene, with verdicts under model errors derived from the trade-off study's
//! measurements (`compare::model_error`); `crosscheck.md`, `crosscheck.csv`,
//! `crosscheck.json`, `crosscheck_profile.png`. It validates the request ([`request`]), reads
//! or runs each side (`sides`), judges them (`judge`) and writes the report (`report`).

mod judge;
mod report;
pub mod request;
mod sides;

pub use request::{LammpsSide, NativeSide, Request, RunPlan};

use crate::compare::model_error;
use crate::error::Result;
use crate::record::crosscheck::CrossCheckReport;
use crate::scene::Scene;
use judge::LammpsFacts;
use sides::{Bars, Given, Scenes, realized_wall_temperature, side, side_with};
use std::path::PathBuf;

/// Extra confidence multiplier for the profile's bins: many bins are compared at once, so the
/// per-bin threshold is raised to keep false alarms rare (for 50 independent bins of agreeing
/// runs, a bin beyond z = 3 turns up in 13 % of cross-checks, one beyond 3.5 in 2 %).
pub const BIN_Z_MARGIN: f64 = 0.5;

/// What the cross-check needs besides the scene.
pub struct CrossCheckOptions {
    /// Output directory (`native/`, `lammps/` and the comparison files).
    pub out: PathBuf,
    /// The LAMMPS binary; `None` compares the engine with the theory only.
    pub lmp: Option<PathBuf>,
    /// Stop LAMMPS after this many wall-clock seconds.
    pub time_limit: Option<f64>,
    /// Confidence multiplier for the scalar verdicts.
    pub z: f64,
    /// Replace an earlier cross-check in `out`.
    pub force: bool,
    /// Show the native run's and LAMMPS's progress.
    pub progress: bool,
    /// Seeds per engine: 1 judges by each run's own error bars; K ≥ 4 by the spread over the K
    /// seeds (sd/√K), the most robust bar there is.
    pub seeds: usize,
    /// Runs at once when seeds > 1.
    pub jobs: usize,
    /// The trade-off table (`tradeoff.csv`) the model errors are derived from; `None` uses the
    /// one shipped with granclust (data/tradeoff.csv).
    pub model_errors: Option<PathBuf>,
    /// The long wall comparisons (`wall_runs.csv`) pooled into the wall terms; `None` uses the
    /// one shipped with granclust (data/wall_runs.csv).
    pub wall_runs: Option<PathBuf>,
    /// Finished native runs to compare instead of running them (the first one's scene is the
    /// scene): one run is judged by its own bars, K ≥ 4 runs of one scene at distinct seeds by
    /// the spread over them (sd/√K), e.g. to re-judge a `--seeds K` cross-check's runs.
    pub native_dirs: Vec<PathBuf>,
    /// Finished LAMMPS runs to compare instead of running LAMMPS (the first one's scene gives
    /// the model errors: kn and the wall it ran with). One run is judged by its own bars; with
    /// `seeds` ≥ 4 the native side is then the same-start ensemble: the native engine on the
    /// LAMMPS run's own scene (its start, warm-up, production and intervals) at K seeds,
    /// against which the one LAMMPS run is judged. K ≥ 4 runs of one scene at distinct seeds
    /// are one side judged by the spread over them (sd/√K), against the native side's own
    /// bars (e.g. one long native run against LAMMPS seeds run on a cluster).
    pub lammps_dirs: Vec<PathBuf>,
    /// How the native side's engine is chosen: the scene as given (with its own
    /// `collisions.tc`, if any), or the variant the planner picks. LAMMPS always runs without
    /// the TC model, as soft disks have no TC counterpart and cannot collapse.
    pub native_engine: NativeEngine,
    /// Whether the caller chose the scene (a file or overrides) rather than taking the
    /// default: refused where a finished run's own scene is the native side's.
    pub scene_given: bool,
    /// How the job is priced before it starts (the command line's is a limit of
    /// [`crate::cost::DEFAULT_MAX_HOURS`]).
    pub pricing: crate::cost::Pricing,
}

/// How the native side of a cross-check runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum NativeEngine {
    /// The scene as given.
    #[default]
    AsGiven,
    /// The native variant `granclust plan` picks for the scene's production (`--engine auto`):
    /// the plain engine, or the calibrated TC model where the plain one collapses or runs out
    /// of f64 precision. The calibration files are merged onto the embedded one.
    Auto {
        /// Calibration files (`plan --calibrate` output).
        calibration: Vec<PathBuf>,
    },
}

impl CrossCheckOptions {
    /// What was asked, as the request planner takes it.
    pub fn request(&self) -> Request {
        Request {
            seeds: self.seeds,
            native_runs: self.native_dirs.len(),
            lammps_runs: self.lammps_dirs.len(),
            scene_given: self.scene_given,
            engine_auto: matches!(self.native_engine, NativeEngine::Auto { .. }),
        }
    }
}

/// The price of the runs a cross-check makes: the native side's seeds, then LAMMPS's, each on
/// the `jobs` workers (finished runs cost nothing).
fn price(plan: &RunPlan, scenes: &Scenes, a: &CrossCheckOptions) -> crate::cost::Price {
    let (native_runs, lammps_runs) = (
        match plan.native {
            NativeSide::Finished { .. } => 0,
            NativeSide::RunScene { seeds } | NativeSide::RunLammpsScene { seeds } => seeds,
        },
        match (plan.lammps, &a.lmp) {
            (LammpsSide::Run { seeds }, Some(_)) => seeds,
            _ => 0,
        },
    );
    let native = crate::plan::predict_native_seconds(&scenes.native);
    let lammps = crate::plan::predict_lammps_seconds(&scenes.lammps, None);
    let side = |runs: usize, each: Option<f64>| {
        if runs == 0 { Some(0.0) } else { crate::cost::on_workers(&vec![each; runs], a.jobs) }
    };
    let (n, l) = (side(native_runs, native), side(lammps_runs, lammps));
    let part = |what: &str, runs: usize, s: Option<f64>| {
        (runs > 0).then(|| match s {
            Some(s) => format!("{what} {} × {runs}", crate::cost::duration(s)),
            None => format!("{what} × {runs}"),
        })
    };
    let parts: Vec<String> =
        [part("native", native_runs, native), part("LAMMPS", lammps_runs, lammps)].into_iter().flatten().collect();
    let s = &scenes.native;
    crate::cost::Price {
        job: "cross-check".into(),
        what: format!(
            "N = {}, {} time units; {}",
            s.particles.n,
            s.run.warmup + s.run.production,
            if parts.is_empty() { "finished runs only".to_string() } else { parts.join(", ") }
        ),
        seconds: n.zip(l).map(|(n, l)| n + l),
        cheaper: format!(
            "cross-check a small scene (`granclust cross-check scenes/crosscheck-small.toml` takes a few minutes), shorten the scene key run.production, or compare runs finished elsewhere ({} DIR, {} DIR)",
            crate::error::opt("native"),
            crate::error::opt("lammps")
        ),
    }
}

/// Runs the native engine (and LAMMPS when given) on the scene, or takes finished runs
/// (`native_dirs`, `lammps_dirs`), and compares them with each other and with the theory;
/// writes the comparison files into `a.out`. `scene` is the scene given (ignored where a
/// finished run's own scene is the native side's).
pub fn cross_check(scene: &Scene, a: &CrossCheckOptions) -> Result<CrossCheckReport> {
    let plan = request::plan(&a.request())?;
    let given = Given::load(a)?;
    let scenes = Scenes::of(scene, a, &plan, &given)?;
    price(&plan, &scenes, a).apply(a.pricing)?;
    if a.out.join("crosscheck.md").exists() && !a.force {
        crate::fail!(
            "{} already holds a cross-check; choose another {} or pass {}",
            a.out.display(),
            crate::error::opt("out"),
            crate::error::switch("force")
        );
    }
    // Derived before any run, so a bad table is refused at once; a finished LAMMPS run's own
    // kn and wall give them.
    let model = model_error::for_scene(scenes.lammps_as_run(), a.model_errors.as_deref(), a.wall_runs.as_deref())?;
    let _lock = crate::io::lock::DirLock::acquire(&a.out, "cross-check", a.force)?;
    let native = sides::native_side(&plan, given.native.clone(), &scenes.native, a)?;
    let lammps_runs = sides::lammps_runs(&plan, given, &scenes.lammps, a)?;
    let facts = LammpsFacts {
        ran: lammps_runs.is_some(),
        // The LAMMPS runs whose spread gives its bars (one run against a same-start ensemble
        // stands alone).
        seeds: match &lammps_runs {
            Some(runs) if !plan.same_start() => runs.len(),
            _ => 1,
        },
        wall_per_time: None,
        realized: lammps_runs.as_deref().and_then(realized_wall_temperature),
    };
    let lammps = lammps_runs.map(|runs| if plan.same_start() { side_with(runs, Bars::None) } else { side(runs) });
    let facts = LammpsFacts { wall_per_time: lammps.as_ref().map(|l| l.wall_per_time), ..facts };
    let j = judge::judge(&scenes, &native, lammps.as_ref(), a.z, &model)?;
    let (r, j) = judge::report(a, &plan, &scenes, &native, &facts, j, model);
    report::write(&a.out, &scenes.native, &r, &j, &native.first, lammps.as_ref().map(|l| &l.first))?;
    crate::record::readme::write_dir_readme(&a.out, crate::record::readme::DirKind::CrossCheck)?;
    Ok(r)
}
