//! Steady-state analysis of a trajectory given as plain times, positions and velocities (so
//! that native and LAMMPS runs go through the same code): transient detection, profiles,
//! n_max, cluster radius, centre-of-mass statistics, verdicts on run length.

use super::com::{self, ComStats};
use super::profile::{self, Bin};
use super::stats::{block_estimate_min, mser5};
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
    /// Cumulative energy injected by the wall (or thermostat) at those times (empty: unknown).
    pub series_injected: &'a [f64],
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
    /// Mean temperature of all disks over T0 (from the kinetic energy of the time series).
    #[serde(rename = "mean_temperature_over_T0")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub mean_temperature_over_t0: f64,
    /// Temperature of the innermost occupied bin over T0.
    #[serde(rename = "core_temperature_over_T0")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub core_temperature_over_t0: f64,
    /// Its block error.
    #[serde(
        rename = "mean_temperature_over_T0_error",
        default = "nan",
        deserialize_with = "crate::io::json::nan_if_null"
    )]
    pub mean_temperature_over_t0_error: f64,
    /// Mean power the wall (or thermostat) injects, in T0 per time unit (NaN when unknown).
    #[serde(default = "nan", deserialize_with = "crate::io::json::nan_if_null")]
    pub energy_input_rate: f64,
    /// Its block error.
    #[serde(default = "nan", deserialize_with = "crate::io::json::nan_if_null")]
    pub energy_input_rate_error: f64,
    /// Centre-of-mass statistics.
    pub com: ComStats,
    /// The profile.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub profile: Vec<Bin>,
    /// The hexatic order ψ₆: summaries, its radial profile and its series over the analysed
    /// frames (absent from analyses written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hexatic: Option<super::hexatic::Hexatic>,
    /// Every reported estimate with its error bar and whether the bar can be trusted at this
    /// run length (see [`Reported`]).
    #[serde(default)]
    pub estimates: std::collections::BTreeMap<String, Reported>,
    /// Plain-language warnings (run too short, warm-up too short, unreliable errors).
    pub warnings: Vec<String>,
}

fn nan() -> f64 {
    f64::NAN
}

/// A reported estimate: value, standard error, and whether that error is trustworthy at this
/// run length (its coverage over seeds was measured in 0.8–1.25 for runs like this one; see
/// docs/validation/coverage.md), with the production time that would make it so when it is not.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Reported {
    /// The estimate.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub value: f64,
    /// Its standard error.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub error: f64,
    /// Whether the error bar can be trusted.
    pub reliable: bool,
    /// When not: the production time (in d·√(m/T0)) that would make it reliable, if known.
    pub production_needed: Option<f64>,
}

/// Where the transient ends: MSER-5 on the kinetic energy and on r_m², the later of the two;
/// (detected end, where the analysis starts, a warning when the warm-up was too short).
fn transient(inp: &Input) -> (f64, f64, Vec<String>) {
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
    (detected, from, warnings)
}

/// Warnings about σ's statistics: too few independent samples, too few blocks.
fn sigma_warnings(com: &ComStats) -> Vec<String> {
    let mut warnings = vec![];
    if com.independent_samples < 20.0 {
        // Without a measured h/k there is no length to name: the wandering did not decorrelate.
        let remedy = if com.relaxation_time.is_finite() {
            format!("run at least {:.0} time units for 20", 40.0 * com.relaxation_time)
        } else {
            "h/k could not be measured (the centre of mass did not decorrelate within the production): run many times longer".to_string()
        };
        warnings.push(format!(
            "run too short for sigma: only {:.1} independent samples of the centre of mass (production / 2 h/k); sigma/R = {:.4} ± {:.4} is a rough guide — {remedy}",
            com.independent_samples, com.sigma_over_r, com.sigma_over_r_error,
        ));
    }
    if !com.sigma2_over_r2.reliable {
        warnings.push("the error bar of sigma^2 rests on fewer than 8 blocks of 10 correlation times".into());
    }
    warnings
}

/// A warning for each headline estimate whose bar is unreliable, with the production needed.
fn reliability_warnings(e: &std::collections::BTreeMap<String, Reported>) -> Vec<String> {
    ["n_max_over_nc", "sigma_over_R", "relaxation_time"]
        .iter()
        .filter_map(|key| {
            let r = e.get(*key).filter(|r| !r.reliable)?;
            Some(match r.production_needed {
                Some(t) => format!(
                    "{key}: error bar not reliable at this run length; run at least {t:.0} time units of production"
                ),
                None => format!("{key}: error bar not reliable (too few blocks or no relaxation time measured)"),
            })
        })
        .collect()
}

/// Analyses a trajectory.
pub fn analyse(inp: &Input) -> Result<Analysis, AnalysisError> {
    if inp.series_times.len() < 20 {
        return Err(AnalysisError::TooShort(format!(
            "the time series has {} rows; at least 20 are needed",
            inp.series_times.len()
        )));
    }
    let (detected, from, mut warnings) = transient(inp);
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
    let mut prof = profile::radial_profile(&frames, inp.radius, inp.diameter, inp.mass, inp.t0, inp.profile_bins);
    // The bins' bars also need the production n_max needs (the same wandering moves them).
    let t_analysed = (com_series.len() - 1) as f64 * dt;
    let bins_long_enough = com.relaxation_time.is_finite() && t_analysed >= N_MAX_MIN_T_OVER_TAU * com.relaxation_time;
    for b in &mut prof {
        b.density_box.reliable &= bins_long_enough;
        b.density_com.reliable &= bins_long_enough;
    }
    let times = &inp.frame_times[f0..];
    let mut order = super::hexatic::analyse(times, &frames, inp.radius, inp.diameter, inp.profile_bins);
    // The order moves with the cluster's wandering and its core's slow restructuring, as n_max
    // does: its bars need the same production.
    for e in [
        &mut order.mean_abs_psi6,
        &mut order.core_abs_psi6,
        &mut order.crystalline_fraction,
        &mut order.largest_crystal,
    ] {
        e.reliable &= bins_long_enough;
    }
    let (_, peak) = profile::peak(&prof, false);
    let (_, peak_com) = profile::peak(&prof, true);
    let disks = frames[0].0.len().max(1) as f64;
    // Blocks at least the relaxation time of the wandering, the slowest mode of the cluster.
    let slow = if com.relaxation_time.is_finite() { (com.relaxation_time / dt).ceil() as usize } else { 1 };
    let temperature: Vec<f64> = inp.series_ke[s0..].iter().map(|k| k / disks / inp.t0).collect();
    let mean_t = block_estimate_min(&temperature, slow);
    let input_rate = (inp.series_injected.len() == inp.series_times.len()).then(|| {
        let inj = &inp.series_injected[s0..];
        block_estimate_min(&inj.windows(2).map(|e| (e[1] - e[0]) / dt / inp.t0).collect::<Vec<f64>>(), slow)
    });
    let core_t = prof.iter().find(|b| b.temperature.is_finite()).map_or(f64::NAN, |b| b.temperature);

    warnings.extend(sigma_warnings(&com));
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
        mean_temperature_over_t0: mean_t.value,
        mean_temperature_over_t0_error: mean_t.error,
        energy_input_rate: input_rate.map_or(f64::NAN, |e| e.value),
        energy_input_rate_error: input_rate.map_or(f64::NAN, |e| e.error),
        core_temperature_over_t0: core_t,
        estimates: {
            let mut e = estimates(&com, &peak, &peak_com, &mean_t, input_rate.as_ref(), t_analysed);
            warnings.extend(reliability_warnings(&e));
            let needs = com.relaxation_time.is_finite().then_some(N_MAX_MIN_T_OVER_TAU * com.relaxation_time);
            for (key, q) in [
                ("mean_abs_psi6", &order.mean_abs_psi6),
                ("core_abs_psi6", &order.core_abs_psi6),
                ("crystalline_fraction", &order.crystalline_fraction),
                ("largest_crystal", &order.largest_crystal),
            ] {
                let reliable = q.reliable && q.value.is_finite() && q.error.is_finite();
                let production_needed = if reliable { None } else { needs };
                e.insert(key.into(), Reported { value: q.value, error: q.error, reliable, production_needed });
            }
            e
        },
        com,
        profile: prof,
        hexatic: Some(order),
        warnings,
    })
}

/// Production a relaxation time needs, in units of itself, for its error bar to be trusted.
pub const RELAXATION_MIN_T_OVER_TAU: f64 = 30.0;
/// Production σ and its slope fit need, in relaxation times h/k (at N = 2761 near close
/// packing their bars covered 1.3–1.4 at 50 h/k and 1.1–1.2 at 95: a slower structural mode
/// of the core than the wandering; docs/validation/coverage.md).
pub const SIGMA_MIN_T_OVER_TAU: f64 = 80.0;
/// Production the kurtosis needs, in relaxation times h/k (1.3–1.5 at N = 2761 up to 95 h/k).
pub const KURTOSIS_MIN_T_OVER_TAU: f64 = 150.0;
/// Production n_max and the profile's bins need, in relaxation times h/k.
pub const N_MAX_MIN_T_OVER_TAU: f64 = 80.0;

/// The table of reported estimates with their reliability at this production time `t`: each
/// needs its block criteria (8 blocks of 10 correlation times of its own series) and, for
/// what the cluster's wandering moves, `t` of at least a multiple of the relaxation time h/k
/// (the constants above, from the coverage study in docs/validation/coverage.md).
fn estimates(
    com: &ComStats,
    peak: &super::stats::Estimate,
    peak_com: &super::stats::Estimate,
    mean_t: &super::stats::Estimate,
    input_rate: Option<&super::stats::Estimate>,
    t: f64,
) -> std::collections::BTreeMap<String, Reported> {
    let tau = com.relaxation_time;
    let needs = |k: f64| if tau.is_finite() { Some(k * tau) } else { None };
    let long_enough = |k: f64| tau.is_finite() && t >= k * tau;
    let entry = |value: f64, error: f64, ok: bool, k: Option<f64>| Reported {
        value,
        error,
        reliable: ok && value.is_finite() && error.is_finite(),
        production_needed: if ok { None } else { k.and_then(needs) },
    };
    let mut m = std::collections::BTreeMap::new();
    let k_rel = RELAXATION_MIN_T_OVER_TAU;
    for (name, v, e) in [
        ("relaxation_time", com.relaxation_time, com.relaxation_time_error),
        ("relaxation_time_integrated", com.relaxation_time_integrated, com.relaxation_time_integrated_error),
    ] {
        m.insert(name.to_string(), entry(v, e, long_enough(k_rel), Some(k_rel)));
    }
    // The fit's bar is conservative on the cluster's flat-topped, non-exponential ACF (it
    // covered 0.5–0.85 over seeds): a check of the exponential form, never called reliable.
    m.insert("relaxation_time_fit".into(), entry(com.relaxation_time_fit, com.relaxation_time_fit_error, false, None));
    let k_s = SIGMA_MIN_T_OVER_TAU;
    let sigma_ok = com.sigma2_over_r2.reliable && long_enough(k_s);
    m.insert("sigma_over_R".into(), entry(com.sigma_over_r, com.sigma_over_r_error, sigma_ok, Some(k_s)));
    m.insert(
        "sigma_over_R_from_slope".into(),
        entry(com.sigma_over_r_from_slope, com.sigma_over_r_from_slope_error, sigma_ok, Some(k_s)),
    );
    let k_k = KURTOSIS_MIN_T_OVER_TAU;
    let kurtosis_ok = com.sigma2_over_r2.reliable && long_enough(k_k);
    m.insert("kurtosis".into(), entry(com.kurtosis, com.kurtosis_error, kurtosis_ok, Some(k_k)));
    let k_n = N_MAX_MIN_T_OVER_TAU;
    m.insert("n_max_over_nc".into(), entry(peak.value, peak.error, peak.reliable && long_enough(k_n), Some(k_n)));
    m.insert(
        "n_max_over_nc_com".into(),
        entry(peak_com.value, peak_com.error, peak_com.reliable && long_enough(k_n), Some(k_n)),
    );
    m.insert("mean_temperature_over_T0".into(), entry(mean_t.value, mean_t.error, mean_t.reliable, None));
    if let Some(r) = input_rate {
        m.insert("energy_input_rate".into(), entry(r.value, r.error, r.reliable, None));
    }
    m
}
