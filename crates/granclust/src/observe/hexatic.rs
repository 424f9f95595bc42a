//! Bond-orientational order: the local hexatic order ψ₆ of every disk, its radial profiles
//! about the box centre and the centre of mass, the crystalline fraction and the largest
//! crystal against time, with block-averaged errors.
//!
//! ψ₆(j) = (1/n_j) Σ_k exp(6iθ_jk) over the n_j neighbours k of disk j, θ_jk the angle of
//! r_k − r_j (Nelson & Halperin, PRB 19, 2457 (1979); Bernard & Krauth, PRL 107, 155704
//! (2011) for hard disks). |ψ₆| = 1 for a disk whose neighbours sit at the six corners of a
//! regular hexagon. This is `freud.order.Hexatic(k=6)` with `weighted=False` on the same
//! neighbour list (the test suite compares them).

use super::stats::{Estimate, block_estimate};
use nalgebra::{Complex, Vector2};

/// Neighbours are the disks whose centres are closer than this, in d: between the first
/// shell of the triangular lattice (d at contact, up to ~1.1 d in the dense fluid) and its
/// second shell (√3 d ≈ 1.73 d), at the first minimum of g(r) of dense hard disks.
pub const NEIGHBOUR_CUTOFF_OVER_D: f64 = 1.4;

/// A disk counts as crystalline when |ψ₆| is at least this.
pub const CRYSTALLINE_ABS_PSI6: f64 = 0.7;

/// The core whose order `core_abs_psi6` reports: disks within this many d of the
/// instantaneous centre of mass (about 90 disks at close packing).
pub const CORE_RADIUS_OVER_D: f64 = 5.0;

/// ψ₆ of every disk of one frame, neighbours closer than `cutoff` (in the periodic box of
/// side `periodic`, by the minimum image). A disk without neighbours has ψ₆ = 0.
/// Also returns the neighbour pairs (j < k), for the crystal's connectivity.
pub fn psi6(x: &[[f64; 2]], cutoff: f64, periodic: Option<f64>) -> (Vec<Complex<f64>>, Vec<(u32, u32)>) {
    let n = x.len();
    let mut sum = vec![Complex::new(0.0, 0.0); n];
    let mut count = vec![0u32; n];
    let mut pairs = Vec::new();
    if n == 0 {
        return (sum, pairs);
    }
    // A grid of cells at least `cutoff` wide over the bounding square (or the periodic box).
    let (lo, span) = match periodic {
        Some(l) => (0.0, l),
        None => {
            let lo = x.iter().fold(f64::INFINITY, |m, p| m.min(p[0]).min(p[1]));
            let hi = x.iter().fold(f64::NEG_INFINITY, |m, p| m.max(p[0]).max(p[1]));
            (lo, (hi - lo).max(cutoff) * (1.0 + 1e-12))
        }
    };
    let mut m = ((span / cutoff).floor() as usize).clamp(1, 4096);
    // Periodic: neighbour cells wrap; a box under 3 cells wide is one cell seen once (a 3×3
    // neighbourhood would visit a cell twice).
    let wrap = periodic.is_some();
    let mut reach = 1isize;
    if wrap && m < 3 {
        (m, reach) = (1, 0);
    }
    let cell_of = |p: &[f64; 2]| {
        let c = |v: f64| ((((v - lo) / span) * m as f64).floor() as isize).clamp(0, m as isize - 1) as usize;
        (c(p[0]), c(p[1]))
    };
    let mut head = vec![u32::MAX; m * m];
    let mut next = vec![u32::MAX; n];
    for (j, p) in x.iter().enumerate() {
        let (cx, cy) = cell_of(p);
        next[j] = head[cy * m + cx];
        head[cy * m + cx] = j as u32;
    }
    let c2 = cutoff * cutoff;
    let image = |d: f64| match periodic {
        Some(l) if wrap => d - l * (d / l).round(),
        _ => d,
    };
    for (j, p) in x.iter().enumerate() {
        let (cx, cy) = cell_of(p);
        for dy in -reach..=reach {
            for dx in -reach..=reach {
                let (ux, uy) = (cx as isize + dx, cy as isize + dy);
                let (ux, uy) = if wrap {
                    (ux.rem_euclid(m as isize), uy.rem_euclid(m as isize))
                } else if ux < 0 || uy < 0 || ux >= m as isize || uy >= m as isize {
                    continue;
                } else {
                    (ux, uy)
                };
                let mut k = head[uy as usize * m + ux as usize];
                while k != u32::MAX {
                    let ku = k as usize;
                    if ku > j {
                        let (rx, ry) = (image(x[ku][0] - p[0]), image(x[ku][1] - p[1]));
                        let r2 = rx * rx + ry * ry;
                        if r2 < c2 && r2 > 0.0 {
                            // exp(6iθ) = (z/|z|)⁶, z = rx + i ry; from k the bond points the
                            // other way, θ + π, and (−1)⁶ = 1: the same term.
                            let u = Complex::new(rx, ry) / r2.sqrt();
                            let u2 = u * u;
                            let e = u2 * u2 * u2;
                            sum[j] += e;
                            sum[ku] += e;
                            count[j] += 1;
                            count[ku] += 1;
                            pairs.push((j as u32, k));
                        }
                    }
                    k = next[ku];
                }
            }
        }
    }
    for (s, &c) in sum.iter_mut().zip(&count) {
        if c > 0 {
            *s /= c as f64;
        }
    }
    (sum, pairs)
}

/// The number of disks in the largest set of crystalline disks joined by neighbour bonds.
pub fn largest_crystal(crystalline: &[bool], pairs: &[(u32, u32)]) -> usize {
    let mut parent: Vec<u32> = (0..crystalline.len() as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    for &(a, b) in pairs {
        if crystalline[a as usize] && crystalline[b as usize] {
            let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
            if ra != rb {
                parent[ra.max(rb) as usize] = ra.min(rb);
            }
        }
    }
    let mut size = vec![0usize; crystalline.len()];
    for i in 0..crystalline.len() {
        if crystalline[i] {
            size[root(&mut parent, i as u32) as usize] += 1;
        }
    }
    size.into_iter().max().unwrap_or(0)
}

/// One radial bin of the order profile.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrderBin {
    /// Inner edge, r/R.
    pub r_lo: f64,
    /// Outer edge, r/R.
    pub r_hi: f64,
    /// ⟨|ψ₆|⟩ of the disks in the annulus about the box centre (NaN where none was seen).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub abs_psi6_box: f64,
    /// Its error (8 contiguous blocks of frames, ratio estimator).
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub abs_psi6_box_error: f64,
    /// ⟨|ψ₆|⟩ about the instantaneous centre of mass.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub abs_psi6_com: f64,
    /// Its error.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub abs_psi6_com_error: f64,
}

/// The order of a trajectory: summaries with block errors, the profile, and the series.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Hexatic {
    /// The neighbour rule: centres closer than this, in d.
    pub neighbour_cutoff_over_d: f64,
    /// The crystalline threshold on |ψ₆|.
    pub crystalline_abs_psi6: f64,
    /// ⟨|ψ₆|⟩ over all disks and frames.
    pub mean_abs_psi6: Estimate,
    /// ⟨|ψ₆|⟩ of the disks within [`CORE_RADIUS_OVER_D`] of the centre of mass.
    pub core_abs_psi6: Estimate,
    /// Fraction of disks with |ψ₆| ≥ the threshold.
    pub crystalline_fraction: Estimate,
    /// Disks in the largest crystal (crystalline disks joined by neighbour bonds).
    pub largest_crystal: Estimate,
    /// The radial profile.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub profile: Vec<OrderBin>,
    /// Per analysed frame: (time, ⟨|ψ₆|⟩, crystalline fraction, largest crystal).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub series: Vec<[f64; 4]>,
}

/// The order of `frames` (positions at `times`) in a circle of radius `radius`, in `bins`
/// annuli of equal width.
pub fn analyse(times: &[f64], frames: &[super::StateRef], radius: f64, diameter: f64, bins: usize) -> Hexatic {
    let cutoff = NEIGHBOUR_CUTOFF_OVER_D * diameter;
    let dr = radius / bins as f64;
    let nf = frames.len();
    let (mut box_sum, mut box_cnt) = (vec![vec![0.0; nf]; bins], vec![vec![0.0; nf]; bins]);
    let (mut com_sum, mut com_cnt) = (vec![vec![0.0; nf]; bins], vec![vec![0.0; nf]; bins]);
    let (mut core_sum, mut core_cnt) = (vec![0.0; nf], vec![0.0; nf]);
    let mut series = Vec::with_capacity(nf);
    let core2 = (CORE_RADIUS_OVER_D * diameter).powi(2);
    for (f, ((x, _), &t)) in frames.iter().zip(times).enumerate() {
        let (psi, pairs) = psi6(x, cutoff, None);
        let n = x.len().max(1) as f64;
        let com = x.iter().fold(Vector2::zeros(), |a, p| a + Vector2::from(*p) / n);
        let mut total = 0.0;
        let crystalline: Vec<bool> = psi.iter().map(|z| z.norm() >= CRYSTALLINE_ABS_PSI6).collect();
        for (p, z) in x.iter().zip(&psi) {
            let a = z.norm();
            total += a;
            let k = (p[0].hypot(p[1]) / dr) as usize;
            if k < bins {
                box_sum[k][f] += a;
                box_cnt[k][f] += 1.0;
            }
            let d = Vector2::from(*p) - com;
            let kc = (d.x.hypot(d.y) / dr) as usize;
            if kc < bins {
                com_sum[kc][f] += a;
                com_cnt[kc][f] += 1.0;
            }
            if d.norm_squared() <= core2 {
                core_sum[f] += a;
                core_cnt[f] += 1.0;
            }
        }
        let fraction = crystalline.iter().filter(|&&c| c).count() as f64 / n;
        series.push([t, total / n, fraction, largest_crystal(&crystalline, &pairs) as f64]);
    }
    let profile = (0..bins)
        .map(|k| {
            let (b, be) = super::profile::ratio_blocks(&box_sum[k], &box_cnt[k], 8);
            let (c, ce) = super::profile::ratio_blocks(&com_sum[k], &com_cnt[k], 8);
            OrderBin {
                r_lo: k as f64 / bins as f64,
                r_hi: (k + 1) as f64 / bins as f64,
                abs_psi6_box: b,
                abs_psi6_box_error: be,
                abs_psi6_com: c,
                abs_psi6_com_error: ce,
            }
        })
        .collect();
    let column = |i: usize| series.iter().map(|r| r[i]).collect::<Vec<f64>>();
    let core: Vec<f64> = core_sum.iter().zip(&core_cnt).filter(|(_, c)| **c > 0.0).map(|(s, c)| s / c).collect();
    Hexatic {
        neighbour_cutoff_over_d: NEIGHBOUR_CUTOFF_OVER_D,
        crystalline_abs_psi6: CRYSTALLINE_ABS_PSI6,
        mean_abs_psi6: block_estimate(&column(1)),
        core_abs_psi6: block_estimate(&core),
        crystalline_fraction: block_estimate(&column(2)),
        largest_crystal: block_estimate(&column(3)),
        profile,
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A perfect triangular lattice of spacing d: every disk with six neighbours has |ψ₆| = 1.
    #[test]
    fn a_triangular_lattice_is_perfectly_ordered() {
        let (nx, ny) = (20, 20);
        let x: Vec<[f64; 2]> = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| [i as f64 + 0.5 * (j % 2) as f64, j as f64 * 3f64.sqrt() / 2.0]))
            .collect();
        // The open plane: the interior disks only (the edge has fewer than six neighbours).
        let (psi, pairs) = psi6(&x, 1.4, None);
        for (j, p) in x.iter().enumerate() {
            let interior = p[0] > 1.0 && p[0] < nx as f64 - 2.0 && p[1] > 1.0 && p[1] < (ny as f64 - 2.0) * 0.87;
            if interior {
                assert!((psi[j].norm() - 1.0).abs() < 1e-12, "{j}: {}", psi[j]);
            }
        }
        // Bonds: ny(nx − 1) along the rows, 2nx − 1 between each pair of adjacent rows.
        assert_eq!(pairs.len(), ny * (nx - 1) + (ny - 1) * (2 * nx - 1));
        let all = vec![true; x.len()];
        assert_eq!(largest_crystal(&all, &pairs), x.len());
    }

    /// Uniformly random points (an ideal gas): with a fixed cutoff a disk has a Poisson number
    /// of neighbours at random angles, and ⟨|ψ₆|²⟩ = ⟨1/n⟩ over disks with n ≥ 1; so at a mean
    /// of λ = 2 neighbours the mean |ψ₆|² is Σ_{n≥1} P(n)/n / P(n ≥ 1).
    #[test]
    fn an_ideal_gas_has_the_random_value() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let side = 200.0;
        let cutoff = 1.4;
        let lambda = 2.0;
        let n = (lambda * side * side / (std::f64::consts::PI * cutoff * cutoff)) as usize;
        let x: Vec<[f64; 2]> = (0..n).map(|_| [rng.r#gen::<f64>() * side, rng.r#gen::<f64>() * side]).collect();
        let (psi, _) = psi6(&x, cutoff, Some(side));
        let with: Vec<f64> = psi.iter().filter(|z| z.norm() > 0.0).map(|z| z.norm_sqr()).collect();
        let got = with.iter().sum::<f64>() / with.len() as f64;
        // Σ_{n≥1} e^{−λ} λⁿ/n! / n, normalised by 1 − e^{−λ}.
        let mut want = 0.0;
        let mut term = (-lambda).exp();
        for k in 1..60 {
            term *= lambda / k as f64;
            want += term / k as f64;
        }
        want /= 1.0 - (-lambda).exp();
        // The sample holds ~13 000 disks; |ψ₆|² has a spread of ~0.3: ~0.003 standard error.
        assert!((got - want).abs() < 0.012, "got {got}, want {want}");
    }

    /// Periodic neighbours by the minimum image: two disks across the boundary are bonded.
    #[test]
    fn periodic_neighbours_wrap() {
        let x = vec![[0.2, 5.0], [9.9, 5.0], [5.0, 5.0]];
        let (psi, pairs) = psi6(&x, 1.4, Some(10.0));
        assert_eq!(pairs, vec![(0, 1)]);
        assert!((psi[0].norm() - 1.0).abs() < 1e-12 && psi[2].norm() == 0.0);
    }
}
