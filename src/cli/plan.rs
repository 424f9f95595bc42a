//! `granclust plan`: the arguments turned into [`PlanOptions`] (or, with `--calibrate`,
//! [`CalibrateOptions`]), the plan printed as Markdown and written to `plan.json`.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::Result;
use granclust::plan::calibrate::{CalibrateOptions, calibrate_into};
use granclust::plan::{Calibration, PlanOptions, Target, markdown, plan};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct PlanArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    price: super::PriceArgs,
    /// N values: comma-separated, or ranges START:END:STEP.
    #[arg(long, required_unless_present = "accuracy")]
    n: Option<String>,
    /// What the runs are for: sigma:REL (σ/R to relative error REL), nmax:REL (n_max/n_c in
    /// the centre-of-mass frame) or production:T (default: the scene's run.production).
    #[arg(long)]
    target: Option<String>,
    /// Cores available (LAMMPS may take up to this many ranks; default: this machine's).
    #[arg(long)]
    cores: Option<u32>,
    /// Calibration files (from `plan --calibrate`) merged onto the embedded one, in order.
    #[arg(long, value_name = "FILE")]
    calibration: Vec<PathBuf>,
    /// Write plan.json and plan.md here (with --calibrate: calibration.toml and the runs).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Measure the calibration of this scene at each N instead of planning.
    #[arg(long)]
    calibrate: bool,
    /// With --calibrate: the timed production per N, after the scene's warm-up.
    #[arg(long, default_value_t = 200.0, value_name = "T")]
    calibrate_time: f64,
    /// With --calibrate: time LAMMPS too (serial, and with 2 ranks when mpirun is there).
    #[arg(long)]
    lammps: bool,
    /// The LAMMPS binary (default: `lmp` on PATH).
    #[arg(long)]
    lmp: Option<PathBuf>,
    /// Instead of planning: the completed runs under these directories, each run's predicted
    /// against its measured wall-clock time (accuracy.md and accuracy.json into --out).
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with_all = ["calibrate", "n"])]
    accuracy: Vec<PathBuf>,
}

/// This machine's cores (LAMMPS may take up to this many ranks).
pub fn cores_here() -> u32 {
    granclust::pool::cores() as u32
}

pub fn run(a: PlanArgs) -> Result<u8> {
    if !a.accuracy.is_empty() {
        let rows = granclust::plan::accuracy::accuracy(&a.accuracy)?;
        let md = granclust::plan::accuracy::markdown(&rows);
        print!("{md}");
        if let Some(out) = &a.out {
            granclust::plan::accuracy::write(out, &rows)?;
        }
        return Ok(EXIT_OK);
    }
    let scene = load_scene(&a.scene)?;
    let ns = granclust::sweep::parse_n_list(a.n.as_deref().unwrap_or_default())?;
    if a.calibrate {
        let Some(out) = &a.out else {
            anyhow::bail!("--calibrate needs --out DIR (calibration.toml and the runs go there)")
        };
        let lmp = if a.lammps { Some(granclust::lammps::runner::find(a.lmp.as_deref())?) } else { None };
        let mut ranks = vec![1];
        if a.lammps && granclust::lammps::runner::on_path("mpirun").is_some() {
            ranks.push(2);
        }
        let opts = CalibrateOptions {
            ns,
            production: a.calibrate_time,
            runs: out.join("runs"),
            lmp,
            ranks,
            progress: true,
            pricing: a.price.pricing()?,
        };
        let file = calibrate_into(&scene, out, &opts)?;
        eprintln!("granclust plan: calibration in {} (use it with --calibration {})", file.display(), file.display());
        return Ok(EXIT_OK);
    }
    let target = match &a.target {
        Some(t) => Target::parse(t)?,
        None => Target::Production(scene.run.production),
    };
    let cores = a.cores.unwrap_or_else(cores_here);
    if cores == 0 {
        anyhow::bail!("--cores = 0: allowed: 1 or more");
    }
    let opts = PlanOptions { ns, target, cores, calibration: Calibration::embedded_with(&a.calibration)? };
    let report = plan(&scene, &opts)?;
    let md = markdown(&report);
    print!("{md}");
    if let Some(out) = &a.out {
        granclust::plan::write(out, &report)?;
        eprintln!("granclust plan: plan.json and plan.md in {}", out.display());
    }
    Ok(EXIT_OK)
}
