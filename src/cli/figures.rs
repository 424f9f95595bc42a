//! `granclust figures DIR...` (and `--fig3-from`): the arguments turned into [`FiguresOptions`], the figures drawn by
//! the library.

use super::EXIT_OK;
use anyhow::{Result, bail};
use granclust::study::figures::{Fig3FromOptions, FiguresOptions, fig3_from, figures};
use granclust::sweep::EngineKind;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct FiguresArgs {
    /// Sweep directories (`granclust sweep --out DIR`): one, or several of the same box, disks,
    /// restitution and wall, e.g. a long small-N sweep and a short large-N one (each N is drawn
    /// from one sweep: native before LAMMPS, then the most runs, then the longest production).
    #[arg(required_unless_present = "fig3_from", conflicts_with = "fig3_from", value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Fig. 3 only, from tables and single runs instead of sweeps: `fig3_nmax_sigma.csv` files
    /// and analysed run directories, merged one row per N (each N given once; the box is the
    /// runs', or the default scene's with tables only; needs --out).
    #[arg(long, num_args = 1.., value_name = "CSV|RUN")]
    fig3_from: Vec<PathBuf>,
    /// Where the figures go (default DIR/figures; required with several directories).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Which runs: native, lammps, or auto (at each N the native engine's runs where there are
    /// any, LAMMPS's elsewhere; each point marked with its engine).
    #[arg(long, default_value = "auto")]
    engine: String,
    /// The N of Fig. 2 (profiles) and Fig. 4 (centre-of-mass PDFs), comma-separated (default:
    /// four spread over the sweep, ends included).
    #[arg(long, value_name = "LIST")]
    profile_n: Option<String>,
    /// Points on each marginal curve k(f) of Fig. 2b.
    #[arg(long, default_value_t = 24)]
    stability_points: usize,
    /// Λ values of the k_max(ln Λ) inset, log-spaced over 1e4..1e8.
    #[arg(long, default_value_t = 5)]
    kmax_points: usize,
    /// Skip Fig. 2b (the marginal-stability curves take about a minute).
    #[arg(long)]
    no_stability: bool,
}

pub fn run(a: FiguresArgs) -> Result<u8> {
    if !a.fig3_from.is_empty() {
        let Some(out) = a.out else { bail!("--fig3-from needs --out (where the figure goes)") };
        let out = fig3_from(&Fig3FromOptions { inputs: a.fig3_from, out })?;
        eprintln!("granclust figures: {} (index figures.md)", out.display());
        return Ok(EXIT_OK);
    }
    let engine = match a.engine.as_str() {
        "native" => Some(EngineKind::Native),
        "lammps" => Some(EngineKind::Lammps),
        "auto" => None,
        other => bail!("--engine = {other:?}: allowed: native, lammps or auto"),
    };
    let profile_ns = a.profile_n.as_deref().map(granclust::sweep::parse_n_list).transpose()?;
    let out = figures(&FiguresOptions {
        dirs: a.dirs,
        out: a.out,
        engine,
        profile_ns,
        stability_points: a.stability_points,
        kmax_points: a.kmax_points,
        no_stability: a.no_stability,
        progress: true,
    })?;
    eprintln!("granclust figures: {} (index figures.md)", out.display());
    Ok(EXIT_OK)
}
