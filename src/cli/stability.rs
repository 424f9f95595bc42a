//! `granclust stability`: the arguments checked and turned into calls of
//! [`granclust::study::stability`], the results into text.

use super::EXIT_OK;
use anyhow::{Result, bail};
use granclust::study::stability::{kmax_curve, marginal_curve};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct StabilityArgs {
    /// Λ of the marginal curve k(f).
    #[arg(long)]
    lambda: Option<f64>,
    /// f interval of the curve, "a,b" (default: the window where solutions exist, found by a scan).
    #[arg(long, value_name = "A,B")]
    f_range: Option<String>,
    /// Points on the curve.
    #[arg(long, default_value_t = 80)]
    points: usize,
    /// k_max versus Λ over a log grid "Lmin,Lmax".
    #[arg(long, value_name = "LMIN,LMAX")]
    kmax: Option<String>,
    /// Λ values on the k_max grid.
    #[arg(long, default_value_t = 12)]
    kmax_points: usize,
    /// Output directory.
    #[arg(long, default_value = "granclust-stability")]
    out: PathBuf,
}

fn pair(flag: &str, s: &str) -> Result<(f64, f64)> {
    let parts: Vec<&str> = s.split(',').collect();
    let bad = || anyhow::anyhow!("{flag} = {s:?}: must be two numbers \"a,b\" with 0 < a < b");
    if parts.len() != 2 {
        return Err(bad());
    }
    let a: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let b: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    if !(a.is_finite() && b.is_finite() && a > 0.0 && b > a) {
        return Err(bad());
    }
    Ok((a, b))
}

pub fn run(a: StabilityArgs) -> Result<u8> {
    if a.lambda.is_none() && a.kmax.is_none() {
        bail!("give --lambda L for the curve k(f), or --kmax Lmin,Lmax for k_max(Λ), or both");
    }
    if !(5..=10_000).contains(&a.points) || !(2..=200).contains(&a.kmax_points) {
        bail!("--points must be in 5..=10000 and --kmax-points in 2..=200");
    }
    // Every input is checked before the output directory is created.
    if let Some(lambda) = a.lambda
        && !(lambda.is_finite() && lambda > 0.0 && lambda <= 1e12)
    {
        bail!("--lambda = {lambda}: must be a finite number in (0, 1e12]");
    }
    let f_range = match &a.f_range {
        Some(s) => {
            let (x, y) = pair("--f-range", s)?;
            if y >= 1.0 {
                bail!("--f-range = {s:?}: f must stay below 1");
            }
            Some((x, y))
        }
        None => None,
    };
    let kmax_range = match &a.kmax {
        Some(k) => {
            let (lo, hi) = pair("--kmax", k)?;
            if hi > 1e12 {
                bail!("--kmax = {k:?}: Λ above 1e12 is outside the solver's range");
            }
            Some((lo, hi))
        }
        None => None,
    };
    std::fs::create_dir_all(&a.out)
        .map_err(|e| anyhow::anyhow!("cannot create output directory {}: {e}", a.out.display()))?;
    if let Some(lambda) = a.lambda {
        let c = marginal_curve(lambda, f_range, a.points, &a.out, true)?;
        match c.window {
            None => eprintln!(
                "granclust stability: no marginal solution for any f at Λ = {lambda}: the symmetric state is stable for every k"
            ),
            Some((lo, hi)) => eprintln!(
                "granclust stability: Λ = {lambda:e}: k_max = {:.5} at f = {:.5}; solutions for f in [{lo:.5}, {hi:.5}]; methods differ by at most {:.1e}",
                c.k_max, c.f_at_k_max, c.methods_differ_by
            ),
        }
    }
    if let Some((lo, hi)) = kmax_range {
        kmax_curve(&a.out, lo, hi, a.kmax_points, true)?;
    }
    eprintln!("granclust stability: outputs in {}", a.out.display());
    Ok(EXIT_OK)
}
