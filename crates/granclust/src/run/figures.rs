//! The figures of a run directory (PNG and SVG): the last snapshot to scale, the density
//! profile with the hydrostatic theory of the same scene, the centre-of-mass PDF against its
//! Gaussian, and the autocorrelation against its exponential.

use crate::error::Result;
use crate::observe::analysis::Analysis;
use crate::plot::{Axes, Legend, Series, SnapshotFigure, Style, XyFigure, both};
use crate::record::RunDir;
use plotters::style::RGBColor;
use std::path::Path;

/// Draws snapshot, profile, com_pdf and com_acf (PNG + SVG) into `dir`.
pub fn draw(dir: &Path, an: &Analysis, last: &[[f64; 2]], data: &RunDir) -> Result<()> {
    let theory = theory_overlay(data);
    figures(dir, an, last, data.radius, data.diameter, theory.as_ref())
}

/// Grossman and Enskog-type hydrostatic profiles n/n_c on a grid of r/R for a run with a
/// thermal wall (no theory applies to an elastic wall): (grid, Grossman, Enskog).
type TheoryCurves = (Vec<f64>, Vec<f64>, Vec<f64>);

fn theory_overlay(data: &RunDir) -> Option<TheoryCurves> {
    use crate::theory::constitutive::{Enskog, Grossman};
    use crate::theory::hydrostatic;
    let scene = &data.summary.scene;
    if !matches!(scene.wall, Some(crate::scene::Wall::Thermal { .. })) {
        return None;
    }
    let eps = scene.collisions.restitution;
    let n = data.frames.first().map(|f| f.0.len())?;
    let f = crate::theory::mean_density_over_close_packing(n, data.radius, data.diameter);
    let grid: Vec<f64> = (0..=200).map(|i| i as f64 / 200.0).collect();
    let r_over_d = data.radius / data.diameter;
    let g = hydrostatic::shoot(&Grossman::from_system(r_over_d, eps), f, &grid).ok()?;
    let e = hydrostatic::shoot(&Enskog::from_system(r_over_d, eps), f, &grid).ok()?;
    Some((grid, g.density, e.density))
}

/// snapshot.png, profile.png (with the hydrostatic theory when the wall is thermal),
/// com_pdf.png, com_acf.png (and SVGs).
fn figures(
    dir: &Path,
    an: &Analysis,
    last: &[[f64; 2]],
    radius: f64,
    diameter: f64,
    theory: Option<&TheoryCurves>,
) -> Result<()> {
    snapshot_figure(dir, an, last, radius, diameter)?;
    profile_figure(dir, an, theory)?;
    hexatic_figure(dir, an)?;
    pdf_figure(dir, an)?;
    acf_figure(dir, an)
}

/// The last snapshot, disks to scale, with the cluster's edge magnified.
fn snapshot_figure(dir: &Path, an: &Analysis, last: &[[f64; 2]], radius: f64, diameter: f64) -> Result<()> {
    let n = last.len().max(1) as f64;
    let com = last.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    let edge = an.cluster_radius_over_r.unwrap_or(0.2) * radius;
    let snap = SnapshotFigure {
        title: &format!("N = {}", last.len()),
        x: last,
        radius,
        diameter,
        inset_at: [com[0] + 0.85 * edge, com[1]],
        inset_side: 14.0 * diameter,
        target_px: 800,
    };
    both(dir, "snapshot", snap.size(), &snap)?;
    Ok(())
}

/// ⟨|ψ₆|⟩ against r in both frames, with the crystalline threshold (hexatic.png).
fn hexatic_figure(dir: &Path, an: &Analysis) -> Result<()> {
    let Some(h) = &an.hexatic else { return Ok(()) };
    let (blue, red) = (RGBColor(30, 80, 160), RGBColor(200, 40, 40));
    let r: Vec<f64> = h.profile.iter().map(|b| 0.5 * (b.r_lo + b.r_hi)).collect();
    let col = |f: fn(&crate::observe::hexatic::OrderBin) -> f64| h.profile.iter().map(f).collect::<Vec<f64>>();
    let (b, be) = (col(|b| b.abs_psi6_box), col(|b| b.abs_psi6_box_error));
    let (c, ce) = (col(|b| b.abs_psi6_com), col(|b| b.abs_psi6_com_error));
    let series = vec![
        Series { label: "about the box centre", x: &r, y: &b, err: &be, color: blue, style: Style::Points },
        Series { label: "about the centre of mass", x: &r, y: &c, err: &ce, color: red, style: Style::Points },
    ];
    both(
        dir,
        "hexatic",
        (900, 640),
        &XyFigure {
            axes: Axes {
                title: "Hexatic order",
                x_label: "r / R",
                y_label: "<|psi_6|>",
                x: (0.0, 1.0),
                y: (0.0, 1.05),
            },
            series,
            hlines: vec![h.crystalline_abs_psi6],
            vlines: vec![],
            log_x: false,
            legend: Legend::Below,
        },
    )?;
    Ok(())
}

/// n/n_c in both frames, with the hydrostatic theory.
fn profile_figure(dir: &Path, an: &Analysis, theory: Option<&TheoryCurves>) -> Result<()> {
    let blue = RGBColor(30, 80, 160);
    let red = RGBColor(200, 40, 40);
    let r: Vec<f64> = an.profile.iter().map(|b| 0.5 * (b.r_lo + b.r_hi)).collect();
    let nb: Vec<f64> = an.profile.iter().map(|b| b.density_box.value).collect();
    let eb: Vec<f64> = an.profile.iter().map(|b| b.density_box.error).collect();
    let nc: Vec<f64> = an.profile.iter().map(|b| b.density_com.value).collect();
    let ec: Vec<f64> = an.profile.iter().map(|b| b.density_com.error).collect();
    let mut series = vec![
        Series { label: "about the box centre", x: &r, y: &nb, err: &eb, color: blue, style: Style::Points },
        Series { label: "about the centre of mass", x: &r, y: &nc, err: &ec, color: red, style: Style::Points },
    ];
    if let Some((grid, g, e)) = theory {
        let green = RGBColor(20, 140, 60);
        series.push(Series {
            label: "Grossman hydrostatics",
            x: grid,
            y: g,
            err: &[],
            color: black(),
            style: Style::Line,
        });
        series.push(Series {
            label: "Enskog-type hydrostatics",
            x: grid,
            y: e,
            err: &[],
            color: green,
            style: Style::Dashed,
        });
    }
    let ymax = nb
        .iter()
        .zip(&eb)
        .chain(nc.iter().zip(&ec))
        .map(|(v, e)| v + e)
        .chain(theory.iter().flat_map(|t| t.1.iter().chain(&t.2).cloned()))
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        * 1.1;
    both(
        dir,
        "profile",
        (900, 640),
        &XyFigure {
            axes: Axes {
                title: "Radial density profile",
                x_label: "r / R",
                y_label: "n / n_c",
                x: (0.0, 1.0),
                y: (0.0, ymax.max(1e-3)),
            },
            series,
            hlines: vec![1.0],
            vlines: vec![],
            log_x: false,
            legend: Legend::Below,
        },
    )?;
    Ok(())
}

/// ln P(r_m) against (r_m/R)² with the Gaussian line.
fn pdf_figure(dir: &Path, an: &Analysis) -> Result<()> {
    let blue = RGBColor(30, 80, 160);
    let red = RGBColor(200, 40, 40);
    let pdf: Vec<_> = an.com.pdf.iter().filter(|b| b.count > 0).collect();
    let u: Vec<f64> = pdf.iter().map(|b| 0.5 * (b.r_lo * b.r_lo + b.r_hi * b.r_hi)).collect();
    let lp: Vec<f64> = pdf.iter().map(|b| b.pdf.ln()).collect();
    let le: Vec<f64> = pdf.iter().map(|b| b.pdf_error / b.pdf).collect();
    let s2 = an.com.sigma2_over_r2.value;
    let umax = u.iter().cloned().fold(1e-12, f64::max) * 1.05;
    let fit_u = vec![0.0, umax];
    let fit_y: Vec<f64> = fit_u.iter().map(|x| -(std::f64::consts::PI * s2).ln() - x / s2).collect();
    let (lo, hi) = crate::plot::padded_range(lp.iter().chain(&fit_y).cloned(), 0.5);
    both(
        dir,
        "com_pdf",
        (900, 600),
        &XyFigure {
            axes: Axes {
                title: "Centre-of-mass PDF",
                x_label: "(r_m / R)²",
                y_label: "ln [P(r_m) R²]",
                x: (0.0, umax),
                y: (lo, hi),
            },
            series: vec![
                Series { label: "measured", x: &u, y: &lp, err: &le, color: blue, style: Style::Points },
                Series {
                    label: &format!("Gaussian, sigma/R = {:.4}", an.com.sigma_over_r),
                    x: &fit_u,
                    y: &fit_y,
                    err: &[],
                    color: red,
                    style: Style::Line,
                },
            ],
            hlines: vec![],
            vlines: vec![],
            log_x: false,
            legend: Legend::Below,
        },
    )?;
    Ok(())
}

/// The autocorrelation of r_m with its exponential.
fn acf_figure(dir: &Path, an: &Analysis) -> Result<()> {
    let blue = RGBColor(30, 80, 160);
    let red = RGBColor(200, 40, 40);
    let dt = an.com.sample_interval;
    let t: Vec<f64> = (0..an.com.acf.len()).map(|k| k as f64 * dt).collect();
    let fit: Vec<f64> = t.iter().map(|x| (-x / an.com.relaxation_time).exp()).collect();
    let tmax = t.last().copied().unwrap_or(1.0).max(dt);
    let ymin = an.com.acf.iter().cloned().fold(0.0, f64::min) - 0.05;
    both(
        dir,
        "com_acf",
        (900, 600),
        &XyFigure {
            axes: Axes {
                title: "Centre-of-mass autocorrelation",
                x_label: "lag t  (d·√(m/T0))",
                y_label: "⟨r_m(t)·r_m(0)⟩ / ⟨r_m²⟩",
                x: (0.0, tmax),
                y: (ymin, 1.05),
            },
            series: vec![
                Series { label: "measured", x: &t, y: &an.com.acf, err: &[], color: blue, style: Style::Line },
                Series {
                    label: &format!("exp(−t/(h/k)), h/k = {:.1}", an.com.relaxation_time),
                    x: &t,
                    y: &fit,
                    err: &[],
                    color: red,
                    style: Style::Line,
                },
            ],
            hlines: vec![0.0],
            vlines: vec![],
            log_x: false,
            legend: Legend::Below,
        },
    )?;
    Ok(())
}

fn black() -> plotters::style::RGBColor {
    plotters::style::RGBColor(0, 0, 0)
}
