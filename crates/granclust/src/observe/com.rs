//! The centre of mass r_m(t) of the whole system: its radial PDF, σ² = ⟨r_m²⟩, Gaussianity,
//! and the Langevin relaxation time h/k from the autocorrelation ⟨r_m(t)·r_m(0)⟩
//! (docs/physics.md §2).

use super::stats::{Estimate, block_estimate, integrated_time, mean, sokal_window};

fn nan() -> f64 {
    f64::NAN
}

/// One bin of the radial PDF P(r_m), normalised so that 2π ∫ P r dr = 1.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PdfBin {
    /// Inner edge, r_m/R.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub r_lo: f64,
    /// Outer edge, r_m/R.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub r_hi: f64,
    /// Samples in the bin.
    pub count: u64,
    /// P(r_m) in units of 1/R².
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub pdf: f64,
    /// Its error (Poisson, inflated by √(2τ_int) of r_m² for correlated samples).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub pdf_error: f64,
}

/// Everything measured on the centre of mass.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ComStats {
    /// Samples used.
    pub samples: usize,
    /// Spacing of the samples in time.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub sample_interval: f64,
    /// σ²/R² = ⟨r_m²⟩/R² with block error.
    #[serde(rename = "sigma2_over_R2")]
    pub sigma2_over_r2: Estimate,
    /// σ/R.
    #[serde(rename = "sigma_over_R")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub sigma_over_r: f64,
    /// Its error.
    #[serde(rename = "sigma_over_R_error")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub sigma_over_r_error: f64,
    /// σ/R from the slope of ln P versus (r_m/R)² (a Gaussian is a straight line of slope −R²/σ²).
    #[serde(rename = "sigma_over_R_from_slope")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub sigma_over_r_from_slope: f64,
    /// Its error from the weighted least-squares fit.
    #[serde(rename = "sigma_over_R_from_slope_error")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub sigma_over_r_from_slope_error: f64,
    /// 2D kurtosis ⟨r_m⁴⟩/⟨r_m²⟩² (Gaussian: 2; uniform in a disk: 4/3).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub kurtosis: f64,
    /// Its error from 8 blocks.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub kurtosis_error: f64,
    /// (kurtosis − 2)/error.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub kurtosis_z: f64,
    /// Kolmogorov–Smirnov p-values of the x and y components against Normal(0, ⟨x²⟩), with
    /// the sample size reduced to the effective number of independent samples.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub ks_p_x: f64,
    /// See `ks_p_x`.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub ks_p_y: f64,
    /// |kurtosis_z| < 3 and both KS p-values > 0.001.
    pub gaussian: bool,
    /// Relaxation time h/k (time units): the e-folding time of ρ(t) = ⟨r_m(t)·r_m(0)⟩/⟨r_m²⟩,
    /// where ρ first falls to 1/e. For the overdamped Langevin picture, ρ = exp(−t k/h), this
    /// is h/k; unlike the integrated time it stays meaningful when ρ is not exponential.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub relaxation_time: f64,
    /// Its standard error: Bartlett's variance of ρ̂ at the crossing over the slope of ρ there.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub relaxation_time_error: f64,
    /// Integrated autocorrelation time ½Δt + Σ ρ_k Δt with Sokal's window (equal to h/k for
    /// an exponential ρ; smaller when ρ has negative lobes).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub relaxation_time_integrated: f64,
    /// Its Madras–Sokal standard error.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub relaxation_time_integrated_error: f64,
    /// h/k from a least-squares fit of ln ρ(t) over the lags where ρ > e^{-2}: a check on
    /// the exponential form.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub relaxation_time_fit: f64,
    /// Its error (Bartlett's covariance of the fitted ρ̂, delta method).
    #[serde(default = "nan", deserialize_with = "crate::io::json::nan_if_null")]
    pub relaxation_time_fit_error: f64,
    /// Smallest value of ρ over the lags computed (an exponential never goes below 0).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub acf_minimum: f64,
    /// Lag time of that minimum.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub acf_minimum_lag: f64,
    /// Production time over h/k: the number of independent looks at the cluster's position.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub independent_samples: f64,
    /// Γ/k = σ² (the Langevin noise strength over the stiffness), in units of R².
    #[serde(rename = "noise_over_stiffness_over_R2")]
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub noise_over_stiffness_over_r2: f64,
    /// The PDF.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub pdf: Vec<PdfBin>,
    /// Normalised autocorrelation ρ(t) at lags 0, Δt, … up to 5 h/k.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub acf: Vec<f64>,
}

/// Analyses a centre-of-mass series sampled every `dt`, in a circle of radius `radius`.
pub fn analyse(com: &[[f64; 2]], dt: f64, radius: f64, pdf_bins: usize) -> ComStats {
    let n = com.len();
    let r2: Vec<f64> = com.iter().map(|c| (c[0] * c[0] + c[1] * c[1]) / (radius * radius)).collect();
    let sigma2 = block_estimate(&r2);
    let sigma = sigma2.value.sqrt();
    let sigma_err = sigma2.error / (2.0 * sigma);
    let (kurt, kurt_err, kurt_z) = kurtosis(&r2);
    let xs: Vec<f64> = com.iter().map(|c| c[0]).collect();
    let ys: Vec<f64> = com.iter().map(|c| c[1]).collect();
    let rel = relaxation(&xs, &ys, dt);

    // KS on components, effective sample size n/(2τ) with τ the e-folding time in samples.
    let tau_samples = if rel.efold_time.is_finite() { (rel.efold_time / dt).max(0.5) } else { rel.tau };
    let neff = (n as f64 / (2.0 * tau_samples)).max(1.0);
    let sx = (mean(&xs.iter().map(|v| v * v).collect::<Vec<_>>())).sqrt();
    let sy = (mean(&ys.iter().map(|v| v * v).collect::<Vec<_>>())).sqrt();
    let ks_p_x = ks_pvalue(ks_statistic(&xs, sx), neff);
    let ks_p_y = ks_pvalue(ks_statistic(&ys, sy), neff);

    let pdf = radial_pdf(&r2, pdf_bins, sigma2.tau_int);
    let (s_fit, _) = slope_sigma(&pdf);
    // The fit's own least-squares error treats the samples as independent (it covered 2.75
    // times too little over seeds): a delete-one-block jackknife carries the correlation.
    let s_fit_err = jackknife(&r2, |rest| slope_sigma(&radial_pdf(rest, pdf_bins, 1.0)).0);
    let production = n as f64 * dt;
    ComStats {
        samples: n,
        sample_interval: dt,
        sigma2_over_r2: sigma2,
        sigma_over_r: sigma,
        sigma_over_r_error: sigma_err,
        sigma_over_r_from_slope: s_fit,
        sigma_over_r_from_slope_error: s_fit_err,
        kurtosis: kurt,
        kurtosis_error: kurt_err,
        kurtosis_z: kurt_z,
        ks_p_x,
        ks_p_y,
        gaussian: kurt_z.abs() < 3.0 && ks_p_x > 1e-3 && ks_p_y > 1e-3,
        relaxation_time: rel.efold_time,
        relaxation_time_error: rel.efold_time_error,
        relaxation_time_integrated: rel.tau * dt,
        relaxation_time_integrated_error: rel.tau_error * dt,
        relaxation_time_fit: rel.fit_time,
        relaxation_time_fit_error: rel.fit_time_error,
        acf_minimum: rel.acf_minimum,
        acf_minimum_lag: rel.acf_minimum_lag as f64 * dt,
        independent_samples: production / (2.0 * tau_samples * dt),
        noise_over_stiffness_over_r2: sigma2.value,
        pdf,
        acf: rel.acf,
    }
}

/// The 2D kurtosis ⟨r⁴⟩/⟨r²⟩² of r² = (r_m/R)² samples, its error by a delete-one-block
/// jackknife (a ratio of means: per-block ratios are biased and heavy-tailed, and their spread
/// covered 1.4 times too little over seeds), and (kurtosis − 2)/error.
fn kurtosis(r2: &[f64]) -> (f64, f64, f64) {
    let kurt_of = |x: &[f64]| mean(&x.iter().map(|v| v * v).collect::<Vec<f64>>()) / mean(x).powi(2);
    let kurt = kurt_of(r2);
    let kurt_err = jackknife(r2, kurt_of);
    (kurt, kurt_err, (kurt - 2.0) / kurt_err)
}

/// Blocks of the delete-one-block jackknife.
const JACKKNIFE_BLOCKS: usize = 8;

/// Delete-one-block jackknife standard error of a statistic of a correlated series
/// (Quenouille–Tukey; contiguous blocks, so correlation within a block is kept):
/// √((B − 1)/B Σ_b (θ_{−b} − θ̄)²) with θ_{−b} the statistic without block b. ∞ when the
/// series is too short for blocks.
fn jackknife(x: &[f64], stat: impl Fn(&[f64]) -> f64) -> f64 {
    let b = JACKKNIFE_BLOCKS;
    let len = x.len() / b;
    if len < 2 {
        return f64::INFINITY;
    }
    let thetas: Vec<f64> = (0..b)
        .map(|j| {
            let rest: Vec<f64> = x[..j * len].iter().chain(&x[(j + 1) * len..b * len]).copied().collect();
            stat(&rest)
        })
        .filter(|t| t.is_finite())
        .collect();
    if thetas.len() < b {
        return f64::INFINITY;
    }
    let m = mean(&thetas);
    ((b - 1) as f64 / b as f64 * thetas.iter().map(|t| (t - m).powi(2)).sum::<f64>()).sqrt()
}

/// The c of the finite-length correction 1 + cτ/T of the e-folding and fitted times' error
/// bars, calibrated on OU series (see `relaxation`).
pub const FINITE_LENGTH_FACTOR: f64 = 5.0;

/// What the autocorrelation of r_m gives.
struct Relaxation {
    /// ρ(t) at lags 0, Δt, …
    acf: Vec<f64>,
    /// Integrated time in samples (Sokal window) and its error.
    tau: f64,
    tau_error: f64,
    /// Fit of ln ρ, in time units, and its error.
    fit_time: f64,
    fit_time_error: f64,
    /// e-folding time in time units and its error.
    efold_time: f64,
    efold_time_error: f64,
    /// Smallest ρ and its lag (samples).
    acf_minimum: f64,
    acf_minimum_lag: usize,
}

/// Autocorrelation of the vector r_m about the box centre, its true mean by symmetry (removing
/// the sample mean instead biases ρ low by about 2τ/T, which shortened the e-folding time of
/// a run 10τ long by about a third), and the relaxation times it gives, with errors from
/// Bartlett's covariance of the sample ACF propagated to each estimator (delta method). The
/// x and y components are independent by isotropy: 2n samples.
fn relaxation(xs: &[f64], ys: &[f64], dt: f64) -> Relaxation {
    let n = xs.len();
    let (tx, _, wx) = integrated_time(xs);
    let (ty, _, wy) = integrated_time(ys);
    let max_lag = (((tx + ty) * 0.5 * 5.0).ceil() as usize).max(wx.max(wy)).min(n.saturating_sub(2)).max(1);
    // Lags up to 5 τ_int: where ρ has not fallen to 1/e by then (a few per cent of runs only
    // 10 τ long), the e-folding time is reported as not measured (NaN, unreliable) rather than
    // read off a late, noise-driven crossing.
    let acf = vector_acf(xs, ys, max_lag);
    let samples = (2 * n) as f64;
    let (tau, w) = sokal_window(acf.iter().skip(1).copied());
    // τ = 1/2 + Σ_{k ≤ W} ρ_k: its variance is the sum of Bartlett's covariances over the
    // window (lags in ≤ 24 groups, as for the fit).
    // (Bartlett's sum holds the window W fixed; W itself moves with the noise, which this
    // misses when a jump of W crosses a negative lobe of ρ: the coverage of the integrated time
    // is the least certain of the three, see docs/validation/coverage.md.)
    let tau_error = sum_error(&acf, &(1..=w.max(1)).map(|k| (k, 1.0)).collect::<Vec<_>>(), samples);
    let (fit_time, fit_time_error) = exp_fit(&acf, dt, samples);
    let (efold_time, efold_time_error) = match efold(&acf) {
        Some(k) => (k * dt, efold_error(&acf, k, samples) * dt),
        None => (f64::NAN, f64::NAN),
    };
    // Bartlett's formula is asymptotic: on OU series of known τ its delta-method bars for the
    // e-folding and fitted times cover 1.44/1.52 times too little at T/τ = 10, 1.21/1.29 at 30
    // and 1.00/1.01 at 100 (400 replicas each; docs/validation/coverage.md). The finite-length factor
    // 1 + 5τ/T brings both within 0.8–1.25 at every length (tested below). The integrated
    // time's Bartlett bar covers 1.11, 1.05, 1.21 uncorrected and is left as it is.
    let finite = |t: f64| 1.0 + FINITE_LENGTH_FACTOR * t / (n as f64 * dt);
    let efold_time_error = efold_time_error * finite(efold_time);
    let fit_time_error = fit_time_error * finite(fit_time);
    let (kmin, rmin) = acf.iter().enumerate().fold((0, 1.0), |a, (k, &r)| if r < a.1 { (k, r) } else { a });
    Relaxation {
        acf,
        tau,
        tau_error,
        fit_time,
        fit_time_error,
        efold_time,
        efold_time_error,
        acf_minimum: rmin,
        acf_minimum_lag: kmin,
    }
}

/// Error (in samples) of the e-folding lag k_e where ρ̂ crosses 1/e: δk = δρ̂(k_e)/|ρ'(k_e)|,
/// with var ρ̂ from Bartlett's formula and the slope from a central difference over ±k_e/10.
fn efold_error(acf: &[f64], ke: f64, samples: f64) -> f64 {
    let k = (ke.round() as usize).clamp(1, acf.len() - 1);
    let h = ((ke / 10.0).round() as usize).clamp(1, k);
    let hi = (k + h).min(acf.len() - 1);
    let slope = (acf[hi] - acf[k - h]) / (hi - (k - h)) as f64;
    let var = super::stats::bartlett_cov(acf, k, k) / samples;
    if slope < 0.0 { var.max(0.0).sqrt() / -slope } else { f64::INFINITY }
}

/// The radial PDF of r_m/R up to the largest sample, normalised by 2π∫P r dr = 1; Poisson
/// errors inflated by √(2 τ_int) for correlated samples.
fn radial_pdf(r2: &[f64], pdf_bins: usize, tau_int: f64) -> Vec<PdfBin> {
    let n = r2.len();
    let rm: Vec<f64> = r2.iter().map(|v| v.sqrt()).collect();
    let rmax = rm.iter().cloned().fold(0.0, f64::max) * (1.0 + 1e-9);
    let dr = if rmax > 0.0 { rmax / pdf_bins as f64 } else { 1.0 };
    let mut counts = vec![0u64; pdf_bins];
    for r in &rm {
        counts[((r / dr) as usize).min(pdf_bins - 1)] += 1;
    }
    let inflate = (2.0 * tau_int).sqrt();
    counts
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let (lo, hi) = (k as f64 * dr, (k + 1) as f64 * dr);
            let area = std::f64::consts::PI * (hi * hi - lo * lo);
            PdfBin {
                r_lo: lo,
                r_hi: hi,
                count: c,
                pdf: c as f64 / (n as f64 * area),
                pdf_error: (c as f64).sqrt() * inflate / (n as f64 * area),
            }
        })
        .collect()
}

/// Fractional lag where ρ first falls to 1/e (linear interpolation), if it does.
fn efold(acf: &[f64]) -> Option<f64> {
    let target = (-1f64).exp();
    (1..acf.len()).find(|&k| acf[k] <= target).map(|k| (k - 1) as f64 + (acf[k - 1] - target) / (acf[k - 1] - acf[k]))
}

/// ρ(k) = Σ_c C_c(k) / Σ_c C_c(0) over the two components.
fn vector_acf(xs: &[f64], ys: &[f64], max_lag: usize) -> Vec<f64> {
    let n = xs.len();
    let c = |k: usize| {
        let s: f64 = xs[..n - k].iter().zip(&xs[k..]).map(|(a, b)| a * b).sum::<f64>()
            + ys[..n - k].iter().zip(&ys[k..]).map(|(a, b)| a * b).sum::<f64>();
        s / (n - k) as f64
    };
    let c0 = c(0);
    (0..=max_lag.min(n.saturating_sub(1))).map(|k| if c0 > 0.0 { c(k) / c0 } else { 0.0 }).collect()
}

/// Weighted least-squares slope of ln ρ through the origin over the lags before ρ first
/// falls to 1/e: τ = −1/slope. The weights ρ² are the inverse variances of ln ρ̂ when the
/// noise of ρ̂ is about the same at every lag (Bartlett), so the noisy tail does not dominate.
/// Its error comes from Bartlett's covariance of those ρ̂ (the lags summed in ≤ 24 groups, each
/// represented by its middle lag), by the delta method.
fn exp_fit(acf: &[f64], dt: f64, samples: f64) -> (f64, f64) {
    let cut = (-1f64).exp();
    let last = acf.iter().skip(1).position(|&r| r <= cut).map_or(acf.len() - 1, |p| p);
    let lags: Vec<usize> = (1..=last).collect();
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for &k in &lags {
        let (t, w) = (k as f64 * dt, acf[k] * acf[k]);
        sxy += w * t * acf[k].ln();
        sxx += w * t * t;
    }
    if !(sxx > 0.0 && sxy < 0.0) {
        return (f64::NAN, f64::NAN);
    }
    let tau = -sxx / sxy;
    // τ = −D/S with D = Σ ρ² t², S = Σ ρ² t ln ρ: the full delta method, weights included,
    // ∂τ/∂ρ_k = [D t_k ρ_k (2 ln ρ_k + 1) − 2 ρ_k t_k² S] / S² (for an exact exponential this
    // reduces to τ² ρ_k t_k / D; for the flat-topped ACF of the cluster the weights' own
    // dependence on ρ matters).
    let (d, s) = (sxx, sxy);
    let weights: Vec<(usize, f64)> = lags
        .iter()
        .map(|&k| {
            let (t, r) = (k as f64 * dt, acf[k]);
            (k, (d * t * r * (2.0 * r.ln() + 1.0) - 2.0 * r * t * t * s) / (s * s))
        })
        .collect();
    (tau, sum_error(acf, &weights, samples))
}

/// The standard error of a linear combination Σ c_k ρ̂_k of sample autocorrelations, from
/// Bartlett's covariances; the lags are summed in at most 24 groups, each represented by its
/// middle lag (exact when the covariance varies slowly across a group).
fn sum_error(acf: &[f64], weights: &[(usize, f64)], samples: f64) -> f64 {
    let stride = weights.len().div_ceil(24).max(1);
    let groups: Vec<(usize, f64)> =
        weights.chunks(stride).map(|g| (g[g.len() / 2].0, g.iter().map(|w| w.1).sum::<f64>())).collect();
    let mut var = 0.0;
    for &(a, wa) in &groups {
        for &(b, wb) in &groups {
            var += wa * wb * super::stats::bartlett_cov(acf, a, b);
        }
    }
    (var / samples).max(0.0).sqrt()
}

/// σ/R from the weighted fit ln P = a − u/σ², u = (r_m/R)², over bins with ≥ 10 samples
/// (weights = counts, since var ln P ≈ 1/count).
fn slope_sigma(pdf: &[PdfBin]) -> (f64, f64) {
    let pts: Vec<(f64, f64, f64)> = pdf
        .iter()
        .filter(|b| b.count >= 10)
        .map(|b| (0.5 * (b.r_lo * b.r_lo + b.r_hi * b.r_hi), b.pdf.ln(), b.count as f64))
        .collect();
    if pts.len() < 3 {
        return (f64::NAN, f64::NAN);
    }
    let sw: f64 = pts.iter().map(|p| p.2).sum();
    let mu = pts.iter().map(|p| p.2 * p.0).sum::<f64>() / sw;
    let my = pts.iter().map(|p| p.2 * p.1).sum::<f64>() / sw;
    let sxx: f64 = pts.iter().map(|p| p.2 * (p.0 - mu).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| p.2 * (p.0 - mu) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let resid: f64 = pts.iter().map(|p| p.2 * (p.1 - my - slope * (p.0 - mu)).powi(2)).sum();
    let slope_err = (resid / (pts.len() - 2) as f64 / sxx).sqrt();
    if slope >= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let s = (-1.0 / slope).sqrt();
    (s, 0.5 * s * slope_err / slope.abs())
}

/// KS statistic of samples against Normal(0, s²).
fn ks_statistic(xs: &[f64], s: f64) -> f64 {
    ks_statistic_against(xs, |x| normal_cdf(x / s))
}

/// Kolmogorov–Smirnov statistic D = sup |F_n(x) − F(x)| of samples against a continuous CDF.
pub fn ks_statistic_against(xs: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let mut v: Vec<f64> = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    v.iter()
        .enumerate()
        .map(|(k, &x)| {
            let c = cdf(x);
            (c - k as f64 / n).abs().max(((k + 1) as f64 / n - c).abs())
        })
        .fold(0.0, f64::max)
}

/// Standard normal CDF Φ(z) (statrs, via its erfc).
pub fn normal_cdf(z: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    Normal::standard().cdf(z)
}

/// Asymptotic Kolmogorov p-value Q(√n D) with Stephens' small-sample correction
/// (Numerical Recipes §14.3): Q(λ) = 2 Σ (−1)^{j−1} exp(−2 j² λ²). Hand-written because the
/// sample size must be the effective number of independent samples (a correlated series),
/// which the KS implementations in crates do not take.
pub fn ks_pvalue(d: f64, n: f64) -> f64 {
    let sn = n.sqrt();
    let lambda = (sn + 0.12 + 0.11 / sn) * d;
    if lambda < 0.2 {
        return 1.0;
    }
    let mut q = 0.0;
    for j in 1..100 {
        let term = 2.0 * if j % 2 == 1 { 1.0 } else { -1.0 } * (-2.0 * (j * j) as f64 * lambda * lambda).exp();
        q += term;
        if term.abs() < 1e-12 {
            break;
        }
    }
    q.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, Normal};

    /// Ornstein–Uhlenbeck r_m with relaxation time τ and stationary ⟨r_m²⟩ = σ², sampled
    /// exactly: x_{k+1} = a x_k + √(1 − a²) (σ/√2) ξ, a = exp(−Δt/τ).
    fn ou(tau: f64, sigma: f64, dt: f64, n: usize, seed: u64) -> Vec<[f64; 2]> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let z = Normal::new(0.0, 1.0).unwrap();
        let a = (-dt / tau).exp();
        let s = sigma / 2f64.sqrt();
        let mut x = [z.sample(&mut rng) * s, z.sample(&mut rng) * s];
        (0..n)
            .map(|_| {
                x = [
                    a * x[0] + (1.0 - a * a).sqrt() * s * z.sample(&mut rng),
                    a * x[1] + (1.0 - a * a).sqrt() * s * z.sample(&mut rng),
                ];
                x
            })
            .collect()
    }

    #[test]
    fn gaussian_com_gives_sigma_and_passes() {
        let com = ou(5.0, 2.0, 1.0, 100_000, 1);
        let s = analyse(&com, 1.0, 100.0, 30);
        assert!(
            (s.sigma_over_r - 0.02).abs() < 3.0 * s.sigma_over_r_error,
            "{} ± {}",
            s.sigma_over_r,
            s.sigma_over_r_error
        );
        assert!((s.sigma_over_r_from_slope - 0.02).abs() < 3.0 * s.sigma_over_r_from_slope_error + 1e-4);
        assert!(s.gaussian, "kurtosis z {} ks {} {}", s.kurtosis_z, s.ks_p_x, s.ks_p_y);
        // PDF normalisation: Σ P · π (r_hi² − r_lo²) = 1.
        let norm: f64 = s.pdf.iter().map(|b| b.pdf * std::f64::consts::PI * (b.r_hi * b.r_hi - b.r_lo * b.r_lo)).sum();
        assert!((norm - 1.0).abs() < 1e-12);
    }

    #[test]
    fn uniform_com_fails_gaussianity() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let com: Vec<[f64; 2]> = (0..20_000)
            .map(|_| {
                loop {
                    let p = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
                    if p[0] * p[0] + p[1] * p[1] < 1.0 {
                        break p;
                    }
                }
            })
            .collect();
        let s = analyse(&com, 1.0, 10.0, 20);
        assert!((s.kurtosis - 4.0 / 3.0).abs() < 0.05, "kurtosis {}", s.kurtosis);
        assert!(!s.gaussian);
    }

    /// The relaxation time of an OU series comes back within its error bar (3σ), for two
    /// sampling ratios, and the exponential fit agrees.
    #[test]
    fn ou_relaxation_time_is_recovered() {
        for (tau, dt, seed) in [(20.0, 1.0, 3), (5.0, 0.5, 5)] {
            let com = ou(tau, 1.0, dt, 200_000, seed);
            let s = analyse(&com, dt, 10.0, 20);
            assert!(
                (s.relaxation_time - tau).abs() < 3.0 * s.relaxation_time_error,
                "{} ± {} vs {tau}",
                s.relaxation_time,
                s.relaxation_time_error
            );
            assert!((s.relaxation_time_fit / tau - 1.0).abs() < 0.1, "fit {}", s.relaxation_time_fit);
            assert!(s.relaxation_time_error / tau < 0.1);
        }
    }

    /// The relaxation-time estimators on 2D OU series of known τ = 20 at T/τ = 10, 30, 100
    /// (400 replicas each): their bias, and the coverage of their error bars (the spread over
    /// replicas over the mean reported error) within 0.8–1.25 where the runs call the bars
    /// reliable (T ≥ 30 τ; shorter runs may err on the safe side). With 400 replicas the
    /// coverage's own sampling error is about 4 %.
    #[test]
    fn relaxation_times_have_small_bias_and_error_bars_that_cover() {
        let tau = 20.0;
        for (ratio, max_bias) in [(10.0, 0.15), (30.0, 0.08), (100.0, 0.05)] {
            let n = (ratio * tau) as usize;
            let mut est: [Vec<f64>; 3] = [vec![], vec![], vec![]];
            let mut err: [Vec<f64>; 3] = [vec![], vec![], vec![]];
            for r in 0..400 {
                let s = analyse(&ou(tau, 1.0, 1.0, n, 1000 + r), 1.0, 10.0, 20);
                for (k, (v, e)) in [
                    (s.relaxation_time, s.relaxation_time_error),
                    (s.relaxation_time_fit, s.relaxation_time_fit_error),
                    (s.relaxation_time_integrated, s.relaxation_time_integrated_error),
                ]
                .into_iter()
                .enumerate()
                {
                    if v.is_finite() && e.is_finite() {
                        est[k].push(v);
                        err[k].push(e);
                    }
                }
            }
            for (k, name) in ["e-folding", "fit", "integrated"].into_iter().enumerate() {
                let (v, e) = (&est[k], &err[k]);
                // At T/τ = 10 a few per cent of runs see no 1/e crossing within 5 τ_int.
                assert!(v.len() >= 370, "{name} at T/tau = {ratio}: only {} finite", v.len());
                let m = mean(v);
                let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
                let (bias, coverage) = (m / tau - 1.0, sd / mean(e));
                println!("T/tau = {ratio}: {name}: bias {:+.1} %, coverage {coverage:.2}", 100.0 * bias);
                assert!(bias.abs() < max_bias, "{name} at T/tau = {ratio}: bias {bias:+.3}");
                // Below the production a reliable bar needs (30 h/k), bars may be conservative.
                let lowest = if ratio < super::super::analysis::RELAXATION_MIN_T_OVER_TAU { 0.5 } else { 0.8 };
                assert!((lowest..=1.25).contains(&coverage), "{name} at T/tau = {ratio}: coverage {coverage:.2}");
            }
        }
    }
}
