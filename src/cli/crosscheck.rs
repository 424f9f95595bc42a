//! `granclust cross-check`: the arguments turned into [`CrossCheckOptions`], the report into
//! text and an exit code (1 when the engines disagree).

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::Result;
use granclust::crosscheck::{BIN_Z_MARGIN, CrossCheckOptions, NativeEngine, cross_check};
use granclust::record::verdict::Outcome;
use std::path::PathBuf;

/// Exit code when the engines disagree.
pub const EXIT_DISAGREE: u8 = 1;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct CrossArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    price: super::PriceArgs,
    /// Output directory (native/, lammps/ and the comparison files).
    #[arg(long, default_value = "granclust-crosscheck")]
    out: PathBuf,
    /// The LAMMPS binary (default: `lmp` on PATH).
    #[arg(long)]
    lmp: Option<PathBuf>,
    /// Stop LAMMPS after this many wall-clock seconds.
    #[arg(long)]
    time_limit: Option<f64>,
    /// Confidence multiplier for scalar verdicts (the profile's bins use z + 0.5, as many are
    /// compared at once).
    #[arg(long, default_value_t = 3.0)]
    z: f64,
    /// Replace an earlier cross-check.
    #[arg(long)]
    force: bool,
    /// Seeds per engine: 1 judges each run by its own error bars; K ≥ 4 judges by the spread
    /// over K seeds (run.seed, run.seed + 1, …). With --lammps DIR: K native runs of the LAMMPS
    /// run's own scene (the same start and window), the one LAMMPS run judged against their
    /// spread.
    #[arg(long, default_value_t = 1)]
    seeds: usize,
    /// Runs at once with --seeds (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Derive the model errors from this trade-off table (a tradeoff.csv written by
    /// `granclust tradeoff --only lammps,wall`) instead of the one shipped (data/tradeoff.csv).
    #[arg(long, value_name = "FILE")]
    model_errors: Option<PathBuf>,
    /// Pool these long wall comparisons (a wall_runs.csv written by `granclust model-errors
    /// --collect`) into the wall terms instead of the ones shipped (data/wall_runs.csv).
    #[arg(long, value_name = "FILE")]
    wall_runs: Option<PathBuf>,
    /// Compare this finished native run instead of running one (its scene is the scene, so
    /// SCENE and --set are refused with it); 4 or more runs of one scene at distinct seeds are
    /// judged by the spread over them.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    native: Vec<PathBuf>,
    /// Compare this finished LAMMPS run instead of running LAMMPS (`lmp` is then not needed);
    /// 4 or more runs of one scene at distinct seeds are judged by the spread over them.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    lammps: Vec<PathBuf>,
    /// The native side: native (the scene as given), or auto (the native variant `granclust
    /// plan` picks for the scene's production: the plain engine, or the calibrated TC model
    /// where the plain one collapses or runs out of f64 precision). LAMMPS always runs too.
    #[arg(long, default_value = "native", value_parser = ["native", "auto"])]
    engine: String,
    /// With --engine auto: calibration files merged onto the embedded one (`plan --calibrate`).
    #[arg(long, value_name = "FILE")]
    calibration: Vec<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct ModelErrorArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// The trade-off table to derive them from (default: the one shipped, data/tradeoff.csv).
    #[arg(long, value_name = "FILE")]
    table: Option<PathBuf>,
    /// The long wall comparisons pooled into the wall terms (default: the ones shipped,
    /// data/wall_runs.csv).
    #[arg(long, value_name = "FILE", conflicts_with = "collect")]
    wall_runs: Option<PathBuf>,
    /// Cross-check directories of long runs (`cross-check --native A --lammps B`): their
    /// differences, where both error bars are reliable, are written as a wall_runs.csv to
    /// --out, and the model errors printed are derived with it.
    #[arg(long, value_name = "DIR", num_args = 1.., requires = "out")]
    collect: Vec<PathBuf>,
    /// With --collect: the wall_runs.csv to write.
    #[arg(long, value_name = "FILE", requires = "collect")]
    out: Option<PathBuf>,
    /// A stiffness campaign (`scripts/campaign/stiffness.sh`: DIR/native/ and DIR/lammps-*/,
    /// each with its summary.json): its runs become the table's `stiffness` study, written
    /// with the rest of --table (or the shipped table) to --table-out, and the model errors
    /// printed are derived with it.
    #[arg(long, value_name = "DIR", requires = "table_out")]
    stiffness_study: Option<PathBuf>,
    /// With --stiffness-study: the trade-off table to write.
    #[arg(long, value_name = "FILE", requires = "stiffness_study")]
    table_out: Option<PathBuf>,
    /// Print JSON (as in crosscheck.json's `model_errors`) instead of the markdown table.
    #[arg(long)]
    json: bool,
}

/// `granclust model-errors`: what the cross-check would allow for this scene, without running.
pub fn model_errors(a: ModelErrorArgs) -> Result<u8> {
    use granclust::compare::model_error;
    use granclust::compare::wall_runs;
    let scene = load_scene(&a.scene)?;
    let written = match &a.out {
        Some(out) => {
            let rows = wall_runs::collect(&a.collect)?;
            granclust::record::wall_runs::write(out, &rows)?;
            eprintln!(
                "granclust model-errors: {} rows from {} cross-checks written to {}",
                rows.len(),
                a.collect.len(),
                out.display()
            );
            Some(out.clone())
        }
        None => None,
    };
    let table = match (&a.stiffness_study, &a.table_out) {
        (Some(dir), Some(out)) => {
            use granclust::record::tradeoff;
            let rows = granclust::compare::stiffness::rows_from_campaign(dir)?;
            let base = match &a.table {
                Some(t) => tradeoff::read(t)?,
                None => tradeoff::embedded()?,
            };
            let n = rows.len();
            granclust::io::table::write(out, &granclust::compare::stiffness::replace_study(&base, rows))?;
            eprintln!(
                "granclust model-errors: the stiffness study ({n} rows from {}) written into {}",
                dir.display(),
                out.display()
            );
            Some(out.clone())
        }
        _ => a.table.clone(),
    };
    let m = model_error::for_scene(&scene, table.as_deref(), written.as_deref().or(a.wall_runs.as_deref()))?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&m)?);
    } else {
        print!("{}", model_error::markdown(&m));
    }
    Ok(EXIT_OK)
}

pub fn run(a: CrossArgs) -> Result<u8> {
    let scene = load_scene(&a.scene)?;
    let native_engine = match a.engine.as_str() {
        "auto" => NativeEngine::Auto { calibration: a.calibration.clone() },
        _ if !a.calibration.is_empty() => anyhow::bail!("--calibration chooses the engine: it needs --engine auto"),
        _ => NativeEngine::AsGiven,
    };
    // LAMMPS: an explicit --lmp that is missing or does not run is an error before any work;
    // only a missing `lmp` on PATH (no --lmp) skips the LAMMPS side.
    let lmp = if a.lammps.is_empty() {
        match granclust::lammps::runner::find_or_skip(a.lmp.as_deref())? {
            Ok(p) => Some(p),
            Err(why) => {
                eprintln!("granclust cross-check: {why}: skipped; comparing the engine with the theory only");
                None
            }
        }
    } else {
        None
    };
    let jobs = a.jobs.unwrap_or_else(granclust::pool::cores);
    let opts = CrossCheckOptions {
        out: a.out,
        lmp,
        time_limit: a.time_limit,
        z: a.z,
        force: a.force,
        progress: true,
        seeds: a.seeds,
        jobs,
        model_errors: a.model_errors,
        wall_runs: a.wall_runs,
        native_dirs: a.native,
        lammps_dirs: a.lammps,
        native_engine,
        scene_given: a.scene.scene.is_some() || !a.scene.set.is_empty(),
        pricing: a.price.pricing()?,
    };
    let r = cross_check(&scene, &opts)?;
    if !r.lammps {
        println!("LAMMPS not found: skipped (engine and theory compared only; see crosscheck.md)");
        return Ok(EXIT_OK);
    }
    for v in &r.verdicts {
        println!(
            "{:<26} native {:.5} ± {:.5}  lammps {:.5} ± {:.5}  {}",
            v.quantity,
            v.a.value,
            v.a.error,
            v.b.value,
            v.b.error,
            match v.outcome {
                Outcome::Agree => "agree",
                Outcome::Disagree => "DISAGREE",
                Outcome::Inconclusive => "inconclusive (an error bar is unreliable at this run length)",
            }
        );
    }
    // Over seeds the thresholds are Student's t (crosscheck.md lists them).
    let t = if r.verdicts.iter().any(|v| v.welch_degrees_of_freedom.is_some()) {
        ", as Student's t on the seeds' Welch degrees of freedom; see crosscheck.md"
    } else {
        ""
    };
    println!(
        "profile: {} of {} bins disagree, {} inconclusive (z + {BIN_Z_MARGIN} per bin{t})",
        r.profile_bins_disagreeing, r.profile_bins, r.profile_bins_inconclusive
    );
    if r.outcome == Outcome::Inconclusive {
        match r.production_needed {
            Some(t) => {
                println!("inconclusive: run at least {t:.0} time units of production (run.production), or --seeds K")
            }
            None => println!("inconclusive: run longer, or --seeds K"),
        }
    }
    Ok(if r.agree { EXIT_OK } else { EXIT_DISAGREE })
}
