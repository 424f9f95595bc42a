//! `granclust run`: the arguments turned into [`granclust::run::RunOptions`], the run's
//! report turned into text.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::{Result, bail};
use granclust::record::RunCheckpoint;
use granclust::run::{Checkpointing, DEFAULT_CHECKPOINT_INTERVAL, RunOptions, RunReport, run_scene};
use granclust::scene::Scene;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct RunArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    price: super::PriceArgs,
    /// Output directory.
    #[arg(long, default_value = "granclust-out")]
    out: PathBuf,
    /// Replace the outputs of an earlier run in the output directory.
    #[arg(long)]
    force: bool,
    /// Check invariants (overlaps, wall, cells, NaN, energy budget) at every time-series row.
    #[arg(long)]
    check: bool,
    /// Skip the steady-state analysis that otherwise follows a circle run with snapshots.
    #[arg(long)]
    no_analyze: bool,
    /// Continue the interrupted run in --out from its checkpoint.bin (the scene is the
    /// checkpoint's; a SCENE or --set given too must agree with it).
    #[arg(long)]
    resume: bool,
    /// Wall-clock seconds between checkpoints (0: only on SIGINT/SIGTERM).
    #[arg(long, default_value_t = DEFAULT_CHECKPOINT_INTERVAL)]
    checkpoint_interval: f64,
    /// Which engine: native, or auto (the cheapest that runs the scene's production, as
    /// `granclust plan` predicts it; LAMMPS runs as `lammps-run` would, into --out).
    #[arg(long, default_value = "native", value_parser = ["native", "auto"])]
    engine: String,
    /// With --engine auto: calibration files merged onto the embedded one (`plan --calibrate`).
    #[arg(long, value_name = "FILE")]
    calibration: Vec<PathBuf>,
    /// Testing aid: behave as if interrupted at the first time-series row at or after this
    /// simulated time.
    #[arg(long, hide = true)]
    stop_at: Option<f64>,
}

pub fn run(a: RunArgs) -> Result<u8> {
    if !(a.checkpoint_interval.is_finite() && a.checkpoint_interval >= 0.0) {
        bail!("--checkpoint-interval = {}: allowed: seconds ≥ 0 (0 = only on a signal)", a.checkpoint_interval);
    }
    if a.engine == "auto" {
        if a.resume {
            bail!(
                "--resume continues a run on its own engine: drop --engine auto (LAMMPS runs resume with `lammps-run --resume`)"
            );
        }
        let scene = load_scene(&a.scene)?;
        let calibration = granclust::plan::Calibration::embedded_with(&a.calibration)?;
        let choice = granclust::plan::choose_for_scene(&scene, super::plan::cores_here(), calibration)?;
        eprintln!("granclust run: --engine auto: {}", choice.reason);
        if choice.engine == granclust::record::EngineKind::Lammps {
            return super::lammps_cmd::run_planned(
                a.scene.clone(),
                a.out.clone(),
                choice.ranks,
                a.force,
                a.price.clone(),
            );
        }
        if let Some(tc) = choice.tc {
            eprintln!("granclust run: --engine auto: with --set collisions.tc={tc:e}");
            let mut a = a;
            a.scene.set.push(format!("collisions.tc={tc:e}"));
            a.engine = "native".into();
            // The calibration has chosen; the native run does not take it.
            a.calibration.clear();
            return run(a);
        }
    } else if !a.calibration.is_empty() {
        bail!("--calibration chooses the engine: it needs --engine auto");
    }
    let (scene, source, resume) = if a.resume {
        let c = RunCheckpoint::read(&a.out)?;
        let scene = c.scene()?;
        if a.scene.scene.is_some() || !a.scene.set.is_empty() {
            // A scene file is compared as given; bare --set overrides on top of the
            // checkpoint's own scene, so the message names the key the user changed.
            let given = if a.scene.scene.is_some() {
                load_scene(&a.scene)?
            } else {
                let mut o = c.source.overrides.clone();
                o.extend(a.scene.set.iter().cloned());
                Scene::parse(&c.source.text, &o)?
            };
            c.check_scene(&scene, &given, &a.out)?;
        }
        (scene, c.source.clone(), Some(c))
    } else {
        let src = super::read_source(&a.scene)?;
        (super::parse_source(&a.scene, &src)?, src, None)
    };
    let opts = RunOptions {
        out: a.out.clone(),
        force: a.force,
        check: a.check,
        analyze: !a.no_analyze,
        progress: true,
        report: None,
        checkpoints: Some(Checkpointing { source, interval: a.checkpoint_interval, resume, stop_at: a.stop_at }),
        predicted_wall_clock_seconds: granclust::plan::predict_native_seconds(&scene),
        pricing: a.price.pricing()?,
    };
    let r = run_scene(&scene, &opts)?;
    print_report(&r, &a.out);
    Ok(EXIT_OK)
}

/// The lines `granclust run` ends with.
pub fn print_report(r: &RunReport, out: &std::path::Path) {
    if let Some(an) = &r.analysis {
        eprintln!(
            "granclust: n_max/n_c = {:.4} ± {:.4}, sigma/R = {:.5} ± {:.5}, h/k = {:.1} ± {:.1} (analysis.md)",
            an.n_max_over_nc,
            an.n_max_over_nc_error,
            an.com.sigma_over_r,
            an.com.sigma_over_r_error,
            an.com.relaxation_time,
            an.com.relaxation_time_error
        );
        for w in &an.warnings {
            eprintln!("granclust: warning: {w}");
        }
    }
    if let Some(e) = &r.analysis_error {
        eprintln!("granclust: analysis skipped: {e}");
    }
    let s = &r.summary;
    eprintln!(
        "granclust: {} collisions, {} wall hits, {} cell crossings in {:.1} s ({:.3e} collisions/s, {:.1} time units/s); outputs in {}",
        s.collisions.unwrap_or(0),
        s.wall_hits.unwrap_or(0),
        s.cell_crossings.unwrap_or(0),
        r.wall_seconds,
        s.collisions_per_second.unwrap_or(f64::NAN),
        s.simulated_time_per_wall_second.unwrap_or(f64::NAN),
        out.display()
    );
}
