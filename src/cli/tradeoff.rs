//! `granclust tradeoff`: the arguments turned into [`TradeoffOptions`] (the scene's text with
//! its overrides, the studies, LAMMPS found), the study run by the library.

use super::{EXIT_OK, SceneArgs};
use anyhow::{Result, anyhow, bail};
use granclust::scene::Scene;
use granclust::study::tradeoff::{Study, TradeoffOptions, tradeoff};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct TradeoffArgs {
    /// Scene of the LAMMPS studies (default: the small cross-check scene, N = 150, R = 20, ε = 0.95).
    #[command(flatten)]
    scene: SceneArgs,
    /// Output directory.
    #[arg(long, default_value = "granclust-tradeoff")]
    out: PathBuf,
    /// A small grid and short runs (about a minute): what the tests run.
    #[arg(long)]
    quick: bool,
    /// Only these studies (comma-separated): lammps, wall, tc, production, methods, dem-cost.
    #[arg(long)]
    only: Option<String>,
    /// N values of the EDMD-against-DEM cost study (default 500,1000,2000,2761,4000 at the seed scene).
    #[arg(long)]
    methods_n: Option<String>,
    /// N values of the LAMMPS cost study (default 6000,8000,10000,15000,20000,30000 at the seed scene).
    #[arg(long)]
    dem_n: Option<String>,
    /// Finished native runs (directories holding them, searched three levels down) whose
    /// final states start the dem-cost study at their N; other N start from the lattice.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    dem_states: Vec<PathBuf>,
    /// The LAMMPS binary (default: `lmp` on PATH).
    #[arg(long)]
    lmp: Option<PathBuf>,
    /// Runs at once (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Replace an earlier trade-off study in --out.
    #[arg(long)]
    force: bool,
}

pub fn run(a: TradeoffArgs) -> Result<u8> {
    let only = match &a.only {
        Some(s) => Study::parse_list(s)?,
        None => Study::ALL.to_vec(),
    };
    let jobs = a.jobs.unwrap_or_else(granclust::pool::cores);
    let methods_n = match &a.methods_n {
        Some(s) => Some(
            granclust::sweep::parse_n_list(s)
                .map_err(|e| anyhow!("{}", e.to_string().replacen("--n", "--methods-n", 1)))?,
        ),
        None => None,
    };
    let dem_n = match &a.dem_n {
        Some(s) => Some(
            granclust::sweep::parse_n_list(s)
                .map_err(|e| anyhow!("{}", e.to_string().replacen("--n", "--dem-n", 1)))?,
        ),
        None => None,
    };
    let text = match &a.scene.scene {
        Some(p) => std::fs::read_to_string(p).map_err(|e| anyhow!("{}: {e}", p.display()))?,
        None => granclust::scene::TRADEOFF_SCENE.to_string(),
    };
    let scene = Scene::parse(&text, &a.scene.set)?;
    let needs_lammps = only.iter().any(|s| matches!(s, Study::Lammps | Study::Wall | Study::Methods | Study::DemCost));
    let lmp = if needs_lammps {
        match granclust::lammps::runner::find(a.lmp.as_deref()) {
            Ok(p) => Some(p),
            Err(e) => {
                bail!("{e}: the lammps, wall, methods and dem-cost studies need LAMMPS (or pass --only tc,production)")
            }
        }
    } else {
        None
    };
    let opts = TradeoffOptions {
        scene,
        out: a.out,
        quick: a.quick,
        only,
        methods_n,
        dem_n,
        dem_states: a.dem_states,
        lmp,
        jobs,
        force: a.force,
        progress: true,
    };
    tradeoff(&opts)?;
    Ok(EXIT_OK)
}
