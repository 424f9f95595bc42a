//! Run a scene from Rust and print the study's two headline numbers with their error bars:
//! the peak density n_max/n_c and the spread σ/R of the cluster's centre of mass.
//!
//! `cargo run --release --example run_and_report -- [N] [OUT]` (defaults: N = 700 in a circle of
//! R = 25 d, 3000 time units; OUT a temporary directory).

use granclust::run::{RunOptions, run_scene};
use granclust::scene::{Container, Scene};

/// Runs the scene at `n` disks into `out` and returns (n_max/n_c, error, σ/R, error).
pub fn run(n: usize, out: &std::path::Path) -> Result<(f64, f64, f64, f64), granclust::error::Error> {
    // The study's seed system (ε = 0.888, thermal wall), made small: R = 25 d.
    let mut scene = Scene::default_scene();
    scene.container = Container::Circle { radius: 25.0 };
    scene.particles.n = n;
    scene.run.warmup = 500.0;
    scene.run.production = 3000.0;
    scene.run.snapshot_interval = 5.0;
    let scene = scene.validated()?;
    let report = run_scene(&scene, &RunOptions::new(out))?;
    let an = report.analysis.expect("a circle with snapshots is analysed");
    Ok((an.n_max_over_nc_com_frame, an.n_max_over_nc_com_frame_error, an.com.sigma_over_r, an.com.sigma_over_r_error))
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let n = args.first().map(|s| s.parse()).transpose()?.unwrap_or(700);
    let tmp = tempfile::tempdir()?;
    let out = args.get(1).map(std::path::PathBuf::from).unwrap_or_else(|| tmp.path().join("run"));
    let (nmax, nmax_err, sigma, sigma_err) = run(n, &out)?;
    println!(
        "N = {n}: n_max/n_c = {nmax:.4} ± {nmax_err:.4} (centre-of-mass frame), sigma/R = {sigma:.4} ± {sigma_err:.4}"
    );
    Ok(())
}
