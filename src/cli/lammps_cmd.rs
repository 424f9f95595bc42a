//! `granclust lammps-deck` and `granclust lammps-run`: the arguments turned into
//! [`granclust::lammps::run`] calls, the outcome into text.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::Result;
use granclust::lammps::run::{LammpsRunOptions, run_lammps, write_deck};
use granclust::lammps::runner;
use granclust::run::{DEFAULT_PROFILE_BINS, analyze_and_record};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct DeckArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output directory for in.granclust and data.granclust.
    #[arg(long, default_value = "granclust-lammps")]
    out: PathBuf,
}

pub fn deck_cmd(a: DeckArgs) -> Result<u8> {
    let scene = load_scene(&a.scene)?;
    let d = write_deck(&scene, &a.out)?;
    eprintln!(
        "granclust lammps-deck: kn = {}, gamma_n = {:.6}, t_c = {:.6}, dt = {:.6e} ({} + {} steps); {}/in.granclust",
        d.contact.kn,
        d.contact.gamma_n,
        d.contact.contact_time,
        d.dt,
        d.warmup_steps,
        d.production_steps,
        a.out.display()
    );
    for w in &d.warnings {
        eprintln!("granclust lammps-deck: warning: {w}");
    }
    Ok(EXIT_OK)
}

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct RunArgs {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    price: super::PriceArgs,
    /// Output directory (deck, LAMMPS files, and the native-format outputs).
    #[arg(long, default_value = "granclust-lammps")]
    out: PathBuf,
    /// The LAMMPS binary (default: `lmp` on PATH).
    #[arg(long)]
    lmp: Option<PathBuf>,
    /// MPI ranks: above 1, LAMMPS runs through `mpirun -np N` (Open MPI; as root and with more
    /// ranks than cores it is told so: --allow-run-as-root, --oversubscribe).
    #[arg(long)]
    np: Option<u32>,
    /// Stop LAMMPS after this many wall-clock seconds (its partial output is kept).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Replace the outputs of an earlier run.
    #[arg(long)]
    force: bool,
    /// Continue the interrupted LAMMPS run in --out from its newest complete restart file
    /// (the scene is the run's; a SCENE or --set given too must agree with it).
    #[arg(long)]
    resume: bool,
    /// Simulated time units between LAMMPS restart files (default: a twentieth of the run;
    /// 0: a restart file only when the run is stopped by Ctrl-C, SIGTERM or --time-limit).
    /// Unlike `granclust run`'s wall-clock seconds: LAMMPS writes restarts at steps.
    #[arg(long)]
    checkpoint_interval: Option<f64>,
}

/// The scene of `lammps-run`: on `--resume` the interrupted run's, or the one named with the
/// SCENE or `--set` given (bare `--set` applies on top of the stored scene); the library then
/// refuses a scene that differs from the stored one, naming the key.
fn run_scene(a: &RunArgs) -> Result<granclust::scene::Scene> {
    if !a.resume || a.scene.scene.is_some() {
        return load_scene(&a.scene);
    }
    let stored = granclust::lammps::segments::SegmentLog::read(&a.out)?.scene;
    if a.scene.set.is_empty() {
        return Ok(stored);
    }
    Ok(granclust::scene::Scene::parse(&stored.to_toml(), &a.scene.set)?)
}

/// `run --engine auto` when the plan picks LAMMPS: `lammps-run` of the same scene into `out`
/// on `np` ranks, with its default restart interval.
pub fn run_planned(scene: SceneArgs, out: PathBuf, np: u32, force: bool, price: super::PriceArgs) -> Result<u8> {
    run_cmd(RunArgs {
        scene,
        price,
        out,
        lmp: None,
        np: (np > 1).then_some(np),
        time_limit: None,
        force,
        resume: false,
        checkpoint_interval: None,
    })
}

pub fn run_cmd(a: RunArgs) -> Result<u8> {
    granclust::lammps::run::check_ranks(&granclust::error::opt("np"), a.np)?;
    if a.resume && a.force {
        anyhow::bail!("--resume and --force: choose one (--force starts afresh, --resume continues)");
    }
    let scene = run_scene(&a)?;
    let lmp = runner::find(a.lmp.as_deref())?;
    let opts = LammpsRunOptions {
        checkpoint_interval: a.checkpoint_interval,
        resume: a.resume,
        out: a.out.clone(),
        lmp,
        np: a.np,
        time_limit: a.time_limit,
        force: a.force,
        progress: true,
        report: None,
        predicted_wall_clock_seconds: granclust::plan::predict_lammps_seconds(&scene, a.np),
        pricing: a.price.pricing()?,
    };
    let o = run_lammps(&scene, &opts)?;
    if let Some(l) = &o.summary.lammps {
        for w in &l.warnings {
            eprintln!("granclust lammps-run: warning: {w}");
        }
    }
    eprintln!(
        "granclust lammps-run: {} time units in {:.1} s ({:.3} s per time unit), max overlap {:.4} d, thermostat injected {:.4e}",
        o.simulated_time,
        o.wall_seconds,
        o.wall_seconds / o.simulated_time,
        o.max_overlap,
        o.injected
    );
    if let Some(l) = &o.summary.lammps
        && let (Some(loop_s), Some(ns)) = (l.loop_seconds, l.core_ns_per_atom_step)
    {
        eprintln!(
            "granclust lammps-run: {} rank(s): run loops {:.1} s, {:.0} ns per atom-step of wall time ({:.0} core-ns)",
            l.ranks,
            loop_s,
            ns / l.ranks as f64,
            ns
        );
    }
    if matches!(scene.container, granclust::scene::Container::Circle { .. }) {
        match analyze_and_record(&a.out, DEFAULT_PROFILE_BINS) {
            Ok(an) => eprintln!(
                "granclust lammps-run: n_max/n_c = {:.4} ± {:.4}, sigma/R = {:.5} ± {:.5} (analysis.md)",
                an.n_max_over_nc, an.n_max_over_nc_error, an.com.sigma_over_r, an.com.sigma_over_r_error
            ),
            Err(e) => eprintln!("granclust lammps-run: analysis skipped: {e}"),
        }
    }
    Ok(EXIT_OK)
}
