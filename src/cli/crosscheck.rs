//! `granclust cross-check`: the native engine, LAMMPS and the hydrostatic theory on the same
//! scene; crosscheck.md, crosscheck.csv, crosscheck.json, crosscheck_profile.png; exit 1 when
//! the two engines disagree beyond statistics and the declared model error.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::{Result, bail};
use granclust::compare::{Measured, Verdict, compare, model};
use granclust::io::atomic;
use granclust::observe::analysis::Analysis;
use granclust::observe::stats::block_estimate;
use granclust::scene::{Container, Scene};
use granclust::theory::constitutive::Grossman;
use granclust::theory::hydrostatic;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Exit code when the engines disagree.
pub const EXIT_DISAGREE: u8 = 1;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct CrossArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output directory (native/, lammps/ and the comparison files).
    #[arg(long, default_value = "granclust-crosscheck")]
    out: PathBuf,
    /// The LAMMPS binary (default: `lmp` on PATH).
    #[arg(long)]
    lmp: Option<PathBuf>,
    /// Stop LAMMPS after this many wall-clock seconds.
    #[arg(long)]
    time_limit: Option<f64>,
    /// Confidence multiplier for scalar verdicts (bins use z + 0.5 for the many comparisons).
    #[arg(long, default_value_t = 3.0)]
    z: f64,
    /// Replace an earlier cross-check.
    #[arg(long)]
    force: bool,
}

/// Mean T/T0, energy input rate (with block errors) and wall seconds per time unit from a run.
struct RunFacts {
    temperature: Measured,
    energy_rate: Measured,
    wall_per_time: f64,
}

fn facts(dir: &Path, an: &Analysis, n: usize, t0: f64) -> Result<RunFacts> {
    let s = super::analyze::read_series(&dir.join("timeseries.csv"))?;
    let from = s.times.partition_point(|&t| t < an.steady_state.analysed_from);
    let t = &s.times[from..];
    let ke: Vec<f64> = s.kinetic_energy[from..].iter().map(|k| k / n as f64 / t0).collect();
    let inj = &s.energy_injected[from..];
    if t.len() < 20 {
        bail!("{}: too few time-series rows after the transient to compare", dir.display());
    }
    let rates: Vec<f64> = inj.windows(2).zip(t.windows(2)).map(|(e, s)| (e[1] - e[0]) / (s[1] - s[0])).collect();
    let tb = block_estimate(&ke);
    let rb = block_estimate(&rates);
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json"))?)?;
    let wall = s["wall_clock_seconds"].as_f64().unwrap_or(f64::NAN);
    let sim = s["simulated_time"].as_f64().unwrap_or(f64::NAN);
    Ok(RunFacts {
        temperature: Measured { value: tb.value, error: tb.error },
        energy_rate: Measured { value: rb.value, error: rb.error },
        wall_per_time: wall / sim,
    })
}

pub fn run(a: CrossArgs) -> Result<u8> {
    let scene = load_scene(&a.scene)?;
    let Container::Circle { radius } = scene.container else {
        bail!("scene key `container.kind` = \"periodic\": the cross-check compares radial profiles in the circle");
    };
    let t0 = match scene.wall {
        Some(granclust::scene::Wall::Thermal { temperature }) => temperature,
        _ => scene.particles.temperature,
    };
    if a.out.join("crosscheck.md").exists() && !a.force {
        bail!("{} already holds a cross-check; choose another --out or pass --force", a.out.display());
    }
    // LAMMPS: an explicit --lmp that is missing or does not run is an error before any work;
    // only a missing `lmp` on PATH (no --lmp) skips the LAMMPS side.
    let lmp = match granclust::lammps::runner::find(a.lmp.as_deref()) {
        Ok(p) => Some(p),
        Err(e) if a.lmp.is_some() => return Err(e.into()),
        Err(e) => {
            eprintln!("granclust cross-check: {e}: skipped; comparing the engine with the theory only");
            None
        }
    };
    std::fs::create_dir_all(&a.out)
        .map_err(|e| anyhow::anyhow!("cannot create output directory {}: {e}", a.out.display()))?;
    // Native.
    let ndir = a.out.join("native");
    super::run::run_scene(
        &scene,
        &super::run::RunOptions {
            out: ndir.clone(),
            force: true,
            check: false,
            no_analyze: true,
            report: None,
            checkpoints: None,
        },
    )?;
    let nan = super::analyze::analyze_dir(&ndir, 50)?;
    let nfacts = facts(&ndir, &nan, scene.particles.n, t0)?;
    // LAMMPS, if there is one.
    let ldir = a.out.join("lammps");
    let lammps: Option<(Analysis, RunFacts)> = match lmp {
        None => None,
        Some(lmp) => {
            let args = super::lammps_cmd::RunArgs {
                scene: a.scene.clone(),
                out: ldir.clone(),
                lmp: Some(lmp),
                np: None,
                time_limit: a.time_limit,
                force: true,
            };
            super::lammps_cmd::run_lammps(&scene, &args, None)?;
            let lan = super::analyze::analyze_dir(&ldir, 50)?;
            let lf = facts(&ldir, &lan, scene.particles.n, t0)?;
            Some((lan, lf))
        }
    };
    // Theory on the bin centres.
    let f = granclust::theory::mean_density_over_close_packing(scene.particles.n, radius, scene.particles.diameter);
    let g = Grossman::from_system(radius / scene.particles.diameter, scene.collisions.restitution);
    let mids: Vec<f64> = nan.profile.iter().map(|b| 0.5 * (b.r_lo + b.r_hi)).collect();
    let theory = hydrostatic::shoot(&g, f, &mids)?;

    let m = |v: f64, e: f64| Measured { value: v, error: e };
    let mut verdicts: Vec<Verdict> = vec![];
    let mut bins_bad = 0;
    let mut csv = String::from(
        "r_mid_over_R,n_over_nc_native,n_over_nc_native_error,n_over_nc_lammps,n_over_nc_lammps_error,n_over_nc_theory_grossman,native_minus_lammps,combined_error,model_error,agree\n",
    );
    for (k, b) in nan.profile.iter().enumerate() {
        let nat = m(b.density_box.value, b.density_box.error);
        let (lv, le, d, ce, me, ok) = match &lammps {
            Some((lan, _)) => {
                let l = &lan.profile[k].density_box;
                let v = compare("bin", nat, m(l.value, l.error), a.z + 0.5, model::DENSITY.0, model::DENSITY.1);
                if !v.agree {
                    bins_bad += 1;
                }
                (l.value, l.error, v.difference, v.combined_error, v.model_error, v.agree.to_string())
            }
            None => (f64::NAN, f64::NAN, f64::NAN, f64::NAN, f64::NAN, "no_lammps".into()),
        };
        let _ =
            writeln!(csv, "{},{},{},{lv},{le},{},{d},{ce},{me},{ok}", mids[k], nat.value, nat.error, theory.density[k]);
    }
    if let Some((lan, lf)) = &lammps {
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
        for (q, x, y, (rel, abs)) in pairs {
            verdicts.push(compare(q, x, y, a.z, rel, abs));
        }
    }
    atomic::write(&a.out.join("crosscheck.csv"), csv.as_bytes())?;
    let disagree = verdicts.iter().any(|v| !v.agree) || bins_bad > 0;
    let json = serde_json::json!({
        "lammps": lammps.is_some(),
        "verdicts": verdicts,
        "profile_bins_disagreeing": bins_bad,
        "profile_bins": nan.profile.len(),
        "z": a.z,
        "theory_grossman_n_max_over_nc": theory.n_max_over_nc,
        "native_wall_seconds_per_time_unit": nfacts.wall_per_time,
        "lammps_wall_seconds_per_time_unit": lammps.as_ref().map(|(_, f)| f.wall_per_time),
        "agree": !disagree,
    });
    atomic::write(&a.out.join("crosscheck.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    atomic::write(
        &a.out.join("crosscheck.md"),
        markdown(&scene, &verdicts, bins_bad, &nan, &theory, &nfacts, lammps.as_ref(), a.z).as_bytes(),
    )?;
    plot(&a.out, &mids, &nan, lammps.as_ref().map(|(l, _)| l), &theory.density)?;
    if lammps.is_none() {
        println!("LAMMPS not found: skipped (engine and theory compared only; see crosscheck.md)");
        return Ok(EXIT_OK);
    }
    for v in &verdicts {
        println!(
            "{:<26} native {:.5} ± {:.5}  lammps {:.5} ± {:.5}  {}",
            v.quantity,
            v.a.value,
            v.a.error,
            v.b.value,
            v.b.error,
            if v.agree { "agree" } else { "DISAGREE" }
        );
    }
    println!("profile: {bins_bad} of {} bins disagree", nan.profile.len());
    Ok(if disagree { EXIT_DISAGREE } else { EXIT_OK })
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
                "\nProfile: {bins_bad} of {} radial bins disagree (z = {}, model error 3 % + 0.002).\n\nCost: native {:.3e} s, LAMMPS {:.3e} s of wall clock per simulated time unit.\n",
                nan.profile.len(),
                z + 0.5,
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
    use granclust::plot::{Axes, Legend, Series, Style, XyFigure, both};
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
