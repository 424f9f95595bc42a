//! `granclust analyze DIR`: the arguments turned into a call of
//! [`granclust::run::analyze_dir`], its result into text.

use super::EXIT_OK;
use anyhow::{Result, bail};
use granclust::run::{DEFAULT_PROFILE_BINS, analyze_dir};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct AnalyzeArgs {
    /// Directory of a finished `granclust run`.
    dir: PathBuf,
    /// Number of radial bins of the density profile.
    #[arg(long, default_value_t = DEFAULT_PROFILE_BINS)]
    bins: usize,
}

pub fn run(a: AnalyzeArgs) -> Result<u8> {
    if !(2..=10_000).contains(&a.bins) {
        bail!("--bins = {}: must be between 2 and 10000", a.bins);
    }
    let an = analyze_dir(&a.dir, a.bins)?;
    eprintln!(
        "granclust analyze: n_max/n_c = {:.4} ± {:.4}, sigma/R = {:.5} ± {:.5}, h/k = {:.1} ± {:.1}; outputs in {}",
        an.n_max_over_nc,
        an.n_max_over_nc_error,
        an.com.sigma_over_r,
        an.com.sigma_over_r_error,
        an.com.relaxation_time,
        an.com.relaxation_time_error,
        a.dir.display()
    );
    for w in &an.warnings {
        eprintln!("granclust analyze: warning: {w}");
    }
    Ok(EXIT_OK)
}
