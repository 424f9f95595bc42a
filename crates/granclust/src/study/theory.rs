//! The hydrostatic theory for a scene (or a given Λ and f): profiles from the Grossman and
//! Enskog-type relations, each checked by a second method; `theory_profile.csv`,
//! `theory.json`, `theory_profile.png`.

use crate::error::Result;
use crate::io::{atomic, table};
use crate::scene::{Container, Scene};
use crate::theory::constitutive::{Enskog, Grossman, Reduced};
use crate::theory::hydrostatic::{self, Profile};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Which constitutive relations to solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relations {
    /// Grossman, Zhou & Ben-Naim (1997).
    Grossman,
    /// Enskog-type (Jenkins & Richman 1985).
    Enskog,
    /// Both.
    Both,
}

/// What `theory` needs besides the scene.
pub struct TheoryOptions {
    /// Which relations.
    pub relations: Relations,
    /// Grossman Λ directly (else from the scene's R, d, ε).
    pub lambda: Option<f64>,
    /// Mean density f directly (else from the scene's N, R, d).
    pub f: Option<f64>,
    /// Radial points in the output.
    pub points: usize,
    /// Output directory.
    pub out: PathBuf,
}

/// The check of a shooting profile by finite differences (`second_method` in theory.json).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SecondMethod {
    /// What was done.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// Largest |Δ n/n_c| between the two methods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_abs_difference_n_over_nc: Option<f64>,
    /// Why it was not done.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skipped: Option<String>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed: Option<String>,
}

/// One relation's result in theory.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RelationReport {
    /// n/n_c at the centre.
    pub n_max_over_nc: f64,
    /// 1 − n_max/n_c without cancellation (0 once it underflows).
    pub one_minus_n_max_over_nc: f64,
    /// log₁₀(1 − n_max/n_c), finite where the difference underflows (null above close packing).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub log10_one_minus_n_max_over_nc: f64,
    /// The log variable at the centre.
    pub y_centre: f64,
    /// p/(n_c T0).
    #[serde(rename = "pressure_over_nc_T0")]
    pub pressure_over_nc_t0: f64,
    /// T/T0 at the centre.
    #[serde(rename = "core_temperature_over_T0")]
    pub core_temperature_over_t0: f64,
    /// |2∫ r n/n_c dr − f| / f.
    pub normalization_residual: f64,
    /// How it was solved.
    pub method: String,
    /// The finite-difference check.
    pub second_method: SecondMethod,
    /// Enskog only: its Λ, (R/d)².
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub lambda_enskog_r_over_d_squared: Option<f64>,
}

/// theory.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TheoryReport {
    /// Grossman Λ.
    pub lambda: f64,
    /// Mean density over close packing.
    pub f: f64,
    /// R/d.
    pub r_over_d: f64,
    /// ε.
    pub restitution: f64,
    /// Grossman.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub grossman: Option<RelationReport>,
    /// Enskog-type.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub enskog: Option<RelationReport>,
}

/// One row of `theory_profile.csv` (empty where a relation was not solved).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TheoryRow {
    /// r/R.
    #[serde(rename = "r_over_R")]
    pub r_over_r: f64,
    /// Grossman n/n_c.
    pub n_over_nc_grossman: Option<f64>,
    /// Grossman T/T0.
    #[serde(rename = "T_over_T0_grossman")]
    pub t_over_t0_grossman: Option<f64>,
    /// Enskog-type n/n_c.
    pub n_over_nc_enskog: Option<f64>,
    /// Enskog-type T/T0.
    #[serde(rename = "T_over_T0_enskog")]
    pub t_over_t0_enskog: Option<f64>,
}

/// The finite-difference check on the shooting profile, where a uniform grid resolves it.
fn fd_check<C: Reduced + Clone>(c: &C, p: &Profile, with: impl Fn(&C, f64) -> C) -> SecondMethod {
    if c.lambda() > 1e6 {
        return SecondMethod {
            skipped: Some(
                "lambda above 1e6: a uniform grid does not resolve the boundary layer; shooting alone".into(),
            ),
            ..Default::default()
        };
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
            SecondMethod {
                method: Some("finite differences, 2000 and 4000 intervals, Richardson".into()),
                max_abs_difference_n_over_nc: Some(worst),
                ..Default::default()
            }
        }
        Err(e) => SecondMethod { failed: Some(e.to_string()), ..Default::default() },
    }
}

fn relation_report(p: &Profile, check: SecondMethod) -> RelationReport {
    RelationReport {
        n_max_over_nc: p.n_max_over_nc,
        one_minus_n_max_over_nc: p.one_minus_n_max_over_nc,
        log10_one_minus_n_max_over_nc: p.log10_one_minus_n_max_over_nc,
        y_centre: p.y_centre,
        pressure_over_nc_t0: p.pressure_over_nc_t0,
        core_temperature_over_t0: p.temperature[0],
        normalization_residual: p.normalization_residual,
        method: p.method.to_string(),
        second_method: check,
        lambda_enskog_r_over_d_squared: None,
    }
}

/// Solves the chosen relations for the scene (or the given Λ, f) and writes the outputs into
/// `a.out`; returns the report and the profiles.
pub fn theory(scene: &Scene, a: &TheoryOptions) -> Result<(TheoryReport, Vec<Profile>)> {
    let lock_out = || crate::io::lock::DirLock::acquire(&a.out, "theory", false);
    let (report, profiles, rows, _lock) = solve_rows(scene, a.relations, a.lambda, a.f, a.points, lock_out)?;
    table::write(&a.out.join("theory_profile.csv"), &rows)?;
    atomic::write(&a.out.join("theory.json"), serde_json::to_string_pretty(&report)?.as_bytes())?;
    plot(&a.out, &profiles, report.lambda, report.f)?;
    Ok((report, profiles))
}

/// Solves the chosen relations for the scene (or the given Λ, f) with `points` radial points,
/// writing nothing: the report and the profiles (the library's and the Python module's entry).
pub fn solve(
    scene: &Scene,
    relations: Relations,
    lambda: Option<f64>,
    f: Option<f64>,
    points: usize,
) -> Result<(TheoryReport, Vec<Profile>)> {
    let (report, profiles, _, ()) = solve_rows(scene, relations, lambda, f, points, || Ok(()))?;
    Ok((report, profiles))
}

/// [`solve`] with the rows of `theory_profile.csv`; `before_solving` runs once the inputs are
/// checked (the command takes its output lock there, so bad input leaves no directory).
fn solve_rows<G>(
    scene: &Scene,
    relations: Relations,
    lambda: Option<f64>,
    f: Option<f64>,
    points: usize,
    before_solving: impl FnOnce() -> Result<G>,
) -> Result<(TheoryReport, Vec<Profile>, Vec<TheoryRow>, G)> {
    if !(10..=100_000).contains(&points) {
        crate::fail!("{} = {}: must be between 10 and 100000", crate::error::opt("points"), points);
    }
    let Container::Circle { radius } = scene.container else {
        crate::fail!("scene key `container.kind` = \"periodic\": the hydrostatic theory is for the circle");
    };
    let d = scene.particles.diameter;
    let eps = scene.collisions.restitution;
    let f = f.unwrap_or_else(|| crate::theory::mean_density_over_close_packing(scene.particles.n, radius, d));
    if !(f.is_finite() && f > 0.0 && f < 1.0) {
        crate::fail!("f = {f}: the mean density over close packing must be in (0, 1); f >= 1 does not fit in the box");
    }
    let (lambda, r_over_d) = match lambda {
        Some(l) => {
            if !(l.is_finite() && (0.0..=1e12).contains(&l)) {
                crate::fail!("{} = {l}: must be a finite number in [0, 1e12]", crate::error::opt("lambda"));
            }
            if eps == 1.0 && l > 0.0 {
                crate::fail!(
                    "{} = {l} with collisions.restitution = 1: elastic disks have Λ = 0",
                    crate::error::opt("lambda")
                );
            }
            (l, if eps < 1.0 { (l / Grossman::lambda_per_area(eps)).sqrt() } else { radius / d })
        }
        None => (Grossman::from_system(radius / d, eps).lambda, radius / d),
    };
    let guard = before_solving()?;
    let grid = hydrostatic::default_grid(points);
    let mut profiles: Vec<Profile> = vec![];
    let mut report = TheoryReport { lambda, f, r_over_d, restitution: eps, grossman: None, enskog: None };
    let mut rows: Vec<TheoryRow> = grid.iter().map(|&r| TheoryRow { r_over_r: r, ..Default::default() }).collect();
    if relations != Relations::Enskog {
        let g = Grossman { lambda };
        let p = hydrostatic::shoot(&g, f, &grid)?;
        report.grossman = Some(relation_report(&p, fd_check(&g, &p, |_, l| Grossman { lambda: l })));
        for (row, (n, t)) in rows.iter_mut().zip(p.density.iter().zip(&p.temperature)) {
            (row.n_over_nc_grossman, row.t_over_t0_grossman) = (Some(*n), Some(*t));
        }
        profiles.push(p);
    }
    if relations != Relations::Grossman {
        let e = Enskog::from_system(r_over_d, eps);
        let p = hydrostatic::shoot(&e, f, &grid)?;
        let mut r = relation_report(&p, fd_check(&e, &p, |c, l| Enskog { lambda: l, eps: c.eps }));
        r.lambda_enskog_r_over_d_squared = Some(e.lambda);
        report.enskog = Some(r);
        for (row, (n, t)) in rows.iter_mut().zip(p.density.iter().zip(&p.temperature)) {
            (row.n_over_nc_enskog, row.t_over_t0_enskog) = (Some(*n), Some(*t));
        }
        profiles.push(p);
    }
    Ok((report, profiles, rows, guard))
}

fn plot(dir: &std::path::Path, profiles: &[Profile], lambda: f64, f: f64) -> Result<()> {
    use crate::plot::{Axes, Legend, Series, Style, XyFigure, both, tick_label};
    use plotters::style::RGBColor;
    let colors = [RGBColor(30, 80, 160), RGBColor(200, 40, 40)];
    let ymax =
        profiles.iter().flat_map(|p| p.density.iter()).cloned().filter(|v| v.is_finite()).fold(0.0, f64::max) * 1.1;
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
            style: if k == 0 { Style::Line } else { Style::Dashed },
        })
        .collect();
    let title = format!("Hydrostatic profile, Λ = {}, f = {f:.4}", tick_label(lambda));
    both(
        dir,
        "theory_profile",
        (900, 600),
        &XyFigure {
            axes: Axes { title: &title, x_label: "r / R", y_label: "n / n_c", x: (0.0, 1.0), y: (0.0, ymax.max(1e-3)) },
            series,
            hlines: vec![1.0],
            vlines: vec![],
            log_x: false,
            legend: Legend::UpperRight,
        },
    )?;
    Ok(())
}
