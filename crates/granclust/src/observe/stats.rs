//! Statistics for correlated series: autocorrelation, integrated autocorrelation time with
//! Sokal's automatic window, block-averaged standard errors, MSER truncation of transients.

/// Mean of a slice (0 for an empty one).
pub fn mean(x: &[f64]) -> f64 {
    if x.is_empty() { 0.0 } else { x.iter().sum::<f64>() / x.len() as f64 }
}

/// Population variance.
pub fn variance(x: &[f64]) -> f64 {
    let m = mean(x);
    if x.is_empty() { 0.0 } else { x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64 }
}

/// Normalised autocorrelation ρ_k = C_k / C_0 for lags 0..max_lag (direct sum, O(n·max_lag)),
/// with C_k = (1/(n−k)) Σ (x_i − x̄)(x_{i+k} − x̄).
pub fn autocorrelation(x: &[f64], max_lag: usize) -> Vec<f64> {
    let n = x.len();
    let m = mean(x);
    let d: Vec<f64> = x.iter().map(|v| v - m).collect();
    let c0 = d.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64;
    (0..=max_lag.min(n.saturating_sub(1)))
        .map(|k| {
            let s: f64 = d[..n - k].iter().zip(&d[k..]).map(|(a, b)| a * b).sum();
            if c0 > 0.0 { s / (n - k) as f64 / c0 } else { 0.0 }
        })
        .collect()
}

/// Standard error of the mean of (nearly) independent values, such as block means:
/// sd/√k with the sample standard deviation (k − 1 in the denominator); ∞ for fewer than 2.
pub fn standard_error_of_mean(values: &[f64]) -> f64 {
    let k = values.len();
    if k < 2 {
        return f64::INFINITY;
    }
    let m = mean(values);
    (values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (k - 1) as f64 / k as f64).sqrt()
}

/// Sokal's automatic window over normalised autocorrelations ρ_1, ρ_2, …: the integrated
/// time τ = 1/2 + Σ_{k=1}^{W} ρ_k in samples, summed until W ≥ c·τ(W), c = 6 (Madras &
/// Sokal, J. Stat. Phys. 50, 109 (1988)); returns (τ ≥ 1/2, W).
pub fn sokal_window(rho: impl IntoIterator<Item = f64>) -> (f64, usize) {
    let mut tau = 0.5;
    let mut w = 0;
    for (k, r) in rho.into_iter().enumerate().map(|(i, r)| (i + 1, r)) {
        tau += r;
        w = k;
        if k as f64 >= 6.0 * tau {
            break;
        }
    }
    (tau.max(0.5), w)
}

/// n times Bartlett's large-sample covariance of two sample autocorrelations ρ̂_k, ρ̂_l of a
/// stationary linear process with autocorrelation `rho` (ρ_0 = 1, ρ beyond the slice taken
/// as 0): M. S. Bartlett, J. R. Stat. Soc. Suppl. 8, 27 (1946); Box, Jenkins & Reinsel, *Time
/// Series Analysis* (1994), Eq. (2.1.13):
///
///   n cov(ρ̂_k, ρ̂_l) ≈ Σ_v [ρ_{v+k}ρ_{v+l} + ρ_{v−k}ρ_{v+l} + 2ρ_kρ_lρ_v² − 2ρ_kρ_vρ_{v+l} − 2ρ_lρ_vρ_{v+k}].
///
/// Model-free: it takes the measured shape of ρ (flat start, negative lobes) as it is.
pub fn bartlett_cov(rho: &[f64], k: usize, l: usize) -> f64 {
    let r = |v: isize| -> f64 {
        let a = v.unsigned_abs();
        if a < rho.len() { rho[a] } else { 0.0 }
    };
    let (k, l) = (k as isize, l as isize);
    let (rk, rl) = (r(k), r(l));
    let vmax = rho.len() as isize - 1;
    (-vmax..=vmax)
        .map(|v| {
            let rv = r(v);
            r(v + k) * r(v + l) + r(v - k) * r(v + l) + 2.0 * rk * rl * rv * rv
                - 2.0 * rk * rv * r(v + l)
                - 2.0 * rl * rv * r(v + k)
        })
        .sum()
}

/// Integrated autocorrelation time in samples, τ = 1/2 + Σ_{k=1}^{W} ρ_k, with Sokal's
/// automatic window (the smallest W ≥ c·τ(W), c = 6; Madras & Sokal, J. Stat. Phys. 50, 109
/// (1988)), and its standard error √(2(2W+1)/n)·τ. Returns (τ, error, W).
pub fn integrated_time(x: &[f64]) -> (f64, f64, usize) {
    let n = x.len();
    if n < 4 {
        return (0.5, f64::INFINITY, 0);
    }
    let m = mean(x);
    let d: Vec<f64> = x.iter().map(|v| v - m).collect();
    let c0 = d.iter().map(|v| v * v).sum::<f64>() / n as f64;
    if c0 <= 0.0 {
        return (0.5, 0.0, 0);
    }
    // Lags are computed lazily, one at a time and only up to the window: O(n·W), not O(n²).
    let rho = (1..n / 2).map(|k| d[..n - k].iter().zip(&d[k..]).map(|(a, b)| a * b).sum::<f64>() / (n - k) as f64 / c0);
    let (tau, w) = sokal_window(rho);
    (tau, tau * (2.0 * (2 * w + 1) as f64 / n as f64).sqrt(), w)
}

/// A mean with an honest error bar from a correlated series.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Estimate {
    /// The mean.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub value: f64,
    /// Standard error from block averaging.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub error: f64,
    /// Block length used, in samples.
    pub block: usize,
    /// Number of blocks.
    pub blocks: usize,
    /// Integrated autocorrelation time, in samples.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub tau_int: f64,
    /// Effective number of independent samples, n / (2 τ_int).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub effective_samples: f64,
    /// False when fewer than 8 blocks of ≥ 10 τ_int fit: the error bar is then a rough guide.
    pub reliable: bool,
}

/// Block-averaged mean: blocks of at least 10·τ_int samples (much longer than the correlation
/// time) and at most n/8 long, so that block means are nearly independent; the standard error
/// is the standard deviation of the block means over √(number of blocks).
pub fn block_estimate(x: &[f64]) -> Estimate {
    block_estimate_min(x, 1)
}

/// [`block_estimate`] with blocks of at least `min_block` samples: for a series whose own
/// autocorrelation hides a slower mode (the increments of a cumulative sum are anti-correlated
/// at short lags, so their τ_int says "short blocks" while the injected power still follows
/// the cluster's slow wandering).
pub fn block_estimate_min(x: &[f64], min_block: usize) -> Estimate {
    let n = x.len();
    let (tau, _, _) = integrated_time(x);
    let want = ((10.0 * tau).ceil() as usize).max(min_block);
    let block = want.clamp(1, (n / 8).max(1));
    let blocks = (n / block).max(1);
    let means: Vec<f64> = (0..blocks).map(|b| mean(&x[b * block..(b + 1) * block])).collect();
    let err = standard_error_of_mean(&means);
    Estimate {
        value: mean(&x[..blocks * block]),
        error: err,
        block,
        blocks,
        tau_int: tau,
        effective_samples: n as f64 / (2.0 * tau),
        reliable: blocks >= 8 && block >= want,
    }
}

/// MSER-5 truncation point (White, Simulation 69, 323 (1997)): over batch means of 5, the
/// truncation d (in batches, at most half) minimising Σ_{i>d}(y_i − ȳ_d)² / (m − d)².
/// Returns the number of raw samples to discard.
pub fn mser5(x: &[f64]) -> usize {
    let b = 5;
    let y: Vec<f64> = x.chunks_exact(b).map(mean).collect();
    let m = y.len();
    if m < 4 {
        return 0;
    }
    // Suffix sums make every candidate O(1).
    let mut s1 = vec![0.0; m + 1];
    let mut s2 = vec![0.0; m + 1];
    for i in (0..m).rev() {
        s1[i] = s1[i + 1] + y[i];
        s2[i] = s2[i + 1] + y[i] * y[i];
    }
    let mut best = (f64::INFINITY, 0usize);
    for d in 0..=m / 2 {
        let k = (m - d) as f64;
        let ss = s2[d] - s1[d] * s1[d] / k;
        let v = ss / (k * k);
        if v < best.0 {
            best = (v, d);
        }
    }
    best.1 * b
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    fn ar1(phi: f64, n: usize, seed: u64) -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let z = Normal::new(0.0, 1.0).unwrap();
        let mut x = 0.0;
        (0..n)
            .map(|_| {
                x = phi * x + z.sample(&mut rng);
                x
            })
            .collect()
    }

    /// AR(1) with φ = 0.9: τ_int = (1 + φ)/(2(1 − φ)) = 9.5 samples, and the standard error
    /// of the mean is √(2 τ_int σ²/n) with σ² = 1/(1 − φ²). Block errors must match it, and
    /// over 200 replicas the spread of the means must match the reported errors.
    #[test]
    fn block_errors_are_right_for_ar1() {
        let (phi, n) = (0.9, 20_000);
        let tau = (1.0 + phi) / (2.0 * (1.0 - phi));
        let exact = (2.0 * tau / (1.0 - phi * phi) / n as f64).sqrt();
        let mut means = vec![];
        let mut errs = vec![];
        for seed in 0..200 {
            let e = block_estimate(&ar1(phi, n, seed));
            means.push(e.value);
            errs.push(e.error);
            assert!(e.reliable);
        }
        let spread = variance(&means).sqrt();
        let reported = mean(&errs);
        assert!((reported / exact - 1.0).abs() < 0.1, "reported {reported} vs exact {exact}");
        // 200 replicas: the sample std is known to ±5 %.
        assert!((spread / reported - 1.0).abs() < 0.15, "spread {spread} vs reported {reported}");
        let (t, terr, _) = integrated_time(&ar1(phi, 200_000, 7));
        assert!((t - tau).abs() < 3.0 * terr, "tau {t} ± {terr} vs {tau}");
    }

    /// A naive error (independent samples) would be √(2τ) ≈ 4.4 times too small: check that
    /// the block estimate is not.
    #[test]
    fn block_error_exceeds_naive_error_for_correlated_data() {
        let x = ar1(0.9, 20_000, 3);
        let naive = (variance(&x) / x.len() as f64).sqrt();
        assert!(block_estimate(&x).error > 3.0 * naive);
    }

    /// For white noise Bartlett gives var ρ̂_k = 1/n for k ≥ 1 and no covariance between
    /// lags; for AR(1) with φ it gives the known var ρ̂_1 = (1 − φ²)/n.
    #[test]
    fn bartlett_matches_the_closed_forms() {
        let white = [1.0, 0.0, 0.0, 0.0, 0.0];
        assert!((bartlett_cov(&white, 2, 2) - 1.0).abs() < 1e-15);
        assert!(bartlett_cov(&white, 1, 3).abs() < 1e-15);
        let phi: f64 = 0.6;
        let ar: Vec<f64> = (0..200).map(|k| phi.powi(k)).collect();
        assert!((bartlett_cov(&ar, 1, 1) - (1.0 - phi * phi)).abs() < 1e-12);
    }

    #[test]
    fn mser_finds_an_initial_transient() {
        // Exponential relaxation from 10 to 0 with time constant 50, then stationary noise.
        let noise = ar1(0.5, 5000, 11);
        let x: Vec<f64> = noise.iter().enumerate().map(|(i, z)| 10.0 * (-(i as f64) / 50.0).exp() + z).collect();
        let d = mser5(&x);
        assert!((100..=600).contains(&d), "truncation {d}");
        assert!(mser5(&noise) < 500, "stationary noise truncated at {}", mser5(&noise));
    }
}
