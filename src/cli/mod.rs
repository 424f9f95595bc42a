//! Command-line interface: clap subcommands turned into validated plans, then run.

mod analyze;
mod bench;
mod coverage;
mod crosscheck;
mod export;
mod figures;
mod lammps_cmd;
mod movie;
mod plan;
mod run;
mod scene_cmd;
mod stability;
mod sweep;
mod theory;
mod tradeoff;

use anyhow::Result;
use clap::{Parser, Subcommand};
use granclust::scene::SceneSource;
use std::path::PathBuf;

/// Exit code when a run or check succeeded.
pub const EXIT_OK: u8 = 0;
/// Exit code on error.
pub const EXIT_ERROR: u8 = 2;
/// Exit code when SIGINT/SIGTERM stopped a run after its checkpoint was written (128 + SIGINT).
pub const EXIT_INTERRUPTED: u8 = 130;

#[derive(Parser, Debug)]
#[command(
    name = "granclust",
    version,
    about = "Dense granular clusters: event-driven hard disks, theory, LAMMPS cross-checks"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

/// The limit on a long job's predicted wall-clock time, shared by the commands that can run
/// for long (the prediction is `granclust plan`'s, said on stderr before the job starts).
#[derive(clap::Args, Debug, Clone)]
pub struct PriceArgs {
    /// Refuse to start a job predicted to take longer than this many hours (the refusal names
    /// the cheaper ways).
    #[arg(long, value_name = "HOURS", default_value_t = granclust::cost::DEFAULT_MAX_HOURS)]
    pub max_hours: f64,
    /// Start whatever the predicted time.
    #[arg(long)]
    pub yes: bool,
}

impl PriceArgs {
    /// The job's pricing: said before it starts, refused above `--max-hours` unless `--yes`.
    pub fn pricing(&self) -> Result<granclust::cost::Pricing> {
        if !(self.max_hours.is_finite() && self.max_hours > 0.0) {
            anyhow::bail!(
                "--max-hours = {}: allowed: a positive number of hours (or --yes for no limit)",
                self.max_hours
            );
        }
        Ok(granclust::cost::Pricing::top_level((!self.yes).then_some(self.max_hours)))
    }
}

/// Scene selection shared by subcommands.
#[derive(clap::Args, Debug, Clone)]
pub struct SceneArgs {
    /// Scene file (TOML); the embedded default scene when omitted.
    pub scene: Option<PathBuf>,
    /// Override a scene key, e.g. --set particles.n=2761 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

#[derive(Subcommand, Debug)]
enum Cmd {
    /// Run the event-driven engine on a scene and write its outputs.
    Run(run::RunArgs),
    /// Steady-state analysis of a finished run (profiles, sigma, Gaussianity, h/k).
    Analyze(analyze::AnalyzeArgs),
    /// Print or check scenes.
    Scene {
        #[command(subcommand)]
        cmd: scene_cmd::SceneCmd,
    },
    /// Hydrostatic theory profiles (Grossman and Enskog-type relations).
    Theory(theory::TheoryArgs),
    /// Marginal stability of the symmetric state: k(f) at fixed Λ, k_max(Λ).
    Stability(stability::StabilityArgs),
    /// Write a LAMMPS deck (input script and data file) for a scene.
    LammpsDeck(lammps_cmd::DeckArgs),
    /// Run the scene's LAMMPS deck and convert its output for `analyze`.
    LammpsRun(lammps_cmd::RunArgs),
    /// Native engine, LAMMPS and theory on the same scene, with verdicts (exit 1 on disagreement).
    CrossCheck(crosscheck::CrossArgs),
    /// The model errors the cross-check would allow for a scene, and the measurements behind them.
    ModelErrors(crosscheck::ModelErrorArgs),
    /// Runs over N and seeds, in parallel here or as a Slurm job array; sweep.csv.
    Sweep(Box<sweep::SweepArgs>),
    /// The study's figures (and h/k versus N) regenerated from a sweep directory.
    Figures(figures::FiguresArgs),
    /// Speed against accuracy: LAMMPS kn and dt, thermal-wall stand-ins, TC, run length, EDMD against DEM.
    Tradeoff(tradeoff::TradeoffArgs),
    /// Coverage of the error bars: K seeds of one scene, every estimate's spread against its reported error.
    Coverage(coverage::CoverageArgs),
    /// Measure engine speed (collisions per second, simulated time per wall second).
    Bench(bench::BenchArgs),
    /// A run's snapshots as a trajectory file: extended XYZ (OVITO, ASE) or a LAMMPS text dump.
    Export(export::ExportArgs),
    /// Predict each engine's cost to reach a target at each N, and pick the cheapest (--calibrate: measure).
    Plan(Box<plan::PlanArgs>),
    /// A run's snapshots as a movie: MP4 through ffmpeg, GIF without it, or PNG frames (--frames-dir).
    Movie(movie::MovieArgs),
    /// One frame of a run's snapshots as PNG or SVG, drawn as the movie draws it.
    Snapshot(movie::SnapshotArgs),
    /// The command-line reference as Markdown (docs/reference/cli.md is its output).
    #[command(hide = true)]
    Reference,
}

/// A clap usage error as one line in the `granclust: error: ...` form: clap's first line and
/// its tip, without the usage block (`--help` still prints the full usage).
fn usage_error_line(e: &clap::Error) -> String {
    let text = e.to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines.next().unwrap_or("invalid arguments").trim_start_matches("error: ").to_string();
    let tip = lines.find_map(|l| l.strip_prefix("tip: ")).map(|t| format!("; {t}")).unwrap_or_default();
    format!("{first}{tip} (see `granclust --help`)")
}

/// Parses arguments and runs; returns the process exit code.
pub fn main() -> u8 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if matches!(e.kind(), clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion) => {
            let _ = e.print();
            return EXIT_OK;
        }
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            return EXIT_ERROR;
        }
        Err(e) => {
            eprintln!("granclust: error: {}", usage_error_line(&e));
            return EXIT_ERROR;
        }
    };
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) if e.downcast_ref::<granclust::error::Error>().is_some_and(|e| e.is_interrupted()) => {
            eprintln!("granclust: {e}");
            EXIT_INTERRUPTED
        }
        Err(e) => {
            let chain: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("granclust: error: {}", chain.join(": "));
            EXIT_ERROR
        }
    }
}

fn dispatch(cli: Cli) -> Result<u8> {
    match cli.cmd {
        Cmd::Run(a) => run::run(a),
        Cmd::ModelErrors(a) => crosscheck::model_errors(a),
        Cmd::Analyze(a) => analyze::run(a),
        Cmd::Scene { cmd } => scene_cmd::run(cmd),
        Cmd::Bench(a) => bench::run(a),
        Cmd::Theory(a) => theory::run(a),
        Cmd::Stability(a) => stability::run(a),
        Cmd::LammpsDeck(a) => lammps_cmd::deck_cmd(a),
        Cmd::LammpsRun(a) => lammps_cmd::run_cmd(a),
        Cmd::CrossCheck(a) => crosscheck::run(a),
        Cmd::Sweep(a) => sweep::run(*a),
        Cmd::Figures(a) => figures::run(a),
        Cmd::Tradeoff(a) => tradeoff::run(a),
        Cmd::Coverage(a) => coverage::run(a),
        Cmd::Plan(a) => plan::run(*a),
        Cmd::Export(a) => export::run(a),
        Cmd::Movie(a) => movie::movie(a),
        Cmd::Snapshot(a) => movie::snapshot(a),
        Cmd::Reference => {
            print!("{}", reference());
            Ok(EXIT_OK)
        }
    }
}

/// The command-line reference: every subcommand, argument and default, from the clap
/// definitions (clap-markdown), under a heading that says how it is made.
fn reference() -> String {
    let body = clap_markdown::help_markdown_custom::<Cli>(
        &clap_markdown::MarkdownOptions::new().show_footer(false).show_table_of_contents(true),
    );
    format!(
        "<!-- Generated by `granclust reference > docs/reference/cli.md`; the tests fail when it differs. -->\n\n{body}"
    )
}

/// Reads the scene text the arguments name (the embedded default when none) with its overrides.
pub fn read_source(a: &SceneArgs) -> Result<SceneSource> {
    let text = match &a.scene {
        Some(p) => std::fs::read_to_string(p).map_err(|e| anyhow::anyhow!("{}: {e}", p.display()))?,
        None => granclust::scene::DEFAULT_SCENE.to_string(),
    };
    Ok(SceneSource { text, overrides: a.set.clone() })
}

/// Parses a scene read by [`read_source`]; errors name the file when there is one.
/// Keys an override made inapplicable are dropped with a note on stderr.
pub fn parse_source(a: &SceneArgs, src: &SceneSource) -> Result<granclust::scene::Scene> {
    let (scene, notes) =
        granclust::scene::Scene::parse_noted(&src.text, &src.overrides).map_err(|e| match &a.scene {
            Some(p) => anyhow::anyhow!("{}: {e}", p.display()),
            None => anyhow::anyhow!("{e}"),
        })?;
    for n in notes {
        eprintln!("granclust: note: {n}");
    }
    Ok(scene)
}

/// Loads the scene named by the arguments (or the default) with overrides applied.
pub fn load_scene(a: &SceneArgs) -> Result<granclust::scene::Scene> {
    parse_source(a, &read_source(a)?)
}
