//! `granclust theory`: hydrostatic profiles for a scene (or a given Λ and f) from the Grossman
//! and Enskog-type relations; theory_profile.csv, theory.json, theory_profile.png.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::{Result, bail};
use granclust::io::atomic;
use granclust::scene::Container;
use granclust::theory::constitutive::{Enskog, GROSSMAN_GAMMA, Grossman, Reduced};
use granclust::theory::hydrostatic::{self, Profile};
use serde_json::json;
use std::fmt::Write;
use std::path::PathBuf;

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum Cr {
    /// Grossman, Zhou & Ben-Naim (1997).
    Grossman,
    /// Enskog-type (Jenkins & Richman 1985).
    Enskog,
    /// Both.
    Both,
}

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct TheoryArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Constitutive relations to solve.
    #[arg(long, value_enum, default_value_t = Cr::Both)]
    cr: Cr,
    /// Grossman Λ directly (else from the scene's R, d, ε).
    #[arg(long)]
    lambda: Option<f64>,
    /// Mean density f = N/(n_c π R²) directly (else from the scene's N, R, d).
    #[arg(long)]
    f: Option<f64>,
    /// Radial points in the output.
    #[arg(long, default_value_t = 200)]
    points: usize,
    /// Output directory.
    #[arg(long, default_value = "granclust-theory")]
    out: PathBuf,
}

/// Grossman Λ per unit (R/d)², (32/(3γ))(1−ε²).
fn lambda_per_area(eps: f64) -> f64 {
    32.0 / (3.0 * GROSSMAN_GAMMA) * (1.0 - eps * eps)
}

/// The finite-difference check on the shooting profile, where a uniform grid resolves it.
fn fd_check<C: Reduced + Clone>(c: &C, p: &Profile, with: impl Fn(&C, f64) -> C) -> serde_json::Value {
    if c.lambda() > 1e6 {
        return json!({"skipped": "lambda above 1e6: a uniform grid does not resolve the boundary layer; shooting alone"});
    }
    match hydrostatic::finite_difference(c, p.f, 2000, with) {
        Ok(d) => {
            let mut worst: f64 = 0.0;
            for (k, &r) in p.r.iter().enumerate() {
                let x = r * 2000.0;
                let i = (x.floor() as usize).min(1999);
                let w = x - i as f64;
                let dn = (1.0 - w) * d.density[i] + w * d.density[i + 1];
                worst = worst.max((dn - p.density[k]).abs());
            }
            json!({"method": "finite differences, 2000 and 4000 intervals, Richardson", "max_abs_difference_n_over_nc": worst})
        }
        Err(e) => json!({"failed": e.to_string()}),
    }
}

fn summary(p: &Profile, check: serde_json::Value) -> serde_json::Value {
    json!({
        "n_max_over_nc": p.n_max_over_nc,
        "one_minus_n_max_over_nc": p.one_minus_n_max_over_nc,
        "log10_one_minus_n_max_over_nc": p.log10_one_minus_n_max_over_nc,
        "y_centre": p.y_centre,
        "pressure_over_nc_T0": p.pressure_over_nc_t0,
        "core_temperature_over_T0": p.temperature[0],
        "normalization_residual": p.normalization_residual,
        "method": p.method,
        "second_method": check,
    })
}

pub fn run(a: TheoryArgs) -> Result<u8> {
    let scene = load_scene(&a.scene)?;
    if !(10..=100_000).contains(&a.points) {
        bail!("--points = {}: must be between 10 and 100000", a.points);
    }
    let radius = match scene.container {
        Container::Circle { radius } => radius,
        Container::Periodic { .. } => {
            bail!("scene key `container.kind` = \"periodic\": the hydrostatic theory is for the circle")
        }
    };
    let d = scene.particles.diameter;
    let eps = scene.collisions.restitution;
    let f = match a.f {
        Some(f) => f,
        None => granclust::theory::mean_density_over_close_packing(scene.particles.n, radius, d),
    };
    if !(f.is_finite() && f > 0.0 && f < 1.0) {
        bail!("f = {f}: the mean density over close packing must be in (0, 1); f >= 1 does not fit in the box");
    }
    let (lambda, r_over_d) = match a.lambda {
        Some(l) => {
            if !(l.is_finite() && (0.0..=1e12).contains(&l)) {
                bail!("--lambda = {l}: must be a finite number in [0, 1e12]");
            }
            if eps == 1.0 && l > 0.0 {
                bail!("--lambda = {l} with collisions.restitution = 1: elastic disks have Λ = 0");
            }
            (l, if eps < 1.0 { (l / lambda_per_area(eps)).sqrt() } else { radius / d })
        }
        None => (lambda_per_area(eps) * (radius / d).powi(2), radius / d),
    };
    std::fs::create_dir_all(&a.out)?;
    let grid = hydrostatic::default_grid(a.points);
    let mut profiles: Vec<Profile> = vec![];
    let mut report = json!({"lambda": lambda, "f": f, "r_over_d": r_over_d, "restitution": eps});
    if a.cr != Cr::Enskog {
        let g = Grossman { lambda };
        let p = hydrostatic::shoot(&g, f, &grid)?;
        report["grossman"] = summary(&p, fd_check(&g, &p, |_, l| Grossman { lambda: l }));
        profiles.push(p);
    }
    if a.cr != Cr::Grossman {
        let e = Enskog::from_system(r_over_d, eps);
        let p = hydrostatic::shoot(&e, f, &grid)?;
        report["enskog"] = summary(&p, fd_check(&e, &p, |c, l| Enskog { lambda: l, eps: c.eps }));
        report["enskog"]["lambda_enskog_r_over_d_squared"] = json!(e.lambda);
        profiles.push(p);
    }
    let mut csv = String::from("r_over_R");
    for p in &profiles {
        let _ = write!(csv, ",n_over_nc_{0},T_over_T0_{0}", p.relation);
    }
    csv.push('\n');
    for (k, r) in grid.iter().enumerate() {
        let _ = write!(csv, "{r}");
        for p in &profiles {
            let _ = write!(csv, ",{},{}", p.density[k], p.temperature[k]);
        }
        csv.push('\n');
    }
    atomic::write(&a.out.join("theory_profile.csv"), csv.as_bytes())?;
    atomic::write(&a.out.join("theory.json"), serde_json::to_string_pretty(&report)?.as_bytes())?;
    plot(&a.out, &profiles, lambda, f)?;
    for p in &profiles {
        // Above close packing (the Enskog-type relation allows it) 1 − n_max/n_c < 0 has no
        // logarithm: say so instead of printing NaN.
        let gap = if p.n_max_over_nc > 1.0 {
            "above close packing".to_string()
        } else {
            format!("log10(1 - n_max/n_c) = {:.3}", p.log10_one_minus_n_max_over_nc)
        };
        eprintln!(
            "granclust theory: {}: n_max/n_c = {:.10} ({gap}), p/(n_c T0) = {:.6e}, residual {:.1e}",
            p.relation, p.n_max_over_nc, p.pressure_over_nc_t0, p.normalization_residual
        );
    }
    eprintln!("granclust theory: outputs in {} (theory.json, theory_profile.csv, theory_profile.png)", a.out.display());
    Ok(EXIT_OK)
}

fn plot(dir: &std::path::Path, profiles: &[Profile], lambda: f64, f: f64) -> Result<()> {
    use granclust::plot::{Axes, Legend, Series, Style, XyFigure, both};
    use plotters::style::RGBColor;
    let colors = [RGBColor(30, 80, 160), RGBColor(200, 40, 40)];
    let ymax = profiles.iter().flat_map(|p| p.density.iter()).cloned().fold(1.0, f64::max) * 1.08;
    let labels: Vec<String> = profiles.iter().map(|p| format!("{} (n/n_c)", p.relation)).collect();
    let series: Vec<Series> = profiles
        .iter()
        .zip(&labels)
        .enumerate()
        .map(|(k, (p, l))| Series {
            label: l,
            x: &p.r,
            y: &p.density,
            err: &[],
            color: colors[k % 2],
            style: Style::Line,
        })
        .collect();
    let title = format!("Hydrostatic profile, Lambda = {lambda:.4e}, f = {f:.4}");
    both(
        dir,
        "theory_profile",
        (900, 600),
        &XyFigure {
            axes: Axes { title: &title, x_label: "r / R", y_label: "n / n_c", x: (0.0, 1.0), y: (0.0, ymax) },
            series,
            hlines: vec![1.0],
            vlines: vec![],
            log_x: false,
            legend: Legend::MiddleRight,
        },
    )?;
    Ok(())
}
