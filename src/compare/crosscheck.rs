//! The cross-check as a library function: the native engine, LAMMPS and the Grossman theory
//! on one scene, with verdicts under the declared model errors; `crosscheck.md`,
//! `crosscheck.csv`, `crosscheck.json`, `crosscheck_profile.png`.

use super::{Measured, Verdict, compare, model};
use crate::error::{Result, ResultExt};
use crate::io::{atomic, table};
use crate::lammps::run::{LammpsRunOptions, run_lammps};
use crate::observe::analysis::Analysis;
use crate::observe::stats::block_estimate;
use crate::run::{DEFAULT_PROFILE_BINS, RunOptions, Summary, analyze_dir, run_scene};
use crate::scene::{Container, Scene, Wall};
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
    /// No quantity and no bin disagrees.
    pub agree: bool,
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
    /// "true", "false", or "no_lammps".
    pub agree: String,
}

/// Mean T/T0, energy input rate (with block errors) and wall seconds per time unit of a run.
struct RunFacts {
    temperature: Measured,
    energy_rate: Measured,
    wall_per_time: f64,
}

fn facts(dir: &Path, an: &Analysis, n: usize, t0: f64) -> Result<RunFacts> {
    let s = crate::run::series::read(&dir.join(crate::run::series::FILE))?;
    let from = s.times.partition_point(|&t| t < an.steady_state.analysed_from);
    let t = &s.times[from..];
    let ke: Vec<f64> = s.kinetic_energy[from..].iter().map(|k| k / n as f64 / t0).collect();
    let inj = &s.energy_injected[from..];
    if t.len() < 20 {
        crate::fail!("{}: too few time-series rows after the transient to compare", dir.display());
    }
    let rates: Vec<f64> = inj.windows(2).zip(t.windows(2)).map(|(e, s)| (e[1] - e[0]) / (s[1] - s[0])).collect();
    let tb = block_estimate(&ke);
    let rb = block_estimate(&rates);
    let summary = Summary::read(dir)?;
    Ok(RunFacts {
        temperature: Measured { value: tb.value, error: tb.error },
        energy_rate: Measured { value: rb.value, error: rb.error },
        wall_per_time: summary.wall_seconds_per_time_unit.unwrap_or(f64::NAN),
    })
}

/// Runs the native engine (and LAMMPS when given) on the scene and compares them with each
/// other and with the theory; writes the comparison files into `a.out`.
pub fn cross_check(scene: &Scene, a: &CrossCheckOptions) -> Result<CrossCheckReport> {
    let Container::Circle { radius } = scene.container else {
        crate::fail!(
            "scene key `container.kind` = \"periodic\": the cross-check compares radial profiles in the circle"
        );
    };
    let t0 = match scene.wall {
        Some(Wall::Thermal { temperature }) => temperature,
        _ => scene.particles.temperature,
    };
    if a.out.join("crosscheck.md").exists() && !a.force {
        crate::fail!("{} already holds a cross-check; choose another --out or pass --force", a.out.display());
    }
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create output directory {}", a.out.display()))?;
    let ndir = a.out.join("native");
    let mut opts = RunOptions::quiet(ndir.clone(), None, None);
    opts.progress = a.progress;
    run_scene(scene, &opts)?;
    let nan = analyze_dir(&ndir, DEFAULT_PROFILE_BINS)?;
    let nfacts = facts(&ndir, &nan, scene.particles.n, t0)?;
    let ldir = a.out.join("lammps");
    let lammps: Option<(Analysis, RunFacts)> = match &a.lmp {
        None => None,
        Some(lmp) => {
            let mut lo = LammpsRunOptions::quiet(ldir.clone(), lmp.clone());
            lo.time_limit = a.time_limit;
            lo.progress = a.progress;
            run_lammps(scene, &lo)?;
            let lan = analyze_dir(&ldir, DEFAULT_PROFILE_BINS)?;
            let lf = facts(&ldir, &lan, scene.particles.n, t0)?;
            Some((lan, lf))
        }
    };
    // Theory on the bin centres.
    let f = crate::theory::mean_density_over_close_packing(scene.particles.n, radius, scene.particles.diameter);
    let g = Grossman::from_system(radius / scene.particles.diameter, scene.collisions.restitution);
    let mids: Vec<f64> = nan.profile.iter().map(|b| 0.5 * (b.r_lo + b.r_hi)).collect();
    let theory = hydrostatic::shoot(&g, f, &mids)?;
    let (rows, bins_bad) = compare_profiles(&nan, lammps.as_ref().map(|l| &l.0), &mids, &theory.density, a.z);
    let verdicts = match &lammps {
        Some((lan, lf)) => scalar_verdicts(&nan, &nfacts, lan, lf, a.z),
        None => vec![],
    };
    table::write(&a.out.join("crosscheck.csv"), &rows)?;
    let disagree = verdicts.iter().any(|v| !v.agree) || bins_bad > 0;
    let report = CrossCheckReport {
        lammps: lammps.is_some(),
        verdicts,
        profile_bins_disagreeing: bins_bad,
        profile_bins: nan.profile.len(),
        z: a.z,
        theory_grossman_n_max_over_nc: theory.n_max_over_nc,
        native_wall_seconds_per_time_unit: nfacts.wall_per_time,
        lammps_wall_seconds_per_time_unit: lammps.as_ref().map(|(_, f)| f.wall_per_time),
        agree: !disagree,
    };
    atomic::write(&a.out.join("crosscheck.json"), serde_json::to_string_pretty(&report)?.as_bytes())?;
    atomic::write(
        &a.out.join("crosscheck.md"),
        markdown(scene, &report.verdicts, bins_bad, &nan, &theory, &nfacts, lammps.as_ref(), a.z).as_bytes(),
    )?;
    plot(&a.out, &mids, &nan, lammps.as_ref().map(|(l, _)| l), &theory.density)?;
    Ok(report)
}

/// The profiles bin by bin (box frame): one row of `crosscheck.csv` each, and how many bins
/// disagree (at z + [`BIN_Z_MARGIN`]).
fn compare_profiles(
    nan: &Analysis,
    lan: Option<&Analysis>,
    mids: &[f64],
    theory: &[f64],
    z: f64,
) -> (Vec<ProfileComparisonRow>, usize) {
    let m = |v: f64, e: f64| Measured { value: v, error: e };
    let mut bins_bad = 0;
    let mut rows = vec![];
    for (k, b) in nan.profile.iter().enumerate() {
        let nat = m(b.density_box.value, b.density_box.error);
        let mut row = ProfileComparisonRow {
            r_mid_over_r: mids[k],
            n_over_nc_native: nat.value,
            n_over_nc_native_error: nat.error,
            n_over_nc_theory_grossman: theory[k],
            agree: "no_lammps".into(),
            ..Default::default()
        };
        if let Some(lan) = lan {
            let l = &lan.profile[k].density_box;
            let v = compare("bin", nat, m(l.value, l.error), z + BIN_Z_MARGIN, model::DENSITY.0, model::DENSITY.1);
            if !v.agree {
                bins_bad += 1;
            }
            row.n_over_nc_lammps = Some(l.value);
            row.n_over_nc_lammps_error = Some(l.error);
            row.native_minus_lammps = Some(v.difference);
            row.combined_error = Some(v.combined_error);
            row.model_error = Some(v.model_error);
            row.agree = v.agree.to_string();
        }
        rows.push(row);
    }
    (rows, bins_bad)
}

/// The scalar verdicts: n_max, σ, h/k, mean T and the energy input rate.
fn scalar_verdicts(nan: &Analysis, nfacts: &RunFacts, lan: &Analysis, lf: &RunFacts, z: f64) -> Vec<Verdict> {
    let m = |v: f64, e: f64| Measured { value: v, error: e };
    let pairs = [
        (
            "n_max_over_nc",
            m(nan.n_max_over_nc, nan.n_max_over_nc_error),
            m(lan.n_max_over_nc, lan.n_max_over_nc_error),
            model::N_MAX,
        ),
        (
            "sigma_over_R",
            m(nan.com.sigma_over_r, nan.com.sigma_over_r_error),
            m(lan.com.sigma_over_r, lan.com.sigma_over_r_error),
            model::SIGMA,
        ),
        (
            "relaxation_time",
            m(nan.com.relaxation_time, nan.com.relaxation_time_error),
            m(lan.com.relaxation_time, lan.com.relaxation_time_error),
            model::RELAXATION,
        ),
        ("mean_temperature_over_T0", nfacts.temperature, lf.temperature, model::TEMPERATURE),
        ("energy_input_rate", nfacts.energy_rate, lf.energy_rate, model::ENERGY_RATE),
    ];
    pairs.into_iter().map(|(q, x, y, (rel, abs))| compare(q, x, y, z, rel, abs)).collect()
}

#[allow(clippy::too_many_arguments)]
fn markdown(
    scene: &Scene,
    verdicts: &[Verdict],
    bins_bad: usize,
    nan: &Analysis,
    theory: &hydrostatic::Profile,
    nf: &RunFacts,
    lammps: Option<&(Analysis, RunFacts)>,
    z: f64,
) -> String {
    let mut m = format!(
        "# Cross-check: native engine, LAMMPS, hydrostatic theory\n\nScene: N = {}, restitution {}, seed {}, production {} time units.\n\n",
        scene.particles.n, scene.collisions.restitution, scene.run.seed, scene.run.production
    );
    match lammps {
        None => m.push_str("**LAMMPS not found: skipped.** Only the engine and the theory are compared.\n\n"),
        Some((_, lf)) => {
            m.push_str("| quantity | native | LAMMPS | difference | z·combined error + model error | verdict |\n| --- | --- | --- | --- | --- | --- |\n");
            for v in verdicts {
                let _ = writeln!(
                    m,
                    "| {} | {:.5} ± {:.5} | {:.5} ± {:.5} | {:+.5} | {:.5} | {} |",
                    v.quantity,
                    v.a.value,
                    v.a.error,
                    v.b.value,
                    v.b.error,
                    v.difference,
                    v.z * v.combined_error + v.model_error,
                    if v.agree { "agree" } else { "**disagree**" }
                );
            }
            let _ = writeln!(
                m,
                "\nProfile: {bins_bad} of {} radial bins disagree (z = {}, model error 3 % + 0.002; bins use z + {BIN_Z_MARGIN}: among 50 bins of runs that agree, one beyond z = 3 turns up 13 % of the time, one beyond 3.5 only 2 %).\n\nCost: native {:.3e} s, LAMMPS {:.3e} s of wall clock per simulated time unit.\n",
                nan.profile.len(),
                z + BIN_Z_MARGIN,
                nf.wall_per_time,
                lf.wall_per_time
            );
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
    m.push_str("Declared model errors of the soft-disk stand-in (relative): density per bin 3 % + 0.002, n_max 3 %, σ 10 %, h/k 25 %, mean T 10 %, energy input rate 20 % (the Langevin layer is not a hard thermal wall: hotter boundary layer, ~10 % more injected energy).\n");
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
