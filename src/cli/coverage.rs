//! `granclust coverage`: the arguments turned into [`CoverageOptions`] (the scene with its
//! production and warm-up), the rows into a short summary.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::Result;
use granclust::study::coverage::{CoverageOptions, coverage};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct CoverageArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    price: super::PriceArgs,
    /// Independent seeds: run.seed, run.seed + 1, …
    #[arg(long, default_value_t = 16)]
    seeds: usize,
    /// Production time of each run (else the scene's run.production).
    #[arg(long)]
    production: Option<f64>,
    /// Warm-up of each run (else the scene's run.warmup).
    #[arg(long)]
    warmup: Option<f64>,
    /// Output directory.
    #[arg(long, default_value = "granclust-coverage")]
    out: PathBuf,
    /// Runs at once (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Replace an earlier study in --out.
    #[arg(long)]
    force: bool,
}

pub fn run(a: CoverageArgs) -> Result<u8> {
    let mut scene = load_scene(&a.scene)?;
    if let Some(t) = a.production {
        scene.run.production = t;
    }
    if let Some(t) = a.warmup {
        scene.run.warmup = t;
    }
    let scene = scene.validated()?;
    let jobs = a.jobs.unwrap_or_else(granclust::pool::cores);
    let rows = coverage(&CoverageOptions {
        scene,
        seeds: a.seeds,
        out: a.out.clone(),
        jobs,
        force: a.force,
        progress: true,
        pricing: a.price.pricing()?,
    })?;
    for r in rows.iter().filter(|r| !r.quantity.starts_with("profile_")) {
        eprintln!(
            "granclust coverage: {:<28} coverage {:.2} ± {:.2}, reliable in {:.0} % of runs: {}",
            r.quantity,
            r.coverage,
            r.coverage_uncertainty,
            100.0 * r.reliable_fraction,
            r.verdict
        );
    }
    eprintln!("granclust coverage: {}/coverage.md", a.out.display());
    Ok(EXIT_OK)
}
