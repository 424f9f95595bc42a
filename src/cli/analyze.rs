//! `granclust analyze DIR`: the arguments turned into a call of
//! [`granclust::run::analyze_and_record`], its result into text.

use super::EXIT_OK;
use anyhow::{Result, bail};
use granclust::observe::analysis;
use granclust::record::RunDir;
use granclust::run::{DEFAULT_PROFILE_BINS, analyze_and_record};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct AnalyzeArgs {
    /// Directory of a finished `granclust run` (or one in progress, with --live).
    dir: PathBuf,
    /// Number of radial bins of the density profile.
    #[arg(long, default_value_t = DEFAULT_PROFILE_BINS)]
    bins: usize,
    /// A run still in progress (or killed): analyse the rows and frames written so far,
    /// print the result, write nothing.
    #[arg(long)]
    live: bool,
}

pub fn run(a: AnalyzeArgs) -> Result<u8> {
    if !(2..=10_000).contains(&a.bins) {
        bail!("--bins = {}: must be between 2 and 10000", a.bins);
    }
    if a.live {
        let data = RunDir::load_live(&a.dir)?;
        let reached = data.series.times.last().copied().unwrap_or(0.0);
        let end = data.warmup + data.summary.production_time;
        eprintln!(
            "granclust analyze: live look at {}: t = {reached} of {end}, {} frames, {} series rows",
            a.dir.display(),
            data.frames.len(),
            data.series.times.len()
        );
        let an = analysis::analyse(&data.input(a.bins, f64::INFINITY))?;
        print_result(&an, "written so far; nothing saved");
        return Ok(EXIT_OK);
    }
    let an = analyze_and_record(&a.dir, a.bins)?;
    print_result(&an, &format!("outputs in {}", a.dir.display()));
    Ok(EXIT_OK)
}

fn print_result(an: &analysis::Analysis, where_: &str) {
    eprintln!(
        "granclust analyze: n_max/n_c = {:.4} ± {:.4}, sigma/R = {:.5} ± {:.5}, h/k = {:.1} ± {:.1}; {}",
        an.n_max_over_nc,
        an.n_max_over_nc_error,
        an.com.sigma_over_r,
        an.com.sigma_over_r_error,
        an.com.relaxation_time,
        an.com.relaxation_time_error,
        where_
    );
    for w in &an.warnings {
        eprintln!("granclust analyze: warning: {w}");
    }
}
