//! `granclust analyze DIR`: steady-state analysis of a finished run; writes profile.csv,
//! com_pdf.csv, com_acf.csv, analysis.md, the figures, and adds `analysis` to summary.json.

use super::EXIT_OK;
use anyhow::{Context, Result, anyhow, bail};
use granclust::error::AnalysisError;
use granclust::io::{atomic, snapshot};
use granclust::observe::analysis::{self, Analysis};
use granclust::observe::series;
use serde_json::Value;
use std::fmt::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct AnalyzeArgs {
    /// Directory of a finished `granclust run`.
    dir: PathBuf,
    /// Number of radial bins of the density profile.
    #[arg(long, default_value_t = 50)]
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

fn num(v: &Value, path: &[&str]) -> Option<f64> {
    path.iter().try_fold(v, |v, k| v.get(k))?.as_f64()
}

/// Columns of `timeseries.csv` the analyses use.
pub struct SeriesData {
    /// Time.
    pub times: Vec<f64>,
    /// Centre of mass.
    pub com: Vec<[f64; 2]>,
    /// Kinetic energy.
    pub kinetic_energy: Vec<f64>,
    /// Cumulative energy injected by the wall.
    pub energy_injected: Vec<f64>,
}

/// Reads `timeseries.csv`: times, centre of mass, kinetic energy, injected energy.
pub fn read_series(path: &Path) -> Result<SeriesData> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    if lines.next() != Some(series::HEADER.trim_end()) {
        bail!("{}: not a granclust time series (unexpected header)", path.display());
    }
    let (mut t, mut c, mut ke, mut inj) = (vec![], vec![], vec![], vec![]);
    for (k, line) in lines.enumerate() {
        let f: Vec<f64> = line
            .split(',')
            .map(|s| s.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| anyhow!("{}: row {} is not numeric", path.display(), k + 2))?;
        if f.len() != 9 {
            bail!("{}: row {} has {} columns, expected 9", path.display(), k + 2, f.len());
        }
        t.push(f[0]);
        c.push([f[1], f[2]]);
        ke.push(f[3]);
        inj.push(f[7]);
    }
    Ok(SeriesData { times: t, com: c, kinetic_energy: ke, energy_injected: inj })
}

/// A finished run loaded from its directory: what the analysis takes.
pub struct RunData {
    /// summary.json as written by the run.
    pub summary: Value,
    /// Circle radius.
    pub radius: f64,
    /// Disk diameter.
    pub diameter: f64,
    /// Disk mass.
    pub mass: f64,
    /// Temperature unit.
    pub t0: f64,
    /// The user's warm-up.
    pub warmup: f64,
    /// Snapshot times.
    pub frame_times: Vec<f64>,
    /// Snapshots.
    pub frames: Vec<granclust::observe::Frame>,
    /// The time series.
    pub series: SeriesData,
    /// snapshots.bin ended inside a frame.
    pub truncated: bool,
}

impl RunData {
    /// The analysis input using only what was recorded up to time `until`.
    pub fn input(&self, bins: usize, until: f64) -> analysis::Input<'_> {
        let nf = self.frame_times.partition_point(|&t| t <= until);
        let ns = self.series.times.partition_point(|&t| t <= until);
        analysis::Input {
            radius: self.radius,
            diameter: self.diameter,
            mass: self.mass,
            t0: self.t0,
            warmup: self.warmup,
            frame_times: &self.frame_times[..nf],
            frames: &self.frames[..nf],
            series_times: &self.series.times[..ns],
            series_com: &self.series.com[..ns],
            series_ke: &self.series.kinetic_energy[..ns],
            profile_bins: bins,
        }
    }
}

/// Loads a run directory (summary.json, snapshots.bin, timeseries.csv) for analysis.
pub fn load(dir: &Path) -> Result<RunData> {
    let summary_path = dir.join("summary.json");
    if !dir.is_dir() {
        return Err(AnalysisError::NotARun(format!("{} does not exist or is not a directory", dir.display())).into());
    }
    if !summary_path.exists() && dir.join("checkpoint.bin").exists() {
        return Err(AnalysisError::NotARun(format!(
            "{} holds an interrupted run (checkpoint.bin, no summary.json): finish it with `granclust run --resume --out {}`",
            dir.display(),
            dir.display()
        ))
        .into());
    }
    if !summary_path.exists() {
        let partial = std::fs::read_dir(dir)
            .map(|d| d.filter_map(|e| e.ok()).any(|e| e.file_name().to_string_lossy().ends_with(".partial")))
            .unwrap_or(false);
        return Err(AnalysisError::NotARun(if partial {
            format!(
                "{} holds an unfinished run (only *.partial files, no summary.json): wait for it or rerun",
                dir.display()
            )
        } else {
            format!("{} is not a granclust run directory (no summary.json)", dir.display())
        })
        .into());
    }
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(&summary_path)?)
        .with_context(|| format!("{} is not valid JSON", summary_path.display()))?;
    let scene = summary
        .get("scene")
        .ok_or_else(|| anyhow!("{}: not a granclust run summary (no scene recorded)", summary_path.display()))?;
    if scene["container"]["kind"] != "circle" {
        bail!(
            "{}: radial analysis needs a circular container, this run is {}",
            dir.display(),
            scene["container"]["kind"]
        );
    }
    let get =
        |p: &[&str]| num(scene, p).ok_or_else(|| anyhow!("{}: scene lacks {}", summary_path.display(), p.join(".")));
    let radius = get(&["container", "radius"])?;
    let diameter = get(&["particles", "diameter"])?;
    let mass = get(&["particles", "mass"])?;
    let t0 = num(scene, &["wall", "temperature"]).map_or_else(|| get(&["particles", "temperature"]), Ok)?;
    let warmup = get(&["run", "warmup"])?;

    let snaps_path = dir.join("snapshots.bin");
    if !snaps_path.exists() {
        bail!("{}: no snapshots.bin (run with run.snapshots = true to analyse profiles)", dir.display());
    }
    let snaps = snapshot::read(&snaps_path)?;
    let frame_times: Vec<f64> = snaps.frames.iter().map(|f| f.time).collect();
    let frames: Vec<granclust::observe::Frame> = snaps.frames.into_iter().map(|f| (f.x, f.v)).collect();
    let series = read_series(&dir.join("timeseries.csv"))?;
    Ok(RunData { summary, radius, diameter, mass, t0, warmup, frame_times, frames, series, truncated: snaps.truncated })
}

/// Analyses a run directory and writes the analysis outputs into it.
pub fn analyze_dir(dir: &Path, bins: usize) -> Result<Analysis> {
    let data = load(dir)?;
    let summary_path = dir.join("summary.json");
    let mut an = analysis::analyse(&data.input(bins, f64::INFINITY))?;
    let mut summary = data.summary.clone();
    if data.truncated {
        an.warnings.push("snapshots.bin ended inside a frame (an interrupted writer); that frame was dropped".into());
    }
    write_outputs(dir, &an)?;
    let last = &data.frames[data.frames.len() - 1].0;
    let theory = theory_overlay(&data);
    figures(dir, &an, last, data.radius, data.diameter, theory.as_ref())?;
    let obj = summary.as_object_mut().ok_or_else(|| anyhow!("{}: not a JSON object", summary_path.display()))?;
    obj.insert("n_max_over_nc".into(), an.n_max_over_nc.into());
    obj.insert("n_max_over_nc_error".into(), an.n_max_over_nc_error.into());
    obj.insert("sigma_over_R".into(), an.com.sigma_over_r.into());
    obj.insert("sigma_over_R_error".into(), an.com.sigma_over_r_error.into());
    obj.insert("relaxation_time".into(), an.com.relaxation_time.into());
    obj.insert("relaxation_time_error".into(), an.com.relaxation_time_error.into());
    let mut compact = serde_json::to_value(&an)?;
    if let Some(c) = compact.get_mut("com").and_then(|c| c.as_object_mut()) {
        c.remove("pdf");
        c.remove("acf");
    }
    if let Some(c) = compact.as_object_mut() {
        c.remove("profile");
    }
    obj.insert("analysis".into(), compact);
    atomic::write(&summary_path, serde_json::to_string_pretty(&summary)?.as_bytes())?;
    Ok(an)
}

fn write_outputs(dir: &Path, an: &Analysis) -> Result<()> {
    let mut p = String::from(
        "r_lo_over_R,r_hi_over_R,r_mid_over_R,n_over_nc_box,n_over_nc_box_error,n_over_nc_com,n_over_nc_com_error,T_over_T0,T_over_T0_error\n",
    );
    for b in &an.profile {
        let _ = writeln!(
            p,
            "{},{},{},{},{},{},{},{},{}",
            b.r_lo,
            b.r_hi,
            0.5 * (b.r_lo + b.r_hi),
            b.density_box.value,
            b.density_box.error,
            b.density_com.value,
            b.density_com.error,
            b.temperature,
            b.temperature_error
        );
    }
    atomic::write(&dir.join("profile.csv"), p.as_bytes())?;
    let s2 = an.com.sigma2_over_r2.value;
    let mut c =
        String::from("r_lo_over_R,r_hi_over_R,r_mid_over_R,r_mid_over_R_squared,count,pdf,pdf_error,gaussian_pdf\n");
    for b in &an.com.pdf {
        let u = 0.5 * (b.r_lo * b.r_lo + b.r_hi * b.r_hi);
        let g = (-u / s2).exp() / (std::f64::consts::PI * s2);
        let _ = writeln!(
            c,
            "{},{},{},{},{},{},{},{}",
            b.r_lo,
            b.r_hi,
            0.5 * (b.r_lo + b.r_hi),
            u,
            b.count,
            b.pdf,
            b.pdf_error,
            g
        );
    }
    atomic::write(&dir.join("com_pdf.csv"), c.as_bytes())?;
    let mut f = String::from("lag_time,acf,exponential_fit\n");
    for (k, r) in an.com.acf.iter().enumerate() {
        let t = k as f64 * an.com.sample_interval;
        let _ = writeln!(f, "{},{},{}", t, r, (-t / an.com.relaxation_time).exp());
    }
    atomic::write(&dir.join("com_acf.csv"), f.as_bytes())?;
    atomic::write(&dir.join("analysis.md"), markdown(an).as_bytes())?;
    Ok(())
}

/// Grossman and Enskog-type hydrostatic profiles n/n_c on a grid of r/R for a run with a
/// thermal wall (no theory applies to an elastic wall): (grid, Grossman, Enskog).
type TheoryCurves = (Vec<f64>, Vec<f64>, Vec<f64>);

fn theory_overlay(data: &RunData) -> Option<TheoryCurves> {
    use granclust::theory::constitutive::{Enskog, Grossman};
    use granclust::theory::hydrostatic;
    let scene = data.summary.get("scene")?;
    if scene["wall"]["kind"] != "thermal" {
        return None;
    }
    let eps = scene["collisions"]["restitution"].as_f64()?;
    let n = data.frames.first().map(|f| f.0.len())?;
    let f = granclust::theory::mean_density_over_close_packing(n, data.radius, data.diameter);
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
    use granclust::plot::{Axes, Legend, Series, SnapshotFigure, Style, XyFigure, both};
    use plotters::style::RGBColor;
    let blue = RGBColor(30, 80, 160);
    let red = RGBColor(200, 40, 40);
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
    let pdf: Vec<_> = an.com.pdf.iter().filter(|b| b.count > 0).collect();
    let u: Vec<f64> = pdf.iter().map(|b| 0.5 * (b.r_lo * b.r_lo + b.r_hi * b.r_hi)).collect();
    let lp: Vec<f64> = pdf.iter().map(|b| b.pdf.ln()).collect();
    let le: Vec<f64> = pdf.iter().map(|b| b.pdf_error / b.pdf).collect();
    let s2 = an.com.sigma2_over_r2.value;
    let umax = u.iter().cloned().fold(1e-12, f64::max) * 1.05;
    let fit_u = vec![0.0, umax];
    let fit_y: Vec<f64> = fit_u.iter().map(|x| -(std::f64::consts::PI * s2).ln() - x / s2).collect();
    let (lo, hi) = granclust::plot::padded_range(lp.iter().chain(&fit_y).cloned(), 0.5);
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
            legend: Legend::MiddleRight,
        },
    )?;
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
            legend: Legend::MiddleRight,
        },
    )?;
    Ok(())
}

/// A table cell: the number, or "—" where there is none (an error that was not estimated).
fn cell(v: f64, digits: usize) -> String {
    if v.is_finite() { format!("{v:.digits$}") } else { "—".into() }
}

fn markdown(an: &Analysis) -> String {
    let c = &an.com;
    let s = &an.steady_state;
    let mut m = String::from(
        "# Steady-state analysis\n\nUnits: lengths in d and R, times in d·√(m/T0), temperatures in T0; \
         n_c = 2/(√3 d²) is the density of hexagonal close packing.\n\n\
         | quantity | value | error | unit | note |\n| --- | --- | --- | --- | --- |\n",
    );
    let mut row = |q: &str, v: f64, e: f64, unit: &str, note: &str| {
        let _ = writeln!(m, "| {q} | {} | {} | {unit} | {note} |", cell(v, 6), cell(e, 6));
    };
    row(
        "n_max / n_c (box frame)",
        an.n_max_over_nc,
        an.n_max_over_nc_error,
        "1",
        "peak bin of the profile about the centre",
    );
    row("n_max / n_c (centre-of-mass frame)", an.n_max_over_nc_com_frame, an.n_max_over_nc_com_frame_error, "1", "");
    row("cluster radius / R", an.cluster_radius_over_r.unwrap_or(f64::NAN), f64::NAN, "1", "where n falls to n_max/2");
    row("mean T / T0", an.mean_temperature_over_t0, f64::NAN, "1", "all disks");
    row("core T / T0", an.core_temperature_over_t0, f64::NAN, "1", "innermost bin");
    row("σ / R", c.sigma_over_r, c.sigma_over_r_error, "1", "√⟨r_m²⟩, block error");
    row("σ / R from ln P slope", c.sigma_over_r_from_slope, c.sigma_over_r_from_slope_error, "1", "Gaussian fit");
    row("kurtosis ⟨r⁴⟩/⟨r²⟩²", c.kurtosis, c.kurtosis_error, "1", "Gaussian: 2");
    row("KS p-value, x", c.ks_p_x, f64::NAN, "1", "vs Normal, effective n");
    row("KS p-value, y", c.ks_p_y, f64::NAN, "1", "");
    row(
        "relaxation time h/k",
        c.relaxation_time,
        c.relaxation_time_error,
        "d·√(m/T0)",
        "e-folding time of the ACF of r_m",
    );
    row(
        "h/k, integrated ACF",
        c.relaxation_time_integrated,
        c.relaxation_time_integrated_error,
        "d·√(m/T0)",
        "Sokal window",
    );
    row("h/k, exponential fit", c.relaxation_time_fit, f64::NAN, "d·√(m/T0)", "fit of ln ACF where ACF > e⁻²");
    row(
        "ACF minimum",
        c.acf_minimum,
        f64::NAN,
        "1",
        &format!("at t = {:.1}; an exponential stays ≥ 0", c.acf_minimum_lag),
    );
    row("independent samples", c.independent_samples, f64::NAN, "1", "production / (2 h/k)");
    let _ = writeln!(
        m,
        "\nGaussian: **{}** (|kurtosis z| = {:.2} < 3 and both KS p > 0.001).\n\nTransient: warm-up {}, MSER-5 end {}, analysed from t = {} ({} snapshots, {} series rows; {} snapshots discarded).\n",
        if c.gaussian { "yes" } else { "no" },
        c.kurtosis_z.abs(),
        s.warmup,
        s.detected_transient_end,
        s.analysed_from,
        s.analysed_snapshots,
        s.analysed_series_rows,
        s.discarded_snapshots
    );
    if an.warnings.is_empty() {
        m.push_str("No warnings.\n");
    } else {
        m.push_str("## Warnings\n\n");
        for w in &an.warnings {
            let _ = writeln!(m, "- {w}");
        }
    }
    m
}

fn black() -> plotters::style::RGBColor {
    plotters::style::RGBColor(0, 0, 0)
}
