//! `granclust lammps-deck` and `granclust lammps-run`: write a LAMMPS deck for a scene; run it
//! and convert its output into the native formats so that `analyze` treats it the same way.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::{Context, Result, bail};
use granclust::io::atomic;
use granclust::lammps::deck;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct DeckArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Output directory for in.granclust and data.granclust.
    #[arg(long, default_value = "granclust-lammps")]
    out: PathBuf,
}

/// Writes the deck into `dir`; returns it.
pub fn write_deck(scene: &granclust::scene::Scene, dir: &Path) -> Result<deck::Deck> {
    let d = deck::build(scene)?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    atomic::write(&dir.join("in.granclust"), d.input.as_bytes())?;
    atomic::write(&dir.join("data.granclust"), d.data.as_bytes())?;
    Ok(d)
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
    pub(crate) scene: SceneArgs,
    /// Output directory (deck, LAMMPS files, and the native-format outputs).
    #[arg(long, default_value = "granclust-lammps")]
    pub(crate) out: PathBuf,
    /// The LAMMPS binary (default: `lmp` on PATH).
    #[arg(long)]
    pub(crate) lmp: Option<PathBuf>,
    /// Run through `mpirun -np N`.
    #[arg(long)]
    pub(crate) np: Option<u32>,
    /// Stop LAMMPS after this many wall-clock seconds (its partial output is kept).
    #[arg(long)]
    pub(crate) time_limit: Option<f64>,
    /// Replace the outputs of an earlier run.
    #[arg(long)]
    pub(crate) force: bool,
}

impl RunArgs {
    /// A LAMMPS run inside a larger job: the given scene (passed to `run_lammps`), into `out`,
    /// replacing what is there, no MPI, no time limit.
    pub fn quiet(out: PathBuf, lmp: Option<PathBuf>) -> RunArgs {
        RunArgs { scene: SceneArgs { scene: None, set: vec![] }, out, lmp, np: None, time_limit: None, force: true }
    }
}

/// What a LAMMPS run produced, in native terms.
pub struct LammpsOutcome {
    /// Wall-clock seconds of LAMMPS itself.
    pub wall_seconds: f64,
    /// The largest overlap seen in the series, in d.
    pub max_overlap: f64,
    /// Energy injected by the thermostat over the run.
    pub injected: f64,
    /// Simulated time reached.
    pub simulated_time: f64,
    /// Seconds inside LAMMPS's run loops (no start-up), from log.lammps.
    pub loop_seconds: Option<f64>,
}

/// Writes the deck, runs LAMMPS, converts its output into snapshots.bin, timeseries.csv and
/// summary.json in `dir`. On failure the partial output is still converted, then the error
/// is returned. With `report` the run draws no progress bar and passes its simulated time
/// to the callback instead.
pub fn run_lammps(
    scene: &granclust::scene::Scene,
    a: &RunArgs,
    report: Option<&(dyn Fn(f64) + Sync)>,
) -> Result<LammpsOutcome> {
    use granclust::io::snapshot;
    use granclust::lammps::{parse, runner};
    let dir = &a.out;
    if dir.join("summary.json").exists() && !a.force {
        bail!(
            "{} already holds a run (summary.json); choose another --out or pass --force to replace it",
            dir.display()
        );
    }
    let lmp = runner::find(a.lmp.as_deref())?;
    runner::catch_interrupts();
    let d = write_deck(scene, dir)?;
    if report.is_none() {
        for w in &d.warnings {
            eprintln!("granclust lammps-run: warning: {w}");
        }
    }
    let total = d.warmup_steps + d.production_steps;
    let target = if report.is_some() {
        indicatif::ProgressDrawTarget::hidden()
    } else {
        indicatif::ProgressDrawTarget::stderr()
    };
    let pb = indicatif::ProgressBar::with_draw_target(Some(total.max(1)), target);
    pb.set_style(
        indicatif::ProgressStyle::with_template("LAMMPS {bar:30} {pos}/{len} steps (eta {eta})")
            .expect("static template"),
    );
    let result = runner::run(&lmp, dir, a.np, a.time_limit, |step| {
        pb.set_position(step.min(total));
        if let Some(r) = report {
            r(step.min(total) as f64 * d.dt);
        }
    });
    pb.finish_and_clear();

    // Convert whatever exists.
    let series_path = dir.join("series.granclust.txt");
    let rows = if series_path.exists() { parse::read_series(&series_path)? } else { vec![] };
    let dump_path = dir.join("dump.granclust.txt");
    let (frames, truncated) = if dump_path.exists() { parse::read_dump(&dump_path)? } else { (vec![], false) };
    let (periodic, size) = match scene.container {
        granclust::scene::Container::Circle { radius } => (false, radius),
        granclust::scene::Container::Periodic { side } => (true, side),
    };
    let header = snapshot::Header {
        precision: 4,
        n: scene.particles.n as u64,
        diameter: scene.particles.diameter,
        periodic,
        size,
    };
    let mut w = snapshot::SnapshotWriter::create(&dir.join("snapshots.bin"), header)?;
    for f in &frames {
        w.push(f.step as f64 * d.dt, &f.x, &f.v)?;
    }
    let nframes = w.frames();
    w.commit()?;
    let mut csv = String::from(granclust::observe::series::HEADER);
    let ke0 = rows.first().map_or(0.0, |r| r.kinetic_energy);
    let mut max_overlap: f64 = 0.0;
    for r in &rows {
        // No collision counts in a soft-disk run; the dissipated energy follows from the budget.
        let dissipated = r.injected - (r.kinetic_energy - ke0);
        csv.push_str(&format!(
            "{},{},{},{},0,0,0,{},{}\n",
            r.time, r.com[0], r.com[1], r.kinetic_energy, r.injected, dissipated
        ));
        if r.min_distance < 1e19 {
            max_overlap = max_overlap.max(scene.particles.diameter - r.min_distance);
        }
    }
    atomic::write(&dir.join("timeseries.csv"), csv.as_bytes())?;
    let simulated_time = rows.last().map_or(0.0, |r| r.time);
    let injected = rows.last().map_or(0.0, |r| r.injected);
    let loop_seconds = runner::loop_seconds(dir);
    let wall = match &result {
        Ok(s) => *s,
        Err(_) => f64::NAN,
    };
    let summary = serde_json::json!({
        "status": if result.is_ok() { "completed" } else { "failed" },
        "error": result.as_ref().err().map(|e| e.to_string()),
        "engine": "lammps",
        "crate_version": env!("CARGO_PKG_VERSION"),
        "scene": scene,
        "seed": scene.run.seed,
        "n": scene.particles.n,
        "lammps": {
            "binary": lmp.display().to_string(),
            "kn": d.contact.kn,
            "gamma_n": d.contact.gamma_n,
            "contact_time": d.contact.contact_time,
            "dt": d.dt,
            "steps": total,
            "typical_overlap_over_d": d.contact.typical_overlap,
            "thermostat_layer": d.thermostat,
            "loop_seconds": loop_seconds,
            "warnings": d.warnings,
        },
        "simulated_time": simulated_time,
        "snapshots_written": nframes,
        "snapshots_truncated": truncated,
        "energy_injected": injected,
        "max_overlap_over_d": max_overlap,
        "wall_clock_seconds": wall,
        "simulated_time_per_wall_second": simulated_time / wall,
        "wall_seconds_per_time_unit": wall / simulated_time,
    });
    atomic::write(&dir.join("summary.json"), serde_json::to_string_pretty(&summary)?.as_bytes())?;
    let wall_seconds = result?;
    Ok(LammpsOutcome { wall_seconds, max_overlap, injected, simulated_time, loop_seconds })
}

pub fn run_cmd(a: RunArgs) -> Result<u8> {
    let scene = load_scene(&a.scene)?;
    let o = run_lammps(&scene, &a, None)?;
    eprintln!(
        "granclust lammps-run: {} time units in {:.1} s ({:.3} s per time unit), max overlap {:.4} d, thermostat injected {:.4e}",
        o.simulated_time,
        o.wall_seconds,
        o.wall_seconds / o.simulated_time,
        o.max_overlap,
        o.injected
    );
    if matches!(scene.container, granclust::scene::Container::Circle { .. }) {
        match super::analyze::analyze_dir(&a.out, 50) {
            Ok(an) => eprintln!(
                "granclust lammps-run: n_max/n_c = {:.4} ± {:.4}, sigma/R = {:.5} ± {:.5} (analysis.md)",
                an.n_max_over_nc, an.n_max_over_nc_error, an.com.sigma_over_r, an.com.sigma_over_r_error
            ),
            Err(e) => eprintln!("granclust lammps-run: analysis skipped: {e:#}"),
        }
    }
    Ok(EXIT_OK)
}
