//! The two sides of a cross-check: finished runs read back (one scene at distinct seeds,
//! of the native run's system), runs made for it at K seeds, and each side's numbers with
//! their bars — one run's own, the spread over seeds (sd/√K), or the spread of one run about
//! a same-start ensemble.

use super::request::{LammpsSide, NativeSide, RunPlan};
use super::{CrossCheckOptions, NativeEngine};
use crate::error::{Result, ResultExt, opt};
use crate::lammps::run::{LammpsRunOptions, run_lammps};
use crate::observe::analysis::Analysis;
use crate::record::Summary;
use crate::record::verdict::Measured;
use crate::run::{DEFAULT_PROFILE_BINS, RunOptions, analyze_and_record, analyze_read_only, run_scene};
use crate::scene::{Container, Scene};
use std::path::{Path, PathBuf};

/// A run's analysis and its summary.
pub(super) type Analysed = (Analysis, Summary);

/// The scalars compared (each with a model error from [`model_error`]).
pub(super) const SCALARS: [&str; 5] =
    ["n_max_over_nc", "sigma_over_R", "relaxation_time", "mean_temperature_over_T0", "energy_input_rate"];

/// One engine's side of the comparison: the scalars and the profile's bins (box frame), each
/// with the run's own error bar (one seed) or the spread over the seeds (sd/√K, K ≥ 4).
pub(super) struct Side {
    pub(super) scalars: std::collections::BTreeMap<String, Measured>,
    pub(super) bins: Vec<Measured>,
    /// The first seed's analysis (for the report's prose and the figure's points).
    pub(super) first: Analysis,
    pub(super) wall_per_time: f64,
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
pub(super) enum Bars {
    /// One run's own bars, or the mean over seeds with sd/√K.
    Own,
    /// The spread of one run about the mean of K seeds (the native ensemble of a same-start
    /// comparison).
    OneRunSpread,
    /// The value alone (the one run judged against an ensemble, whose spread holds its noise).
    None,
}

pub(super) fn side(runs: Vec<(Analysis, Summary)>) -> Side {
    side_with(runs, Bars::Own)
}

pub(super) fn side_with(runs: Vec<(Analysis, Summary)>, bars: Bars) -> Side {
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
) -> Result<Vec<Analysed>> {
    let seeds: Vec<u64> = (0..a.seeds as u64).map(|k| scene.run.seed + k).collect();
    let results = crate::pool::pool(a.jobs.max(1), seeds, |seed| -> Result<(Analysis, Summary)> {
        let mut s = scene.clone();
        s.run.seed = seed;
        let d = if a.seeds == 1 { dir.to_path_buf() } else { dir.join(format!("seed-{seed}")) };
        run(&s, &d)?;
        let an = analyze_and_record(&d, DEFAULT_PROFILE_BINS)?;
        Ok((an, Summary::read(&d)?))
    });
    results.into_iter().collect()
}

/// The temperature the LAMMPS runs' exact-wall streams realised, in T0, with its error: one
/// run's own, or over K seeds the mean with √(Σ e²)/K. `None` unless every run had the exact
/// wall and a thermal wall temperature. Recomputed from the stored energy out and hits, so
/// runs written before the key existed have it too.
pub(super) fn realized_wall_temperature(runs: &[(Analysis, Summary)]) -> Option<(f64, f64)> {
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
    let an = analyze_read_only(dir, DEFAULT_PROFILE_BINS).with_context(|| format!("{flag} {}", dir.display()))?;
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

/// The finished runs a cross-check was given, read back and checked: the native runs (one
/// scene), the first LAMMPS run and the rest (one scene, of the native run's system).
pub(super) struct Given {
    pub(super) native: Option<Vec<Analysed>>,
    pub(super) lammps: Option<Analysed>,
    pub(super) lammps_rest: Vec<Analysed>,
}

impl Given {
    /// Reads the finished runs of `a` (nothing in them is written).
    pub(super) fn load(a: &CrossCheckOptions) -> Result<Given> {
        let (native, lammps) = (opt("native"), opt("lammps"));
        let native_all: Vec<Analysed> = a.native_dirs.iter().map(|d| finished(d, &native)).collect::<Result<_>>()?;
        one_scene(&native_all, &a.native_dirs, &native)?;
        let lammps_all: Vec<Analysed> = a.lammps_dirs.iter().map(|d| finished(d, &lammps)).collect::<Result<_>>()?;
        one_scene(&lammps_all, &a.lammps_dirs, &lammps)?;
        let mut lammps_all = lammps_all.into_iter();
        let lammps = lammps_all.next();
        Ok(Given { native: (!native_all.is_empty()).then_some(native_all), lammps, lammps_rest: lammps_all.collect() })
    }
}

/// The scenes each side runs (or ran), and the one the model errors are derived for.
pub(super) struct Scenes {
    /// The native side's scene (with its t_c, if any).
    pub(super) native: Scene,
    /// LAMMPS's: the same system without the TC model (the deck refuses it: soft disks have
    /// no counterpart and cannot collapse).
    pub(super) lammps: Scene,
    /// The finished LAMMPS run's own scene, whose kn and wall give the model errors.
    pub(super) lammps_finished: Option<Scene>,
    /// The circle's radius R.
    pub(super) radius: f64,
}

impl Scenes {
    /// The native side's scene: the finished native run's, the finished LAMMPS run's for the
    /// same-start ensemble, else the scene given, with the planner's t_c under
    /// `NativeEngine::Auto`; refuses runs of another system and a periodic box.
    pub(super) fn of(scene: &Scene, a: &CrossCheckOptions, plan: &RunPlan, given: &Given) -> Result<Scenes> {
        let finished = match plan.native {
            NativeSide::Finished { .. } => given.native.as_ref().map(|runs| runs[0].1.scene.clone()),
            NativeSide::RunLammpsScene { .. } => given.lammps.as_ref().map(|(_, s)| s.scene.clone()),
            NativeSide::RunScene { .. } => None,
        };
        let mut native = finished.unwrap_or_else(|| scene.clone());
        if let (NativeEngine::Auto { calibration }, NativeSide::RunScene { .. }) = (&a.native_engine, plan.native) {
            let c = crate::plan::choose_native(
                &native,
                crate::pool::cores() as u32,
                crate::plan::Calibration::embedded_with(calibration)?,
            )?;
            if a.progress {
                eprintln!(
                    "granclust cross-check: {} auto: native side: {} (predicted {}; the plan's cheapest engine: {})",
                    crate::error::opt("engine"),
                    c.label,
                    crate::plan::hms(c.predicted_seconds.unwrap_or(f64::NAN)),
                    c.plan_reason
                );
            }
            if let Some(tc) = c.tc {
                native.collisions.tc = Some(tc);
            }
        }
        let mut lammps = native.clone();
        lammps.collisions.tc = None;
        if let (Some((_, l)), Some(d)) = (&given.lammps, a.lammps_dirs.first()) {
            same_system(&native, &l.scene, &opt("lammps"), d)?;
        }
        let Container::Circle { radius } = native.container else {
            crate::fail!(
                "scene key `container.kind` = \"periodic\": the cross-check compares radial profiles in the circle"
            );
        };
        let lammps_finished = given.lammps.as_ref().map(|(_, s)| s.scene.clone());
        Ok(Scenes { native, lammps, lammps_finished, radius })
    }

    /// The scene of the LAMMPS side as it ran (or will run): kn, n_c, the wall, its production.
    pub(super) fn lammps_as_run(&self) -> &Scene {
        self.lammps_finished.as_ref().unwrap_or(&self.lammps)
    }
}

/// The native side: the finished runs, or the runs made now into `a.out/native`.
pub(super) fn native_side(
    plan: &RunPlan,
    given: Option<Vec<Analysed>>,
    scene: &Scene,
    a: &CrossCheckOptions,
) -> Result<Side> {
    let native_run = |s: &Scene, d: &Path| -> Result<()> {
        let mut opts = RunOptions::quiet(d.to_path_buf(), None, None)
            .with_predicted_seconds(crate::plan::predict_native_seconds(s));
        opts.progress = a.progress && a.seeds == 1;
        run_scene(s, &opts).map(|_| ())
    };
    Ok(match (plan.native, given) {
        (NativeSide::Finished { .. }, Some(runs)) => side(runs),
        (NativeSide::RunLammpsScene { .. }, _) => {
            side_with(runs_of(scene, &a.out.join("native"), a, &native_run)?, Bars::OneRunSpread)
        }
        _ => side(runs_of(scene, &a.out.join("native"), a, &native_run)?),
    })
}

/// The LAMMPS runs: the finished ones, those made now into `a.out/lammps`, or none (no `lmp`).
pub(super) fn lammps_runs(
    plan: &RunPlan,
    given: Given,
    scene: &Scene,
    a: &CrossCheckOptions,
) -> Result<Option<Vec<Analysed>>> {
    match (plan.lammps, &a.lmp, given.lammps) {
        (LammpsSide::Finished { .. }, _, Some(run)) => {
            Ok(Some(std::iter::once(run).chain(given.lammps_rest).collect()))
        }
        (LammpsSide::Run { .. }, Some(lmp), None) => {
            let lammps_run = |s: &Scene, d: &Path| -> Result<()> {
                let mut lo = LammpsRunOptions::quiet(d.to_path_buf(), lmp.clone())
                    .with_predicted_seconds(crate::plan::predict_lammps_seconds(s, None));
                lo.time_limit = a.time_limit;
                lo.progress = a.progress && a.seeds == 1;
                run_lammps(s, &lo).map(|_| ())
            };
            Ok(Some(runs_of(scene, &a.out.join("lammps"), a, &lammps_run)?))
        }
        _ => Ok(None),
    }
}
