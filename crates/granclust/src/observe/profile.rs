//! Radial profiles from snapshots: number density n(r)/n_c about the box centre and about the
//! instantaneous centre of mass, and the temperature profile, with block-averaged errors.

use super::stats::{Estimate, block_estimate};
use nalgebra::Vector2;

/// Hexagonal close packing, n_c = 2/(√3 d²) (docs/physics.md §1).
pub fn close_packing_density(d: f64) -> f64 {
    2.0 / (3f64.sqrt() * d * d)
}

/// One radial bin of the profile.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bin {
    /// Inner edge, r/R.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub r_lo: f64,
    /// Outer edge, r/R.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub r_hi: f64,
    /// n/n_c about the box centre.
    pub density_box: Estimate,
    /// n/n_c about the instantaneous centre of mass.
    pub density_com: Estimate,
    /// T/T0 about the box centre (NaN where no disk was ever seen).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub temperature: f64,
    /// Its standard error (block ratio estimator).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub temperature_error: f64,
}

/// Computes the profile over frames of positions and velocities: `bins` annuli of equal
/// width in [0, R), areas π(r_hi² − r_lo²) (docs/physics.md §2). Temperature per bin is the mean
/// kinetic energy per disk, m|v|²/2 (2D), over T0; its error comes from 8 contiguous blocks of
/// frames.
pub fn radial_profile(
    frames: &[super::StateRef],
    radius: f64,
    diameter: f64,
    mass: f64,
    t0: f64,
    bins: usize,
) -> Vec<Bin> {
    let nc = close_packing_density(diameter);
    let dr = radius / bins as f64;
    let area: Vec<f64> =
        (0..bins).map(|k| std::f64::consts::PI * (((k + 1) as f64 * dr).powi(2) - (k as f64 * dr).powi(2))).collect();
    let nf = frames.len();
    let mut box_series = vec![vec![0.0; nf]; bins];
    let mut com_series = vec![vec![0.0; nf]; bins];
    let mut ke = vec![vec![0.0; nf]; bins];
    let mut cnt = vec![vec![0.0; nf]; bins];
    for (f, (x, v)) in frames.iter().enumerate() {
        let n = x.len().max(1) as f64;
        let com = x.iter().fold(Vector2::zeros(), |a, p| a + Vector2::from(*p) / n);
        for (p, u) in x.iter().zip(v.iter()) {
            let (p, u) = (Vector2::from(*p), Vector2::from(*u));
            let r = p.x.hypot(p.y);
            let k = (r / dr) as usize;
            if k < bins {
                box_series[k][f] += 1.0 / (area[k] * nc);
                ke[k][f] += 0.5 * mass * u.norm_squared();
                cnt[k][f] += 1.0;
            }
            // hypot, not norm(): the correctly rounded distance (norm squares first).
            let d = p - com;
            let rc = d.x.hypot(d.y);
            let kc = (rc / dr) as usize;
            if kc < bins {
                com_series[kc][f] += 1.0 / (area[kc] * nc);
            }
        }
    }
    (0..bins)
        .map(|k| {
            let (t, terr) = ratio_blocks(&ke[k], &cnt[k], 8);
            Bin {
                r_lo: k as f64 / bins as f64,
                r_hi: (k + 1) as f64 / bins as f64,
                density_box: block_estimate(&box_series[k]),
                density_com: block_estimate(&com_series[k]),
                temperature: t / t0,
                temperature_error: terr / t0,
            }
        })
        .collect()
}

/// Σnum/Σden with its error from `b` contiguous blocks.
pub(super) fn ratio_blocks(num: &[f64], den: &[f64], b: usize) -> (f64, f64) {
    let total = num.iter().sum::<f64>() / den.iter().sum::<f64>();
    let len = num.len() / b;
    if len == 0 {
        return (total, f64::NAN);
    }
    let r: Vec<f64> = (0..b)
        .map(|i| {
            let s = i * len..(i + 1) * len;
            num[s.clone()].iter().sum::<f64>() / den[s].iter().sum::<f64>()
        })
        .filter(|v| v.is_finite())
        .collect();
    if r.len() < 2 {
        return (total, f64::NAN);
    }
    (total, super::stats::standard_error_of_mean(&r))
}

/// The peak of a profile: (bin index, its estimate).
pub fn peak(profile: &[Bin], com_frame: bool) -> (usize, Estimate) {
    let pick = |b: &Bin| if com_frame { b.density_com } else { b.density_box };
    let k =
        (0..profile.len()).max_by(|&a, &b| pick(&profile[a]).value.total_cmp(&pick(&profile[b]).value)).unwrap_or(0);
    (k, pick(&profile[k]))
}

/// Radius (r/R) where the box-frame profile first falls to half its peak, interpolating
/// linearly between bin centres; None if it never does.
pub fn half_density_radius(profile: &[Bin]) -> Option<f64> {
    let (k0, p) = peak(profile, false);
    let half = 0.5 * p.value;
    let mid = |b: &Bin| 0.5 * (b.r_lo + b.r_hi);
    for k in k0 + 1..profile.len() {
        let (a, b) = (profile[k - 1].density_box.value, profile[k].density_box.value);
        if b <= half {
            let w = if a > b { (a - half) / (a - b) } else { 0.0 };
            return Some(mid(&profile[k - 1]) + w * (mid(&profile[k]) - mid(&profile[k - 1])));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Points uniform in a disk of radius R give a flat profile n/n_c = N/(πR² n_c) in every
    /// bin, within its error bar, and the same in the centre-of-mass frame away from the rim.
    #[test]
    fn uniform_points_give_a_flat_profile_at_the_right_density() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let (r, n, nf) = (10.0, 500, 400);
        let frames: Vec<crate::edmd::State> = (0..nf)
            .map(|_| {
                let x: Vec<[f64; 2]> = (0..n)
                    .map(|_| {
                        loop {
                            let p = [rng.gen_range(-r..r), rng.gen_range(-r..r)];
                            if p[0] * p[0] + p[1] * p[1] < r * r {
                                break p;
                            }
                        }
                    })
                    .collect();
                let v = vec![[1.0, 0.0]; n];
                (x, v)
            })
            .collect();
        let refs: Vec<crate::observe::StateRef> = frames.iter().map(|(x, v)| (x.as_slice(), v.as_slice())).collect();
        let prof = radial_profile(&refs, r, 1.0, 1.0, 1.0, 10);
        let want = n as f64 / (std::f64::consts::PI * r * r) / close_packing_density(1.0);
        let mut chi2 = 0.0;
        for b in &prof {
            chi2 += ((b.density_box.value - want) / b.density_box.error).powi(2);
            assert!((b.temperature - 0.5).abs() < 1e-12);
        }
        // χ² with 10 degrees of freedom: P(χ² > 29.6) = 0.001.
        assert!(chi2 < 29.6, "chi2 = {chi2}");
        for b in &prof[..7] {
            assert!((b.density_com.value / want - 1.0).abs() < 0.05);
        }
    }

    #[test]
    fn half_radius_of_a_step_profile() {
        let est = |v: f64| Estimate {
            value: v,
            error: 0.0,
            block: 1,
            blocks: 1,
            tau_int: 0.5,
            effective_samples: 1.0,
            reliable: true,
        };
        let prof: Vec<Bin> = (0..10)
            .map(|k| Bin {
                r_lo: k as f64 / 10.0,
                r_hi: (k + 1) as f64 / 10.0,
                density_box: est(if k < 4 { 0.8 } else { 0.0 }),
                density_com: est(0.0),
                temperature: 1.0,
                temperature_error: 0.0,
            })
            .collect();
        // Centres 0.35 (0.8) and 0.45 (0): half-way at 0.40.
        assert!((half_density_radius(&prof).unwrap() - 0.40).abs() < 1e-12);
    }
}
