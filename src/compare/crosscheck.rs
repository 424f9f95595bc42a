//! The cross-check as a library function: the native engine, LAMMPS and the Grossman theory
//! on one scene, with verdicts under model errors derived from the trade-off study's
//! measurements (`model_error`); `crosscheck.md`,
//! `crosscheck.csv`, `crosscheck.json`, `crosscheck_profile.png`.

use super::model_error::{self, ModelErrors};
use super::{Measured, Outcome, Verdict, compare};
use crate::error::{Result, ResultExt};
use crate::io::{atomic, table};
use crate::lammps::run::{LammpsRunOptions, run_lammps};
use crate::observe::analysis::Analysis;
use crate::run::{DEFAULT_PROFILE_BINS, RunOptions, Summary, analyse_finished, analyze_dir, run_scene};
use crate::scene::{Container, Scene};
use crate::theory::constitutive::Grossman;
use crate::theory::hydrostatic;
use serde::{Deserialize, Serialize};
use std::fmt::Write;
use std::path::{Path, PathBuf};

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
    /// one shipped with granclust (docs/tradeoff.csv).
    pub model_errors: Option<PathBuf>,
    /// The long wall comparisons (`wall_runs.csv`) pooled into the wall terms; `None` uses the
    /// one shipped with granclust (docs/wall_runs.csv).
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
    /// The TC model's t_c for the native side alone (`--engine auto` sets it where the plain
    /// engine cannot run the scene); LAMMPS always runs without it, as soft disks have no TC
    /// counterpart and cannot collapse.
    pub native_tc: Option<f64>,
}

/// The cross-check's result (also `crosscheck.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CrossCheckReport {
    /// Whether LAMMPS ran.
    pub lammps: bool,
    /// One verdict per scalar quantity.
    pub verdicts: Vec<Verdict>,
    /// Radial bins where the engines disagree.
    pub profile_bins_disagreeing: usize,
    /// Radial bins compared.
    pub profile_bins: usize,
    /// The confidence multiplier.
    pub z: f64,
    /// Grossman's n_max/n_c for the scene.
    pub theory_grossman_n_max_over_nc: f64,
    /// Cost of the native run.
    pub native_wall_seconds_per_time_unit: f64,
    /// Cost of the LAMMPS run.
    pub lammps_wall_seconds_per_time_unit: Option<f64>,
    /// No quantity and no bin disagrees (inconclusive ones included).
    pub agree: bool,
    /// `agree`, `disagree`, or `inconclusive` (nothing disagrees, but some bar is unreliable).
    pub outcome: Outcome,
    /// Radial bins whose bars are unreliable on either side.
    #[serde(default)]
    pub profile_bins_inconclusive: usize,
    /// Seeds per engine.
    #[serde(default = "super::one_seed")]
    pub seeds: usize,
    /// When inconclusive: the production time that would make every bar reliable, if known.
    #[serde(default)]
    pub production_needed: Option<f64>,
    /// The model errors allowed, each derived from stored trade-off measurements.
    #[serde(default)]
    pub model_errors: Option<ModelErrors>,
    /// The finished native run compared (`--native`), when none was run (the first of several).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub native_dir: Option<PathBuf>,
    /// All the finished native runs compared, when there were several (`--native A B C D`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub native_dirs: Vec<PathBuf>,
    /// The finished LAMMPS run compared (`--lammps`), when none was run (the first of several).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_dir: Option<PathBuf>,
    /// All the finished LAMMPS runs compared, when there were several (`--lammps A B C D`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub lammps_dirs: Vec<PathBuf>,
    /// LAMMPS runs whose spread gives the LAMMPS side's bars: 1 when each run is judged by its
    /// own bars (or one run stands against a same-start ensemble), else K.
    #[serde(default = "super::one_seed")]
    pub lammps_seeds: usize,
    /// The native side's TC model t_c (Luding & McNamara 1998), when it ran with one; LAMMPS
    /// ran without.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub native_tc: Option<f64>,
    /// The same-start comparison (`--lammps DIR --seeds K`): the one LAMMPS run judged against
    /// the spread of K native runs of its own scene.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub same_start: bool,
    /// What was compared, when LAMMPS ran: N, the LAMMPS deck and both productions (what
    /// `granclust model-errors --collect` puts beside each difference).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compared: Option<Compared>,
}

/// The runs a cross-check compared: N, the LAMMPS deck and both productions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Compared {
    /// N.
    pub n: usize,
    /// The LAMMPS run's kn.
    pub lammps_kn: f64,
    /// Its time steps per contact.
    pub lammps_steps_per_contact: f64,
    /// Its wall (`lammps.wall` and the layer's parameters, as the model errors name it).
    pub lammps_wall: String,
    /// Its contacts' typical overlap δ/d.
    pub typical_overlap_over_d: f64,
    /// The native run's production, time units.
    pub native_production: f64,
    /// The LAMMPS run's production, time units.
    pub lammps_production: f64,
    /// The temperature its exact wall's random stream realised, in T0 (the mean energy out of
    /// a re-draw over (3/2) T0; `lammps.exact_wall` in its summary.json), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(rename = "lammps_realized_wall_temperature_over_T0")]
    pub lammps_realized_wall_temperature_over_t0: Option<f64>,
    /// Its standard error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(rename = "lammps_realized_wall_temperature_over_T0_error")]
    pub lammps_realized_wall_temperature_over_t0_error: Option<f64>,
}

/// One row of `crosscheck.csv`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct ProfileComparisonRow {
    /// Bin centre r/R.
    #[serde(rename = "r_mid_over_R")]
    pub r_mid_over_r: f64,
    /// Native n/n_c (box frame).
    pub n_over_nc_native: f64,
    /// Its error.
    pub n_over_nc_native_error: f64,
    /// LAMMPS n/n_c (box frame).
    pub n_over_nc_lammps: Option<f64>,
    /// Its error.
    pub n_over_nc_lammps_error: Option<f64>,
    /// Grossman theory n/n_c.
    pub n_over_nc_theory_grossman: f64,
    /// native − LAMMPS.
    pub native_minus_lammps: Option<f64>,
    /// √(σ_native² + σ_lammps²).
    pub combined_error: Option<f64>,
    /// Allowed model difference.
    pub model_error: Option<f64>,
    /// The multiple of `combined_error` allowed (z + the bins' margin, or Student's t of its
    /// tail probability when a side's bars are a spread over few seeds).
    #[serde(default)]
    pub error_multiplier: Option<f64>,
    /// "true", "false", or "no_lammps".
    pub agree: String,
}

/// The scalars compared (each with a model error from [`model_error`]).
const SCALARS: [&str; 5] =
    ["n_max_over_nc", "sigma_over_R", "relaxation_time", "mean_temperature_over_T0", "energy_input_rate"];

/// A verdict under a derived relative model error; with none derived the difference cannot be
/// judged, and the verdict is inconclusive (its model error NaN).
fn judged(quantity: &str, a: Measured, b: Measured, z: f64, model: Option<f64>) -> Verdict {
    let mut v = compare(quantity, a, b, z, model.unwrap_or(0.0), 0.0);
    if model.is_none() {
        v.model_error = f64::NAN;
        v.outcome = Outcome::Inconclusive;
    }
    v
}

/// One engine's side of the comparison: the scalars and the profile's bins (box frame), each
/// with the run's own error bar (one seed) or the spread over the seeds (sd/√K, K ≥ 4).
struct Side {
    scalars: std::collections::BTreeMap<String, Measured>,
    bins: Vec<Measured>,
    /// The first seed's analysis (for the report's prose and the figure's points).
    first: Analysis,
    wall_per_time: f64,
}

/// Mean and spread error of values over seeds, with K − 1 degrees of freedom (the verdict's
/// threshold is then Student's t, `compare::error_multiplier`); reliable only with at least 4
/// seeds.
fn over_seeds(v: &[f64]) -> Measured {
    let k = v.len();
    let m = crate::observe::stats::mean(v);
    let e = crate::observe::stats::standard_error_of_mean(v);
    Measured {
        value: m,
        error: e,
        reliable: k >= 4 && m.is_finite() && e.is_finite(),
        production_needed: None,
        degrees_of_freedom: Some(k as f64 - 1.0),
    }
}

/// Where one more run's value falls given K runs of the same scene: the mean with the
/// prediction error sd·√(1 + 1/K) (the spread of a single run about an estimated mean);
/// reliable with at least 4 seeds.
fn one_run_spread(v: &[f64]) -> Measured {
    let k = v.len() as f64;
    let m = over_seeds(v);
    Measured { error: m.error * k.sqrt() * (1.0 + 1.0 / k).sqrt(), ..m }
}

/// How one side's numbers carry their error bars.
#[derive(Clone, Copy, PartialEq)]
enum Bars {
    /// One run's own bars, or the mean over seeds with sd/√K.
    Own,
    /// The spread of one run about the mean of K seeds (the native ensemble of a same-start
    /// comparison).
    OneRunSpread,
    /// The value alone (the one run judged against an ensemble, whose spread holds its noise).
    None,
}

fn side(runs: Vec<(Analysis, Summary)>) -> Side {
    side_with(runs, Bars::Own)
}

fn side_with(runs: Vec<(Analysis, Summary)>, bars: Bars) -> Side {
    let wall_per_time = runs[0].1.wall_seconds_per_time_unit.unwrap_or(f64::NAN);
    let scalar = |an: &Analysis, q: &str| -> Measured {
        an.estimates.get(q).map_or(
            Measured {
                value: f64::NAN,
                error: f64::NAN,
                reliable: false,
                production_needed: None,
                degrees_of_freedom: None,
            },
            |r| Measured {
                value: r.value,
                error: r.error,
                reliable: r.reliable,
                production_needed: r.production_needed,
                degrees_of_freedom: None,
            },
        )
    };
    let bin = |an: &Analysis, k: usize| -> Measured {
        let d = &an.profile[k].density_box;
        Measured {
            value: d.value,
            error: d.error,
            reliable: d.reliable,
            production_needed: None,
            degrees_of_freedom: None,
        }
    };
    let nbins = runs[0].0.profile.len();
    let exact = |m: Measured| Measured { error: 0.0, reliable: m.value.is_finite(), production_needed: None, ..m };
    let (scalars, bins) = if runs.len() == 1 {
        let an = &runs[0].0;
        let keep = |m: Measured| if bars == Bars::None { exact(m) } else { m };
        (
            SCALARS.iter().map(|q| (q.to_string(), keep(scalar(an, q)))).collect(),
            (0..nbins).map(|k| keep(bin(an, k))).collect(),
        )
    } else {
        let spread = if bars == Bars::OneRunSpread { one_run_spread } else { over_seeds };
        let values = |f: &dyn Fn(&Analysis) -> f64| runs.iter().map(|(an, _)| f(an)).collect::<Vec<f64>>();
        (
            SCALARS.iter().map(|q| (q.to_string(), spread(&values(&|an| scalar(an, q).value)))).collect(),
            (0..nbins).map(|k| spread(&values(&|an| an.profile[k].density_box.value))).collect(),
        )
    };
    Side { scalars, bins, first: runs.into_iter().next().expect("one run at least").0, wall_per_time }
}

/// Runs one engine at every seed into `dir` (`dir` itself for one seed, `dir/seed-S` for more)
/// and analyses each run.
fn runs_of(
    scene: &Scene,
    dir: &Path,
    a: &CrossCheckOptions,
    run: &(dyn Fn(&Scene, &Path) -> Result<()> + Sync),
) -> Result<Vec<(Analysis, Summary)>> {
    let seeds: Vec<u64> = (0..a.seeds as u64).map(|k| scene.run.seed + k).collect();
    let results = crate::pool::pool(a.jobs.max(1), seeds, |seed| -> Result<(Analysis, Summary)> {
        let mut s = scene.clone();
        s.run.seed = seed;
        let d = if a.seeds == 1 { dir.to_path_buf() } else { dir.join(format!("seed-{seed}")) };
        run(&s, &d)?;
        let an = analyze_dir(&d, DEFAULT_PROFILE_BINS)?;
        Ok((an, Summary::read(&d)?))
    });
    results.into_iter().collect()
}

/// The temperature the LAMMPS runs' exact-wall streams realised, in T0, with its error: one
/// run's own, or over K seeds the mean with √(Σ e²)/K. `None` unless every run had the exact
/// wall and a thermal wall temperature. Recomputed from the stored energy out and hits, so
/// runs written before the key existed have it too.
fn realized_wall_temperature(runs: &[(Analysis, Summary)]) -> Option<(f64, f64)> {
    let each: Option<Vec<(f64, f64)>> = runs
        .iter()
        .map(|(_, s)| {
            let t0 = match s.scene.wall {
                Some(crate::scene::Wall::Thermal { temperature }) => temperature,
                _ => return None,
            };
            let w = s.lammps.as_ref()?.exact_wall.clone()?.with_realized_temperature(t0);
            Some((w.realized_wall_temperature_over_t0?, w.realized_wall_temperature_over_t0_error?))
        })
        .collect();
    let each = each.filter(|e| !e.is_empty())?;
    let k = each.len() as f64;
    let mean = each.iter().map(|e| e.0).sum::<f64>() / k;
    let error = each.iter().map(|e| e.1 * e.1).sum::<f64>().sqrt() / k;
    Some((mean, error))
}

/// A finished run directory as one side of the comparison (analysed afresh; nothing in it is
/// written).
fn finished(dir: &Path, flag: &str) -> Result<(Analysis, Summary)> {
    let summary = Summary::read(dir).with_context(|| format!("{flag} {}: not a finished run", dir.display()))?;
    let an = analyse_finished(dir, DEFAULT_PROFILE_BINS).with_context(|| format!("{flag} {}", dir.display()))?;
    Ok((an, summary))
}

/// Several finished runs of one engine are one ensemble only when they are one scene (system,
/// deck, run lengths) at distinct seeds: anything else is refused naming the directory and the
/// flag (`--native` or `--lammps`).
fn one_scene(runs: &[(Analysis, Summary)], dirs: &[PathBuf], flag: &str) -> Result<()> {
    let key = |s: &Summary| {
        let mut c = s.scene.clone();
        c.run.seed = 0;
        (format!("{c:?}"), s.scene.run.seed)
    };
    let Some((_, first)) = runs.first() else { return Ok(()) };
    let (want, _) = key(first);
    let mut seen: Vec<(u64, &Path)> = vec![];
    for ((_, s), d) in runs.iter().zip(dirs) {
        let (k, seed) = key(s);
        if k != want {
            crate::fail!(
                "{flag} {}: its scene differs from {}'s beyond run.seed: several runs of one engine are compared as seeds of one scene",
                d.display(),
                dirs[0].display()
            );
        }
        if let Some((_, other)) = seen.iter().find(|(x, _)| *x == seed) {
            crate::fail!(
                "{flag} {}: run.seed = {seed} repeats {}'s: seeds of one scene must differ",
                d.display(),
                other.display()
            );
        }
        seen.push((seed, d));
    }
    Ok(())
}

/// Refuses to compare runs of different systems: the same N, R, d, ε and wall.
fn same_system(native: &Scene, other: &Scene, flag: &str, dir: &Path) -> Result<()> {
    let keys = [
        ("particles.n", native.particles.n.to_string(), other.particles.n.to_string()),
        ("particles.diameter", native.particles.diameter.to_string(), other.particles.diameter.to_string()),
        ("container", format!("{:?}", native.container), format!("{:?}", other.container)),
        ("collisions.restitution", native.collisions.restitution.to_string(), other.collisions.restitution.to_string()),
        ("wall", format!("{:?}", native.wall), format!("{:?}", other.wall)),
    ];
    for (key, a, b) in keys {
        if a != b {
            crate::fail!(
                "{flag} {}: its scene has {key} = {b}, the native run's {a}: a cross-check compares runs of one system",
                dir.display()
            );
        }
    }
    Ok(())
}

/// Runs the native engine (and LAMMPS when given) on the scene, or takes finished runs
/// (`native_dirs`, `lammps_dirs`), and compares them with each other and with the theory;
/// writes the comparison files into `a.out`.
pub fn cross_check(scene: &Scene, a: &CrossCheckOptions) -> Result<CrossCheckReport> {
    for (flag, dirs) in [("--native", &a.native_dirs), ("--lammps", &a.lammps_dirs)] {
        if dirs.len() > 1000 || (2..4).contains(&dirs.len()) {
            crate::fail!(
                "{flag} given {} runs: allowed: 1 (its own error bars) or 4 to 1000 runs of one scene at distinct seeds (the spread over them)",
                dirs.len()
            );
        }
    }
    let native_all: Vec<(Analysis, Summary)> =
        a.native_dirs.iter().map(|d| finished(d, "--native")).collect::<Result<_>>()?;
    one_scene(&native_all, &a.native_dirs, "--native")?;
    let native_done = (!native_all.is_empty()).then_some(native_all);
    if a.lammps_dirs.len() > 1 && a.seeds != 1 {
        crate::fail!(
            "--seeds = {} with {} --lammps runs: the finished LAMMPS runs are the ensemble; the same-start comparison takes one (--seeds 1 here)",
            a.seeds,
            a.lammps_dirs.len()
        );
    }
    let lammps_all: Vec<(Analysis, Summary)> =
        a.lammps_dirs.iter().map(|d| finished(d, "--lammps")).collect::<Result<_>>()?;
    one_scene(&lammps_all, &a.lammps_dirs, "--lammps")?;
    let mut lammps_all = lammps_all.into_iter();
    let lammps_done = lammps_all.next();
    let lammps_rest: Vec<(Analysis, Summary)> = lammps_all.collect();
    if native_done.is_some() && a.seeds != 1 {
        crate::fail!(
            "--seeds = {} with --native: the finished native runs are the native side (--seeds 1; give 4 or more for the spread over them)",
            a.seeds
        );
    }
    // `--lammps DIR --seeds K`: the native engine runs the LAMMPS run's own scene K times.
    let same_start = lammps_done.is_some() && a.seeds != 1;
    let native_scene = native_done
        .as_ref()
        .map(|runs| runs[0].1.scene.clone())
        .or_else(|| lammps_done.as_ref().filter(|_| same_start).map(|(_, s)| s.scene.clone()));
    if let (Some(t), Some(_)) = (a.native_tc, &native_scene) {
        crate::fail!(
            "native t_c = {t:e} with --native: the finished run's scene says whether it ran with the TC model"
        );
    }
    let mut scene = native_scene.unwrap_or_else(|| scene.clone());
    if let Some(t) = a.native_tc {
        scene.collisions.tc = Some(t);
    }
    let scene = &scene;
    // LAMMPS runs the same system without the TC model (the deck refuses it: soft disks have
    // no counterpart and cannot collapse).
    let mut lammps_scene = scene.clone();
    lammps_scene.collisions.tc = None;
    if let (Some((_, l)), Some(d)) = (&lammps_done, a.lammps_dirs.first()) {
        same_system(scene, &l.scene, "--lammps", d)?;
    }
    let Container::Circle { radius } = scene.container else {
        crate::fail!(
            "scene key `container.kind` = \"periodic\": the cross-check compares radial profiles in the circle"
        );
    };
    if a.out.join("crosscheck.md").exists() && !a.force {
        crate::fail!("{} already holds a cross-check; choose another --out or pass --force", a.out.display());
    }
    if a.seeds == 0 || a.seeds == 2 || a.seeds == 3 || a.seeds > 1000 {
        crate::fail!(
            "--seeds = {}: allowed: 1 (each run's own error bars) or 4 to 1000 (the spread over seeds)",
            a.seeds
        );
    }
    // Derived before any run, so a bad --model-errors table is refused at once; a finished
    // LAMMPS run's own kn and wall give them.
    let model_scene = lammps_done.as_ref().map(|(_, s)| s.scene.clone());
    let model = model_error::for_scene(
        model_scene.as_ref().unwrap_or(&lammps_scene),
        a.model_errors.as_deref(),
        a.wall_runs.as_deref(),
    )?;
    let _lock = crate::io::lock::DirLock::acquire(&a.out, "cross-check", a.force)?;
    let native_run = |s: &Scene, d: &Path| -> Result<()> {
        let mut opts = RunOptions::quiet(d.to_path_buf(), None, None);
        opts.progress = a.progress && a.seeds == 1;
        run_scene(s, &opts).map(|_| ())
    };
    let native = match native_done {
        Some(runs) => side(runs),
        None if same_start => side_with(runs_of(scene, &a.out.join("native"), a, &native_run)?, Bars::OneRunSpread),
        None => side(runs_of(scene, &a.out.join("native"), a, &native_run)?),
    };
    let lammps_runs: Option<Vec<(Analysis, Summary)>> = match (&a.lmp, lammps_done) {
        (_, Some(run)) => Some(std::iter::once(run).chain(lammps_rest).collect()),
        (None, None) => None,
        (Some(lmp), None) => {
            let lammps_run = |s: &Scene, d: &Path| -> Result<()> {
                let mut lo = LammpsRunOptions::quiet(d.to_path_buf(), lmp.clone());
                lo.time_limit = a.time_limit;
                lo.progress = a.progress && a.seeds == 1;
                run_lammps(s, &lo).map(|_| ())
            };
            Some(runs_of(&lammps_scene, &a.out.join("lammps"), a, &lammps_run)?)
        }
    };
    let realized = lammps_runs.as_deref().and_then(realized_wall_temperature);
    // The LAMMPS runs whose spread gives its bars (one run against a same-start ensemble
    // stands alone).
    let lammps_seeds = match &lammps_runs {
        Some(runs) if !same_start => runs.len(),
        _ => 1,
    };
    let lammps: Option<Side> =
        lammps_runs.map(|runs| if same_start { side_with(runs, Bars::None) } else { side(runs) });
    let nan = &native.first;
    // Theory on the bin centres.
    let f = crate::theory::mean_density_over_close_packing(scene.particles.n, radius, scene.particles.diameter);
    let g = Grossman::from_system(radius / scene.particles.diameter, scene.collisions.restitution);
    let mids: Vec<f64> = nan.profile.iter().map(|b| 0.5 * (b.r_lo + b.r_hi)).collect();
    let theory = hydrostatic::shoot(&g, f, &mids)?;
    let (rows, bins_bad, bins_inconclusive) =
        compare_profiles(&native, lammps.as_ref(), &mids, &theory.density, a.z, model.relative("density"));
    let verdicts = match &lammps {
        Some(l) => scalar_verdicts(&native, l, a.z, &model),
        None => vec![],
    };
    table::write(&a.out.join("crosscheck.csv"), &rows)?;
    let disagree = verdicts.iter().any(|v| v.outcome == Outcome::Disagree) || bins_bad > 0;
    let inconclusive = verdicts.iter().any(|v| v.outcome == Outcome::Inconclusive) || bins_inconclusive > 0;
    let production_needed = verdicts
        .iter()
        .filter(|v| v.outcome == Outcome::Inconclusive)
        .flat_map(|v| [v.a.production_needed, v.b.production_needed])
        .flatten()
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.max(t))));
    let report = CrossCheckReport {
        lammps: lammps.is_some(),
        verdicts,
        profile_bins_disagreeing: bins_bad,
        profile_bins: nan.profile.len(),
        z: a.z,
        theory_grossman_n_max_over_nc: theory.n_max_over_nc,
        native_wall_seconds_per_time_unit: native.wall_per_time,
        lammps_wall_seconds_per_time_unit: lammps.as_ref().map(|l| l.wall_per_time),
        agree: !disagree,
        outcome: if disagree {
            Outcome::Disagree
        } else if inconclusive {
            Outcome::Inconclusive
        } else {
            Outcome::Agree
        },
        profile_bins_inconclusive: bins_inconclusive,
        seeds: if a.native_dirs.is_empty() { a.seeds } else { a.native_dirs.len() },
        production_needed,
        model_errors: Some(model),
        native_dir: a.native_dirs.first().cloned(),
        native_dirs: if a.native_dirs.len() > 1 { a.native_dirs.clone() } else { vec![] },
        lammps_dir: a.lammps_dirs.first().cloned(),
        lammps_dirs: if a.lammps_dirs.len() > 1 { a.lammps_dirs.clone() } else { vec![] },
        lammps_seeds,
        native_tc: scene.collisions.tc,
        same_start,
        compared: lammps.is_some().then(|| {
            let l = model_scene.as_ref().unwrap_or(&lammps_scene);
            Compared {
                n: scene.particles.n,
                lammps_kn: l.lammps.kn,
                lammps_steps_per_contact: l.lammps.steps_per_contact,
                lammps_wall: l.lammps.wall_name(),
                typical_overlap_over_d: crate::lammps::deck::build(l).map_or(f64::NAN, |d| d.contact.typical_overlap),
                native_production: scene.run.production,
                lammps_production: l.run.production,
                lammps_realized_wall_temperature_over_t0: realized.map(|r| r.0),
                lammps_realized_wall_temperature_over_t0_error: realized.map(|r| r.1),
            }
        }),
    };
    atomic::write(&a.out.join("crosscheck.json"), serde_json::to_string_pretty(&report)?.as_bytes())?;
    atomic::write(
        &a.out.join("crosscheck.md"),
        markdown(scene, &report, &rows, nan, &theory, lammps.is_some()).as_bytes(),
    )?;
    plot(&a.out, &mids, nan, lammps.as_ref().map(|l| &l.first), &theory.density)?;
    Ok(report)
}

/// The profiles bin by bin (box frame): one row of `crosscheck.csv` each, and how many bins
/// disagree (at z + [`BIN_Z_MARGIN`]) and how many are inconclusive.
fn compare_profiles(
    native: &Side,
    lammps: Option<&Side>,
    mids: &[f64],
    theory: &[f64],
    z: f64,
    model: Option<f64>,
) -> (Vec<ProfileComparisonRow>, usize, usize) {
    let (mut bad, mut unsure) = (0, 0);
    let mut rows = vec![];
    for (k, nat) in native.bins.iter().enumerate() {
        let mut row = ProfileComparisonRow {
            r_mid_over_r: mids[k],
            n_over_nc_native: nat.value,
            n_over_nc_native_error: nat.error,
            n_over_nc_theory_grossman: theory[k],
            agree: "no_lammps".into(),
            ..Default::default()
        };
        if let Some(l) = lammps {
            let lb = l.bins[k];
            let v = judged("bin", *nat, lb, z + BIN_Z_MARGIN, model);
            match v.outcome {
                Outcome::Disagree => bad += 1,
                Outcome::Inconclusive => unsure += 1,
                Outcome::Agree => {}
            }
            row.n_over_nc_lammps = Some(lb.value);
            row.n_over_nc_lammps_error = Some(lb.error);
            row.native_minus_lammps = Some(v.difference);
            row.combined_error = Some(v.combined_error);
            row.model_error = Some(v.model_error);
            row.error_multiplier = Some(v.error_multiplier);
            row.agree = match v.outcome {
                Outcome::Agree => "true",
                Outcome::Disagree => "false",
                Outcome::Inconclusive => "inconclusive",
            }
            .into();
        }
        rows.push(row);
    }
    (rows, bad, unsure)
}

/// The scalar verdicts: n_max, σ, h/k, mean T and the energy input rate.
fn scalar_verdicts(native: &Side, lammps: &Side, z: f64, model: &ModelErrors) -> Vec<Verdict> {
    SCALARS.iter().map(|q| judged(q, native.scalars[*q], lammps.scalars[*q], z, model.relative(q))).collect()
}

/// What the LAMMPS wall's random stream realised, and the temperature and energy input with
/// it divided out (compare::wall_runs), when the LAMMPS run had the exact wall.
fn stream_paragraph(r: &CrossCheckReport) -> Option<String> {
    let c = r.compared.as_ref()?;
    let (t, et) = (c.lammps_realized_wall_temperature_over_t0?, c.lammps_realized_wall_temperature_over_t0_error?);
    let over = if r.lammps_seeds > 1 {
        format!(
            "its {} seeds' random streams realised a mean T_w = {t:.5} ± {et:.5} T0 over their production runs",
            r.lammps_seeds
        )
    } else {
        format!("its random stream realised T_w = {t:.5} ± {et:.5} T0 over the production run")
    };
    let mut m = format!(
        "LAMMPS's exact wall: {over} (the mean energy out of a re-draw over (3/2) T0). A hard-disk steady state scales with the wall's temperature (T ∝ T_w, energy input ∝ T_w^(3/2)), so with T_w divided out:"
    );
    for v in &r.verdicts {
        let p = super::wall_runs::wall_temperature_exponent(&v.quantity);
        if p == 0.0 || v.a.value == 0.0 {
            continue;
        }
        let (y, e) = super::wall_runs::relative_difference(v.a.value, v.a.error, v.b.value, v.b.error);
        let (yc, ec) = super::wall_runs::divide_out(&v.quantity, (y, e), (t, et));
        let _ = write!(
            m,
            " {} {:+.2} % ± {:.2} % (as measured {:+.2} % ± {:.2} %);",
            v.quantity,
            100.0 * yc,
            100.0 * ec,
            100.0 * y,
            100.0 * e
        );
    }
    m.pop();
    m.push_str(". The native engine's own stream is in its error bar.");
    if r.lammps_seeds > 1 {
        m.push_str(" The spread over seeds already holds each stream's noise, so the bars with T_w divided out count it twice (they are conservative).");
    }
    m.push_str("\n\n");
    Some(m)
}

fn markdown(
    scene: &Scene,
    r: &CrossCheckReport,
    rows: &[ProfileComparisonRow],
    nan: &Analysis,
    theory: &hydrostatic::Profile,
    lammps: bool,
) -> String {
    let mut m = format!(
        "# Cross-check: native engine, LAMMPS, hydrostatic theory\n\nScene: N = {}, restitution {}, seed {}, production {} time units; {}.\n\n",
        scene.particles.n,
        scene.collisions.restitution,
        scene.run.seed,
        scene.run.production,
        if r.seeds == 1 && r.lammps_seeds > 1 {
            format!(
                "the native run judged by its own error bars, LAMMPS by the spread over its {} seeds (sd/√K)",
                r.lammps_seeds
            )
        } else if r.seeds > 1 && r.lammps_seeds == 1 && !r.same_start {
            format!(
                "the native side judged by the spread over its {} seeds (sd/√K), the LAMMPS run by its own error bars",
                r.seeds
            )
        } else if r.seeds > 1 && r.lammps_seeds > 1 && r.seeds != r.lammps_seeds {
            format!(
                "{} native and {} LAMMPS seeds, each side judged by the spread over its seeds (sd/√K)",
                r.seeds, r.lammps_seeds
            )
        } else if r.seeds == 1 {
            "one seed per engine, each judged by its own error bars".to_string()
        } else if r.same_start {
            format!("one LAMMPS run against {} native runs of its own scene (run.seed and up)", r.seeds)
        } else {
            format!("{} seeds per engine (run.seed and up), judged by the spread over them (sd/√K)", r.seeds)
        }
    );
    for (engine, dirs) in [("native", &r.native_dirs), ("LAMMPS", &r.lammps_dirs)] {
        if dirs.len() > 1 {
            let list: Vec<String> = dirs.iter().map(|d| format!("`{}`", d.display())).collect();
            let _ = writeln!(
                m,
                "The {engine} side is the {} finished runs in {} (not re-run; analysed afresh).\n",
                list.len(),
                list.join(", ")
            );
        }
    }
    for (engine, dir, several) in [("native", &r.native_dir, &r.native_dirs), ("LAMMPS", &r.lammps_dir, &r.lammps_dirs)]
    {
        if several.len() > 1 {
            continue;
        }
        if let Some(d) = dir {
            let _ = writeln!(
                m,
                "The {engine} side is the finished run in `{}` (not re-run; analysed afresh).\n",
                d.display()
            );
        }
    }
    if r.same_start {
        let _ = writeln!(
            m,
            "Same-start comparison: the native engine ran the LAMMPS run's own scene (its start, warm-up, production and intervals) at {} seeds; each native number is their mean with the spread of one run about it, sd·√(1 + 1/K), and the one LAMMPS run is judged against that spread (its own bars are not used: the spread holds a run's noise, including the slow wandering a short run cannot average).\n",
            r.seeds
        );
    }
    if let Some(t) = r.native_tc {
        let _ = writeln!(
            m,
            "The native engine ran with the TC model at t_c = {t:e} (Luding & McNamara, Granular Matter 1, 113 (1998)); LAMMPS ran without it (soft disks have no counterpart). The comparison includes the TC model's accuracy cost (docs/tradeoff.md).\n"
        );
    }
    if !lammps {
        m.push_str("**LAMMPS not found: skipped.** Only the engine and the theory are compared.\n\n");
    } else {
        let _ = writeln!(
            m,
            "**Outcome: {}.**{}\n\n\
             | quantity | native | LAMMPS | difference | allowed: multiplier × combined error | model error | verdict |\n| --- | --- | --- | --- | --- | --- | --- |",
            match r.outcome {
                Outcome::Agree => "agree",
                Outcome::Disagree => "disagree",
                Outcome::Inconclusive => "inconclusive",
            },
            match (r.outcome, r.production_needed) {
                (Outcome::Inconclusive, Some(t)) => format!(
                    " Some error bars are unreliable at this run length (see docs/coverage.md): run at least {t:.0} time units of production, or use --seeds K."
                ),
                (Outcome::Inconclusive, None) =>
                    " Some error bars are unreliable at this run length: run longer, or use --seeds K.".into(),
                _ => String::new(),
            }
        );
        for v in &r.verdicts {
            let flag = |x: &Measured| if x.reliable { "" } else { " (unreliable)" };
            let _ = writeln!(
                m,
                "| {} | {:.5} ± {:.5}{} | {:.5} ± {:.5}{} | {:+.5} | {:.5} | {:.5} | {} |",
                v.quantity,
                v.a.value,
                v.a.error,
                flag(&v.a),
                v.b.value,
                v.b.error,
                flag(&v.b),
                v.difference,
                v.error_multiplier * v.combined_error,
                v.model_error,
                match v.outcome {
                    Outcome::Agree => "agree",
                    Outcome::Disagree => "**disagree**",
                    Outcome::Inconclusive => "inconclusive",
                }
            );
        }
        let t: Vec<String> = r
            .verdicts
            .iter()
            .filter_map(|v| {
                v.welch_degrees_of_freedom.map(|nu| format!("{} ν = {nu:.1}, {:.2}", v.quantity, v.error_multiplier))
            })
            .collect();
        if !t.is_empty() {
            let _ = writeln!(
                m,
                "\nA spread over K seeds is itself estimated from K − 1 degrees of freedom, so each multiplier is Student's t at the difference's Welch–Satterthwaite degrees of freedom, with the two-sided tail probability z = {} has under the normal (the false-alarm rate z promises): {}.",
                r.z,
                t.join("; ")
            );
        }
        let bin_t: Vec<f64> = rows.iter().filter_map(|row| row.error_multiplier).filter(|t| t.is_finite()).collect();
        let (t_lo, t_hi) = bin_t.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| (a.min(t), b.max(t)));
        let bins_t = if t_hi > r.z + BIN_Z_MARGIN + 1e-9 {
            format!(", as Student's t at each bin's Welch degrees of freedom: multipliers {t_lo:.2} to {t_hi:.2}")
        } else {
            String::new()
        };
        let _ = writeln!(
            m,
            "\nProfile: {} of {} radial bins disagree, {} inconclusive (z = {}{bins_t}, model error {}; bins use z + {BIN_Z_MARGIN}: among 50 bins of runs that agree, one beyond z = 3 turns up 13 % of the time, one beyond 3.5 only 2 %).\n\nCost: native {:.3e} s, LAMMPS {:.3e} s of wall clock per simulated time unit.\n",
            r.profile_bins_disagreeing,
            r.profile_bins,
            r.profile_bins_inconclusive,
            r.z + BIN_Z_MARGIN,
            r.model_errors
                .as_ref()
                .and_then(|m| m.relative("density"))
                .map_or("not derived".into(), |e| format!("{:.2} % of the larger density", 100.0 * e)),
            r.native_wall_seconds_per_time_unit,
            r.lammps_wall_seconds_per_time_unit.unwrap_or(f64::NAN)
        );
        if let Some(para) = stream_paragraph(r) {
            m.push_str(&para);
        }
    }
    let _ = writeln!(
        m,
        "Theory (Grossman): n_max/n_c = {:.5}; native box frame {:.5} ± {:.5}, centre-of-mass frame {:.5} ± {:.5}. The theory describes the cluster without its wandering, so it is closer to the centre-of-mass frame; it is shown, not judged.\n",
        theory.n_max_over_nc,
        nan.n_max_over_nc,
        nan.n_max_over_nc_error,
        nan.n_max_over_nc_com_frame,
        nan.n_max_over_nc_com_frame_error
    );
    if let Some(me) = &r.model_errors {
        m.push_str(&model_error::markdown(me));
    }
    m
}

fn plot(dir: &Path, r: &[f64], nan: &Analysis, lan: Option<&Analysis>, theory: &[f64]) -> Result<()> {
    use crate::plot::{Axes, Legend, Series, Style, XyFigure, both};
    use plotters::style::RGBColor;
    let nv: Vec<f64> = nan.profile.iter().map(|b| b.density_box.value).collect();
    let ne: Vec<f64> = nan.profile.iter().map(|b| b.density_box.error).collect();
    let lv: Vec<f64> = lan.map(|l| l.profile.iter().map(|b| b.density_box.value).collect()).unwrap_or_default();
    let le: Vec<f64> = lan.map(|l| l.profile.iter().map(|b| b.density_box.error).collect()).unwrap_or_default();
    let mut series = vec![
        Series { label: "native engine", x: r, y: &nv, err: &ne, color: RGBColor(30, 80, 160), style: Style::Points },
        Series { label: "Grossman theory", x: r, y: theory, err: &[], color: RGBColor(20, 20, 20), style: Style::Line },
    ];
    if lan.is_some() {
        series.push(Series {
            label: "LAMMPS",
            x: r,
            y: &lv,
            err: &le,
            color: RGBColor(200, 40, 40),
            style: Style::Points,
        });
    }
    let ymax = nv.iter().chain(&lv).chain(theory).cloned().filter(|v| v.is_finite()).fold(0.1, f64::max) * 1.1;
    both(
        dir,
        "crosscheck_profile",
        (900, 600),
        &XyFigure {
            axes: Axes {
                title: "Native engine, LAMMPS and theory",
                x_label: "r / R",
                y_label: "n / n_c",
                x: (0.0, 1.0),
                y: (0.0, ymax),
            },
            series,
            hlines: vec![1.0],
            vlines: vec![],
            log_x: false,
            legend: Legend::Below,
        },
    )?;
    Ok(())
}
