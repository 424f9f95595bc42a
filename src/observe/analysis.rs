//! Steady-state analysis of a trajectory given as plain times, positions and velocities (so
//! that native and LAMMPS runs go through the same code): transient detection, profiles,
//! n_max, cluster radius, centre-of-mass statistics, verdicts on run length.

use super::com::{self, ComStats};
use super::profile::{self, Bin};
use super::stats::mser5;
use crate::error::AnalysisError;

/// What the analysis is given.
pub struct Input<'a> {
    /// Circle radius R.
    pub radius: f64,
    /// Disk diameter.
    pub diameter: f64,
    /// Disk mass.
    pub mass: f64,
    /// Temperature unit T0 (the thermal wall's, else the initial temperature).
    pub t0: f64,
    /// The user's warm-up time.
    pub warmup: f64,
    /// Snapshot times.
    pub frame_times: &'a [f64],
    /// Snapshot positions and velocities.
    pub frames: &'a [crate::edmd::State],
    /// Time-series times (equally spaced).
    pub series_times: &'a [f64],
    /// Centre of mass at those times.
    pub series_com: &'a [[f64; 2]],
    /// Kinetic energy at those times.
    pub series_ke: &'a [f64],
    /// Radial bins of the profile.
    pub profile_bins: usize,
}

/// How the transient was handled.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SteadyState {
    /// The user's warm-up.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub warmup: f64,
    /// Where MSER-5 on the kinetic energy and on r_m² puts the end of the transient.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub detected_transient_end: f64,
    /// Analysis starts here: the later of the two.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub analysed_from: f64,
    /// Snapshots discarded before it.
    pub discarded_snapshots: usize,
    /// Snapshots analysed.
    pub analysed_snapshots: usize,
    /// Time-series rows analysed.
    pub analysed_series_rows: usize,
    /// Whether the user's warm-up covered the detected transient.
    pub warmup_sufficient: bool,
}

/// The analysis result.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Analysis {
    /// Transient handling.
    pub steady_state: SteadyState,
    /// Peak of the box-frame profile, n_max/n_c.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub n_max_over_nc: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub n_max_over_nc_error: f64,
    /// Peak of the centre-of-mass-frame profile.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub n_max_over_nc_com_frame: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub n_max_over_nc_com_frame_error: f64,
    /// Where the box-frame profile falls to half its peak, r/R (null if it never does).
    #[serde(rename = "cluster_radius_over_R")]
    pub cluster_radius_over_r: Option<f64>,
    /// Mean temperature of all disks over T0.
    #[serde(rename = "mean_temperature_over_T0")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub mean_temperature_over_t0: f64,
    /// Temperature of the innermost occupied bin over T0.
    #[serde(rename = "core_temperature_over_T0")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub core_temperature_over_t0: f64,
    /// Centre-of-mass statistics.
    pub com: ComStats,
    /// The profile.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub profile: Vec<Bin>,
    /// Plain-language warnings (run too short, warm-up too short, unreliable errors).
    pub warnings: Vec<String>,
}

/// Analyses a trajectory.
pub fn analyse(inp: &Input) -> Result<Analysis, AnalysisError> {
    if inp.series_times.len() < 20 {
        return Err(AnalysisError::TooShort(format!(
            "the time series has {} rows; at least 20 are needed",
            inp.series_times.len()
        )));
    }
    // Transient: MSER-5 on KE and on r_m², the later of the two.
    let r2: Vec<f64> = inp.series_com.iter().map(|c| c[0] * c[0] + c[1] * c[1]).collect();
    let d = mser5(inp.series_ke).max(mser5(&r2));
    let detected = inp.series_times[d.min(inp.series_times.len() - 1)];
    let from = detected.max(inp.warmup);
    let mut warnings = vec![];
    if detected > inp.warmup {
        warnings.push(format!(
            "warm-up too short: MSER-5 finds the transient ends at t = {detected} > run.warmup = {}; analysed from t = {detected}",
            inp.warmup
        ));
    }
    let s0 = inp.series_times.partition_point(|&t| t < from);
    let com_series = &inp.series_com[s0..];
    if com_series.len() < 20 {
        return Err(AnalysisError::TooShort(format!(
            "only {} time-series rows after the transient (t >= {from}); make run.production longer",
            com_series.len()
        )));
    }
    let dt = inp.series_times[1] - inp.series_times[0];
    let com = com::analyse(com_series, dt, inp.radius, 30);

    let f0 = inp.frame_times.partition_point(|&t| t < from);
    let frames: Vec<super::StateRef> = inp.frames[f0..].iter().map(|(x, v)| (x.as_slice(), v.as_slice())).collect();
    if frames.len() < 10 {
        return Err(AnalysisError::TooShort(format!(
            "only {} snapshots after the transient (t >= {from}); at least 10 are needed (lengthen run.production or shorten run.snapshot_interval)",
            frames.len()
        )));
    }
    let prof = profile::radial_profile(&frames, inp.radius, inp.diameter, inp.mass, inp.t0, inp.profile_bins);
    let (_, peak) = profile::peak(&prof, false);
    let (_, peak_com) = profile::peak(&prof, true);
    let ke_all: f64 =
        frames.iter().map(|(_, v)| v.iter().map(|u| 0.5 * inp.mass * (u[0] * u[0] + u[1] * u[1])).sum::<f64>()).sum();
    let n_all: usize = frames.iter().map(|(x, _)| x.len()).sum();
    let core_t = prof.iter().find(|b| b.temperature.is_finite()).map_or(f64::NAN, |b| b.temperature);

    if com.independent_samples < 20.0 {
        warnings.push(format!(
            "run too short for sigma: only {:.1} independent samples of the centre of mass (production / 2 h/k); sigma/R = {:.4} ± {:.4} is a rough guide — run at least {:.0} time units for 20",
            com.independent_samples,
            com.sigma_over_r,
            com.sigma_over_r_error,
            40.0 * com.relaxation_time
        ));
    }
    if !com.sigma2_over_r2.reliable {
        warnings.push("the error bar of sigma^2 rests on fewer than 8 blocks of 10 correlation times".into());
    }
    if !peak.reliable {
        warnings.push("the error bar of n_max rests on fewer than 8 blocks of 10 correlation times".into());
    }
    Ok(Analysis {
        steady_state: SteadyState {
            warmup: inp.warmup,
            detected_transient_end: detected,
            analysed_from: from,
            discarded_snapshots: f0,
            analysed_snapshots: frames.len(),
            analysed_series_rows: com_series.len(),
            warmup_sufficient: detected <= inp.warmup,
        },
        n_max_over_nc: peak.value,
        n_max_over_nc_error: peak.error,
        n_max_over_nc_com_frame: peak_com.value,
        n_max_over_nc_com_frame_error: peak_com.error,
        cluster_radius_over_r: profile::half_density_radius(&prof),
        mean_temperature_over_t0: ke_all / n_all.max(1) as f64 / inp.t0,
        core_temperature_over_t0: core_t,
        com,
        profile: prof,
        warnings,
    })
}
