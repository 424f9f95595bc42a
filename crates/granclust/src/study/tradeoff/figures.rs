//! The trade-off's figures: LAMMPS cost and profile χ² against kn, cost against N, relative
//! error against production time.

use super::Entry;
use crate::error::Result;
use crate::plot::{Axes, Legend, Panels, Series, Style, XyFigure, both, padded_range};
use plotters::style::RGBColor;
use std::path::Path;

const BLUE: RGBColor = RGBColor(30, 80, 160);
const RED: RGBColor = RGBColor(200, 40, 40);
const GREEN: RGBColor = RGBColor(20, 140, 60);

/// One n_c of the LAMMPS grid: label, log10 kn, log10 cost, profile χ² per bin.
type PerNc = (String, Vec<f64>, Vec<f64>, Vec<f64>);

/// tradeoff_lammps.png (cost and profile χ² against kn), tradeoff_methods.png (cost against N),
/// tradeoff_production.png (relative error against production time).
pub(super) fn figures(out: &Path, es: &[Entry]) -> Result<()> {
    lammps_figure(out, es)?;
    methods_figure(out, es)?;
    production_figure(out, es)
}

/// tradeoff_lammps: LAMMPS cost and profile χ² against kn, one series per n_c.
fn lammps_figure(out: &Path, es: &[Entry]) -> Result<()> {
    let colors = [BLUE, RED, GREEN];
    let lam: Vec<&Entry> = es.iter().filter(|e| e.study == "lammps").collect();
    if !lam.is_empty() {
        let mut ncs: Vec<f64> = lam.iter().filter_map(|e| e.steps_per_contact).collect();
        ncs.sort_by(f64::total_cmp);
        ncs.dedup();
        let mut data: Vec<PerNc> = vec![];
        for &nc in &ncs {
            let pts: Vec<&&Entry> = lam.iter().filter(|e| e.steps_per_contact == Some(nc)).collect();
            let x: Vec<f64> = pts.iter().map(|e| e.kn.unwrap_or(f64::NAN).log10()).collect();
            let cost: Vec<f64> = pts.iter().map(|e| e.wall_seconds_per_time_unit.unwrap_or(f64::NAN).log10()).collect();
            let chi: Vec<f64> = pts.iter().map(|e| e.profile_chi2_per_bin.unwrap_or(f64::NAN)).collect();
            data.push((format!("n_c = {nc}"), x, cost, chi));
        }
        let bounds = |v: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = padded_range(v, 0.0);
            if lo.is_finite() { (lo - 0.1 * (hi - lo).max(0.5), hi + 0.1 * (hi - lo).max(0.5)) } else { (0.0, 1.0) }
        };
        let xr = bounds(&mut data.iter().flat_map(|d| d.1.iter().cloned()));
        let cr = bounds(&mut data.iter().flat_map(|d| d.2.iter().cloned()));
        let chr = bounds(&mut data.iter().flat_map(|d| d.3.iter().cloned()).chain([0.0, 1.0]));
        // One series per n_c, against log10 kn.
        let per_nc = |y: fn(&PerNc) -> &Vec<f64>, style: Style| -> Vec<Series> {
            data.iter()
                .enumerate()
                .map(|(k, d)| Series { label: &d.0, x: &d.1, y: y(d), err: &[], color: colors[k % 3], style })
                .collect()
        };
        let figs = vec![
            XyFigure {
                axes: Axes {
                    title: "LAMMPS cost",
                    x_label: "log10 (kn / (T0/d²))",
                    y_label: "log10 (wall s per time unit d·√(m/T0))",
                    x: xr,
                    y: cr,
                },
                series: per_nc(|d| &d.2, Style::Line),
                hlines: vec![],
                vlines: vec![],
                log_x: false,
                legend: Legend::UpperLeft,
            },
            XyFigure {
                axes: Axes {
                    title: "LAMMPS profile against the native engine",
                    x_label: "log10 (kn / (T0/d²))",
                    y_label: "χ² per bin",
                    x: xr,
                    y: (0.0, chr.1),
                },
                series: per_nc(|d| &d.3, Style::Points),
                hlines: vec![1.0],
                vlines: vec![],
                log_x: false,
                legend: Legend::UpperRight,
            },
        ];
        both(out, "tradeoff_lammps", (1300, 520), &Panels { panels: figs })?;
    }
    Ok(())
}

/// tradeoff_methods: the cost of both methods against N.
fn methods_figure(out: &Path, es: &[Entry]) -> Result<()> {
    let met: Vec<&Entry> = es.iter().filter(|e| e.study == "methods").collect();
    if !met.is_empty() {
        let pick = |l: &str| -> (Vec<f64>, Vec<f64>) {
            met.iter()
                .filter(|e| e.label == l)
                .map(|e| (e.n.unwrap_or(0) as f64, e.wall_seconds_per_time_unit.unwrap_or(f64::NAN).log10()))
                .unzip()
        };
        let (nx, ny) = pick("native");
        let (lx, ly) = pick("lammps");
        let all: Vec<f64> = ny.iter().chain(&ly).cloned().filter(|v| v.is_finite()).collect();
        let (lo, hi) = padded_range(all.iter().cloned(), 0.3);
        let xmax = nx.iter().cloned().fold(1.0, f64::max) * 1.08;
        both(
            out,
            "tradeoff_methods",
            (900, 600),
            &XyFigure {
                axes: Axes {
                    title: "Event-driven against soft-disk DEM",
                    x_label: "N",
                    y_label: "log10 (wall s per time unit d·√(m/T0))",
                    x: (0.0, xmax),
                    y: (lo, hi),
                },
                series: vec![
                    Series {
                        label: "granclust (event-driven)",
                        x: &nx,
                        y: &ny,
                        err: &[],
                        color: BLUE,
                        style: Style::Line,
                    },
                    Series { label: "LAMMPS gran/hooke", x: &lx, y: &ly, err: &[], color: RED, style: Style::Dashed },
                ],
                hlines: vec![],
                vlines: vec![],
                log_x: false,
                legend: Legend::LowerRight,
            },
        )?;
    }
    Ok(())
}

/// tradeoff_production: relative errors against the production time.
fn production_figure(out: &Path, es: &[Entry]) -> Result<()> {
    let pro: Vec<&Entry> = es.iter().filter(|e| e.study == "production").collect();
    if !pro.is_empty() {
        let x: Vec<f64> = pro.iter().map(|e| e.production.unwrap_or(f64::NAN).log10()).collect();
        let rel = |f: fn(&Entry) -> Option<(f64, f64)>| -> Vec<f64> {
            pro.iter().map(|e| f(e).map_or(f64::NAN, |(v, er)| (er / v).log10())).collect()
        };
        let yn = rel(|e| e.n_max_over_nc);
        let ys = rel(|e| e.sigma_over_r);
        // T^(-1/2) through the longest run's σ error.
        let last = x.len() - 1;
        let guide: Vec<f64> = x.iter().map(|&t| ys[last] - 0.5 * (t - x[last])).collect();
        let all: Vec<f64> = yn.iter().chain(&ys).chain(&guide).cloned().filter(|v| v.is_finite()).collect();
        let (lo, hi) = padded_range(all.iter().cloned(), 0.2);
        both(
            out,
            "tradeoff_production",
            (900, 600),
            &XyFigure {
                axes: Axes {
                    title: "Error bars against production time",
                    x_label: "log10 (production time / d·√(m/T0))",
                    y_label: "log10 relative error",
                    x: (x[0] - 0.2, x[last] + 0.2),
                    y: (lo, hi),
                },
                series: vec![
                    Series { label: "n_max / n_c", x: &x, y: &yn, err: &[], color: BLUE, style: Style::Points },
                    Series { label: "σ / R", x: &x, y: &ys, err: &[], color: RED, style: Style::Points },
                    Series { label: "T^(-1/2)", x: &x, y: &guide, err: &[], color: GREEN, style: Style::Dashed },
                ],
                hlines: vec![-2.0],
                vlines: vec![],
                log_x: false,
                legend: Legend::UpperRight,
            },
        )?;
    }
    Ok(())
}
