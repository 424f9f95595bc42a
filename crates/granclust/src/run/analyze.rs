//! The steady-state analysis of a finished run directory and the files it writes:
//! `profile.csv`, `com_pdf.csv`, `com_acf.csv` (typed rows), `analysis.md`, the figures, and
//! the analysis recorded in `summary.json`.

use crate::error::Result;
use crate::io::{atomic, table};
use crate::observe::analysis::{self, Analysis};
use crate::record::RunDir;
use serde::{Deserialize, Serialize};
use std::fmt::Write;
use std::path::Path;

/// Radial bins of the density profile unless asked otherwise.
pub const DEFAULT_PROFILE_BINS: usize = 50;

/// One row of `profile.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ProfileRow {
    /// Inner edge r/R.
    #[serde(rename = "r_lo_over_R")]
    pub r_lo_over_r: f64,
    /// Outer edge r/R.
    #[serde(rename = "r_hi_over_R")]
    pub r_hi_over_r: f64,
    /// Bin centre r/R.
    #[serde(rename = "r_mid_over_R")]
    pub r_mid_over_r: f64,
    /// n/n_c about the box centre.
    pub n_over_nc_box: f64,
    /// Its error.
    pub n_over_nc_box_error: f64,
    /// n/n_c about the instantaneous centre of mass.
    pub n_over_nc_com: f64,
    /// Its error.
    pub n_over_nc_com_error: f64,
    /// T/T0 about the box centre.
    #[serde(rename = "T_over_T0")]
    pub t_over_t0: f64,
    /// Its error.
    #[serde(rename = "T_over_T0_error")]
    pub t_over_t0_error: f64,
}

/// One row of `hexatic.csv`: ⟨|ψ₆|⟩ in annuli (docs/guide.md, "Hexatic order").
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct HexaticRow {
    /// Inner edge r/R.
    #[serde(rename = "r_lo_over_R")]
    pub r_lo_over_r: f64,
    /// Outer edge r/R.
    #[serde(rename = "r_hi_over_R")]
    pub r_hi_over_r: f64,
    /// Bin centre r/R.
    #[serde(rename = "r_mid_over_R")]
    pub r_mid_over_r: f64,
    /// ⟨|ψ₆|⟩ about the box centre.
    pub abs_psi6_box: f64,
    /// Its error.
    pub abs_psi6_box_error: f64,
    /// ⟨|ψ₆|⟩ about the instantaneous centre of mass.
    pub abs_psi6_com: f64,
    /// Its error.
    pub abs_psi6_com_error: f64,
}

/// One row of `hexatic_series.csv`: the order of one analysed snapshot.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct HexaticSeriesRow {
    /// Simulated time.
    pub time: f64,
    /// ⟨|ψ₆|⟩ over all disks.
    pub mean_abs_psi6: f64,
    /// Fraction of disks with |ψ₆| ≥ the crystalline threshold.
    pub crystalline_fraction: f64,
    /// Disks in the largest crystal.
    pub largest_crystal: u64,
}

/// The rows of `hexatic.csv` and `hexatic_series.csv` (empty without an order analysis).
pub fn hexatic_rows(an: &Analysis) -> (Vec<HexaticRow>, Vec<HexaticSeriesRow>) {
    let Some(h) = &an.hexatic else { return (vec![], vec![]) };
    let profile = h
        .profile
        .iter()
        .map(|b| HexaticRow {
            r_lo_over_r: b.r_lo,
            r_hi_over_r: b.r_hi,
            r_mid_over_r: 0.5 * (b.r_lo + b.r_hi),
            abs_psi6_box: b.abs_psi6_box,
            abs_psi6_box_error: b.abs_psi6_box_error,
            abs_psi6_com: b.abs_psi6_com,
            abs_psi6_com_error: b.abs_psi6_com_error,
        })
        .collect();
    let series = h
        .series
        .iter()
        .map(|r| HexaticSeriesRow {
            time: r[0],
            mean_abs_psi6: r[1],
            crystalline_fraction: r[2],
            largest_crystal: r[3] as u64,
        })
        .collect();
    (profile, series)
}

/// One row of `com_pdf.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ComPdfRow {
    /// Inner edge r_m/R.
    #[serde(rename = "r_lo_over_R")]
    pub r_lo_over_r: f64,
    /// Outer edge r_m/R.
    #[serde(rename = "r_hi_over_R")]
    pub r_hi_over_r: f64,
    /// Bin centre r_m/R.
    #[serde(rename = "r_mid_over_R")]
    pub r_mid_over_r: f64,
    /// Mean of (r_m/R)² over the bin's area, ½(r_lo² + r_hi²).
    #[serde(rename = "r_mid_over_R_squared")]
    pub r_mid_over_r_squared: f64,
    /// Samples in the bin.
    pub count: u64,
    /// P(r_m) in units of 1/R².
    pub pdf: f64,
    /// Its error.
    pub pdf_error: f64,
    /// The Gaussian exp(−r²/σ²)/(πσ²) at the bin's mean r².
    pub gaussian_pdf: f64,
}

/// One row of `com_acf.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct ComAcfRow {
    /// Lag time.
    pub lag_time: f64,
    /// ρ(t) = ⟨r_m(t)·r_m(0)⟩/⟨r_m²⟩.
    pub acf: f64,
    /// exp(−t/(h/k)).
    pub exponential_fit: f64,
}

/// The rows of `profile.csv`.
pub fn profile_rows(an: &Analysis) -> Vec<ProfileRow> {
    an.profile
        .iter()
        .map(|b| ProfileRow {
            r_lo_over_r: b.r_lo,
            r_hi_over_r: b.r_hi,
            r_mid_over_r: 0.5 * (b.r_lo + b.r_hi),
            n_over_nc_box: b.density_box.value,
            n_over_nc_box_error: b.density_box.error,
            n_over_nc_com: b.density_com.value,
            n_over_nc_com_error: b.density_com.error,
            t_over_t0: b.temperature,
            t_over_t0_error: b.temperature_error,
        })
        .collect()
}

/// The rows of `com_pdf.csv`.
pub fn com_pdf_rows(an: &Analysis) -> Vec<ComPdfRow> {
    let s2 = an.com.sigma2_over_r2.value;
    an.com
        .pdf
        .iter()
        .map(|b| {
            let u = 0.5 * (b.r_lo * b.r_lo + b.r_hi * b.r_hi);
            ComPdfRow {
                r_lo_over_r: b.r_lo,
                r_hi_over_r: b.r_hi,
                r_mid_over_r: 0.5 * (b.r_lo + b.r_hi),
                r_mid_over_r_squared: u,
                count: b.count,
                pdf: b.pdf,
                pdf_error: b.pdf_error,
                gaussian_pdf: (-u / s2).exp() / (std::f64::consts::PI * s2),
            }
        })
        .collect()
}

/// The rows of `com_acf.csv`.
pub fn com_acf_rows(an: &Analysis) -> Vec<ComAcfRow> {
    an.com
        .acf
        .iter()
        .enumerate()
        .map(|(k, r)| {
            let t = k as f64 * an.com.sample_interval;
            ComAcfRow { lag_time: t, acf: *r, exponential_fit: (-t / an.com.relaxation_time).exp() }
        })
        .collect()
}

/// How to look at a run another process is still writing.
fn live_hint(dir: &Path) -> String {
    format!(", or look at what it has written so far with `granclust analyze --live {}`", dir.display())
}

/// The analysis of a loaded run directory (a dropped partial frame noted among its warnings).
fn analyse_loaded(data: &RunDir, bins: usize) -> Result<Analysis> {
    let mut an = analysis::analyse(&data.input(bins, f64::INFINITY))?;
    if data.truncated {
        an.warnings.push("snapshots.bin ended inside a frame (an interrupted writer); that frame was dropped".into());
    }
    Ok(an)
}

/// Analyses a finished run directory without writing anything into it (a comparison reads
/// the runs it compares; they may belong to someone else or sit on a read-only disk).
pub fn analyze_read_only(dir: &Path, bins: usize) -> Result<Analysis> {
    crate::io::lock::refuse_in_progress(dir, &live_hint(dir))?;
    analyse_loaded(&RunDir::load(dir)?, bins)
}

/// Analyses a finished run directory, writes the analysis outputs into it and records the
/// analysis in its `summary.json`.
pub fn analyze_and_record(dir: &Path, bins: usize) -> Result<Analysis> {
    let _lock = crate::io::lock::lock_existing(dir, "analyze", &live_hint(dir))?;
    let data = RunDir::load(dir)?;
    let an = analyse_loaded(&data, bins)?;
    table::write(&dir.join("profile.csv"), &profile_rows(&an))?;
    table::write(&dir.join("com_pdf.csv"), &com_pdf_rows(&an))?;
    table::write(&dir.join("com_acf.csv"), &com_acf_rows(&an))?;
    let (order, order_series) = hexatic_rows(&an);
    table::write(&dir.join("hexatic.csv"), &order)?;
    table::write(&dir.join("hexatic_series.csv"), &order_series)?;
    atomic::write(&dir.join("analysis.md"), markdown(&an).as_bytes())?;
    let last = &data.frames[data.frames.len() - 1].0;
    super::figures::draw(dir, &an, last, &data)?;
    let mut summary = data.summary;
    summary.set_analysis(&an);
    summary.write(dir)?;
    crate::record::readme::write_run_readme(dir, &summary)?;
    Ok(an)
}

/// A table cell: the number, or "—" where there is none (an error that was not estimated).
fn cell(v: f64, digits: usize) -> String {
    if v.is_finite() { format!("{v:.digits$}") } else { "—".into() }
}

/// The reliability cell of `analysis.md`: "yes", or "no" with the production that would do.
fn reliability(an: &Analysis, key: &str) -> String {
    match an.estimates.get(key) {
        None => "—".into(),
        Some(r) if r.reliable => "yes".into(),
        Some(r) => match r.production_needed {
            Some(t) => format!("no: run ≥ {t:.0}"),
            None => "no".into(),
        },
    }
}

/// A row of `analysis.md`'s table: quantity, its `estimates` key (empty: no reliability
/// verdict), value, error, unit, note.
type TableRow = (&'static str, &'static str, f64, f64, &'static str, String);

/// The rows of `analysis.md`'s table.
fn table_rows(an: &Analysis) -> Vec<TableRow> {
    let c = &an.com;
    let time = "d·√(m/T0)";
    let mut rows = vec![
        (
            "n_max / n_c (box frame)",
            "n_max_over_nc",
            an.n_max_over_nc,
            an.n_max_over_nc_error,
            "1",
            "peak bin of the profile about the centre".into(),
        ),
        (
            "n_max / n_c (centre-of-mass frame)",
            "n_max_over_nc_com",
            an.n_max_over_nc_com_frame,
            an.n_max_over_nc_com_frame_error,
            "1",
            String::new(),
        ),
        (
            "cluster radius / R",
            "",
            an.cluster_radius_over_r.unwrap_or(f64::NAN),
            f64::NAN,
            "1",
            "where n falls to n_max/2".into(),
        ),
        (
            "mean T / T0",
            "mean_temperature_over_T0",
            an.mean_temperature_over_t0,
            an.mean_temperature_over_t0_error,
            "1",
            "all disks".into(),
        ),
        ("core T / T0", "", an.core_temperature_over_t0, f64::NAN, "1", "innermost bin".into()),
        (
            "energy input rate",
            "energy_input_rate",
            an.energy_input_rate,
            an.energy_input_rate_error,
            "T0 per time unit",
            "by the wall".into(),
        ),
        ("σ / R", "sigma_over_R", c.sigma_over_r, c.sigma_over_r_error, "1", "√⟨r_m²⟩, block error".into()),
        (
            "σ / R from ln P slope",
            "sigma_over_R_from_slope",
            c.sigma_over_r_from_slope,
            c.sigma_over_r_from_slope_error,
            "1",
            "Gaussian fit".into(),
        ),
        ("kurtosis ⟨r⁴⟩/⟨r²⟩²", "kurtosis", c.kurtosis, c.kurtosis_error, "1", "Gaussian: 2".into()),
        ("KS p-value, x", "", c.ks_p_x, f64::NAN, "1", "vs Normal, effective n".into()),
        ("KS p-value, y", "", c.ks_p_y, f64::NAN, "1", String::new()),
        (
            "relaxation time h/k",
            "relaxation_time",
            c.relaxation_time,
            c.relaxation_time_error,
            time,
            "e-folding time of the ACF of r_m".into(),
        ),
        (
            "h/k, integrated ACF",
            "relaxation_time_integrated",
            c.relaxation_time_integrated,
            c.relaxation_time_integrated_error,
            time,
            "Sokal window".into(),
        ),
        (
            "h/k, exponential fit",
            "relaxation_time_fit",
            c.relaxation_time_fit,
            c.relaxation_time_fit_error,
            time,
            "weighted fit of ln ACF where ACF > 1/e".into(),
        ),
        (
            "ACF minimum",
            "",
            c.acf_minimum,
            f64::NAN,
            "1",
            format!("at t = {:.1}; an exponential stays ≥ 0", c.acf_minimum_lag),
        ),
        ("independent samples", "", c.independent_samples, f64::NAN, "1", "production / (2 h/k)".into()),
    ];
    if let Some(h) = &an.hexatic {
        let cut = format!("neighbours closer than {} d", h.neighbour_cutoff_over_d);
        let core = format!("within {} d of the centre of mass", crate::observe::hexatic::CORE_RADIUS_OVER_D);
        let crystal = format!("\\|ψ6\\| ≥ {}", h.crystalline_abs_psi6);
        rows.extend([
            ("⟨\\|ψ6\\|⟩, all disks", "mean_abs_psi6", h.mean_abs_psi6.value, h.mean_abs_psi6.error, "1", cut),
            ("⟨\\|ψ6\\|⟩ in the core", "core_abs_psi6", h.core_abs_psi6.value, h.core_abs_psi6.error, "1", core),
            (
                "crystalline fraction",
                "crystalline_fraction",
                h.crystalline_fraction.value,
                h.crystalline_fraction.error,
                "1",
                crystal,
            ),
            (
                "largest crystal",
                "largest_crystal",
                h.largest_crystal.value,
                h.largest_crystal.error,
                "disks",
                "crystalline disks joined by neighbour bonds".into(),
            ),
        ]);
    }
    rows
}

/// `analysis.md`: the table a person reads.
pub fn markdown(an: &Analysis) -> String {
    let c = &an.com;
    let s = &an.steady_state;
    let mut m = String::from(
        "# Steady-state analysis\n\nUnits: lengths in d and R, times in d·√(m/T0), temperatures in T0; \
         n_c = 2/(√3 d²) is the density of hexagonal close packing. \"Reliable\": the error bar covers \
         (its coverage over independent seeds is within 0.8–1.25 for runs this long relative to h/k; \
         docs/validation/coverage.md); otherwise the production time that would make it so.\n\n\
         | quantity | value | error | unit | reliable | note |\n| --- | --- | --- | --- | --- | --- |\n",
    );
    for (q, key, v, e, unit, note) in table_rows(an) {
        let rel = if key.is_empty() { "—".to_string() } else { reliability(an, key) };
        let _ = writeln!(m, "| {q} | {} | {} | {unit} | {rel} | {note} |", cell(v, 6), cell(e, 6));
    }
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
