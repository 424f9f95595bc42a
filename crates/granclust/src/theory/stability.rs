//! Marginal stability of the symmetric Grossman state (docs/physics.md §4; Meerson et al. 2008):
//! with z = Z(r) + δ Φ_k(r) sin(kφ) and ζ = Φ_k F(Z),
//!
//!   ζ'' + ζ'/r − [k²/r² + Λ Q'(Z)/F(Z)] ζ = 0,   ζ(0) = 0,   ζ(1) = 0,
//!
//! with k a real positive eigenvalue. In t = ln r this is ζ_tt = (k² + r² V) ζ with
//! V = Λ Q'(Z)/F(Z), so −ζ_tt + r² V ζ = −k² ζ: k² is minus an eigenvalue of a Schrödinger
//! operator on t ∈ (−∞, 0), and a solution exists only where r²V < 0 digs a deep enough well
//! (Q' < 0 in the dilute gas). In the log variable y = ln √(Z−1) of the hydrostatic solver,
//! Q'/F = Q̃ [e^{2y} (1/(z−a) − 3/(2(z+1)) − 1/(2z)) + 1/2] / F̃, finite at close packing.
//!
//! Two independent methods: (1) shooting in t with the Prüfer angle θ (ζ = ρ sin θ,
//! ζ_t = ρ cos θ, θ_t = cos²θ − (k² + r²V) sin²θ) from ζ ~ r^k at the origin, the
//! fundamental mode being θ(t = 0) = π; (2) the lowest eigenvalue of the second-order
//! finite-difference matrix of −∂_t² + r²V on a uniform t grid, by Sturm-sequence bisection
//! (symmetric tridiagonal: O(M) per count, so M = 10⁵ costs milliseconds where a dense
//! nalgebra eigen-solve would cost O(M³)).

use super::constitutive::{GROSSMAN_A, Grossman, Reduced};
use super::hydrostatic;
use super::numerics::{bracketed_root, dopri5};
use crate::error::TheoryError;

/// A row of `stability_kmax.csv` and `fig2b_kmax.csv`: the largest marginal k at Λ and where.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KmaxRow {
    /// Λ.
    pub lambda: f64,
    /// ln Λ.
    pub ln_lambda: f64,
    /// k_max (NaN when no marginal solution exists).
    pub k_max: f64,
    /// f at k_max.
    pub f_at_k_max: f64,
}

/// V(y)/Λ = Q'(Z)/F(Z) at y = ln √(Z−1).
pub fn q_prime_over_f(y: f64) -> f64 {
    let e = (2.0 * y).exp();
    let z = 1.0 + e;
    let qt = Grossman::q_tilde(y);
    qt * (e * (1.0 / (z - GROSSMAN_A) - 1.5 / (z + 1.0) - 0.5 / z) + 0.5) / Grossman::f_tilde(y)
}

/// How far into the core the t = ln r domain starts: r0 = e^{T0}.
const T0: f64 = -30.0;

/// Marginal k at (Λ, f) by Prüfer shooting; None when no positive k exists.
pub fn k_shooting(lambda: f64, f: f64) -> Result<Option<f64>, TheoryError> {
    let g = Grossman { lambda };
    let prof = hydrostatic::shoot(&g, f, &[0.0, 1.0])?;
    let y0 = prof.y_centre;
    let theta_end = |k: f64| -> f64 {
        let (ys, ws) = hydrostatic::centre_series(&g, y0, T0.exp());
        let start = [ys, ws, (1.0 / k).atan()];
        let out = dopri5(
            |t, u: &[f64; 3], du| {
                // The hydrostatic state alongside, in t = ln r: d/dt = r d/dr.
                let r = t.exp();
                let (dy, dw) = hydrostatic::rhs(&g, r, u[0], u[1]);
                du[0] = r * dy;
                du[1] = r * dw;
                let y = u[0].min(g.y_max());
                let w = k * k + r * r * lambda * q_prime_over_f(y);
                let (s, c) = u[2].sin_cos();
                du[2] = c * c - w * s * s;
                du.iter().all(|v| v.is_finite())
            },
            T0,
            start,
            &[0.0],
            1e-11,
            |_, _| {},
        );
        out.map_or(f64::NAN, |u| u[2])
    };
    // θ(0; k) decreases with k (Sturm comparison). A root exists iff θ(0; 0+) > π.
    let k_lo = 1e-6;
    let th_lo = theta_end(k_lo);
    if th_lo.is_nan() {
        return Err(TheoryError::Numerics(format!("Prüfer integration failed at lambda {lambda}, f {f}")));
    }
    if th_lo <= std::f64::consts::PI {
        return Ok(None);
    }
    let mut k_hi = 1.0;
    while theta_end(k_hi) > std::f64::consts::PI {
        k_hi *= 2.0;
        if k_hi > 1e6 {
            return Err(TheoryError::Numerics("no upper bracket for k".into()));
        }
    }
    Ok(bracketed_root(|k| theta_end(k) - std::f64::consts::PI, k_lo, k_hi, 1e-12, 1e-13))
}

/// Number of eigenvalues below x of the pencil (T, W): T symmetric tridiagonal with diagonal
/// d and constant off-diagonal e, W = diag(w0, 1, 1, …) — the count of negative pivots of
/// T − xW (Sylvester's law of inertia).
fn sturm_count(d: &[f64], e: f64, w0: f64, x: f64) -> usize {
    let mut count = 0;
    let mut q = d[0] - x * w0;
    if q < 0.0 {
        count += 1;
    }
    for &di in &d[1..] {
        let prev = if q == 0.0 { 1e-300 } else { q };
        q = di - x - e * e / prev;
        if q < 0.0 {
            count += 1;
        }
    }
    count
}

/// Lowest eigenvalue of the pencil by bisection within the Gershgorin interval.
fn lowest(d: &[f64], e: f64, w0: f64) -> f64 {
    let lo0 = (d[0] / w0).min(d.iter().cloned().fold(f64::INFINITY, f64::min)) - 4.0 * e.abs() / w0.min(1.0);
    let hi0 = (d[0] / w0).max(d.iter().cloned().fold(f64::NEG_INFINITY, f64::max)) + 4.0 * e.abs() / w0.min(1.0);
    let (mut lo, mut hi) = (lo0, hi0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if sturm_count(d, e, w0, mid) >= 1 {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo < 1e-15 * lo.abs().max(1.0) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Marginal k at (Λ, f) from the lowest eigenvalue of the finite-difference operator
/// −∂_t² + r²V on m + 1 nodes of t ∈ [T0, 0): Dirichlet at t = 0 and, at T0, the exact
/// far-field condition ζ_t = k ζ (ζ ~ r^k where r²V → 0), imposed through a ghost node and
/// made symmetric by halving that row (weight ½). The condition depends on k, so k solves
/// μ(k) + k² = 0, μ(k) the lowest eigenvalue with that condition (bracketed root; μ(0) < 0 iff
/// a solution exists).
pub fn k_matrix(lambda: f64, f: f64, m: usize) -> Result<Option<f64>, TheoryError> {
    let g = Grossman { lambda };
    let h = -T0 / (m + 1) as f64;
    let r: Vec<f64> = (0..=m).map(|i| (T0 + i as f64 * h).exp()).collect();
    let prof = hydrostatic::shoot(&g, f, &r)?;
    let pot: Vec<f64> = r.iter().zip(&prof.y).map(|(&ri, &y)| ri * ri * lambda * q_prime_over_f(y)).collect();
    let e = -1.0 / (h * h);
    let base: Vec<f64> = pot.iter().map(|v| 2.0 / (h * h) + v).collect();
    let mu = |k: f64| {
        let mut d = base.clone();
        // Row 0 with ghost ζ_{−1} = ζ_1 − 2hk ζ_0, halved: ((1 + hk)/h² + V0/2) ζ_0 − ζ_1/h².
        d[0] = (1.0 + h * k) / (h * h) + 0.5 * pot[0];
        lowest(&d, e, 0.5)
    };
    let mu0 = mu(0.0);
    if mu0 >= 0.0 {
        return Ok(None);
    }
    let k_hi = (-mu0).sqrt() + 1.0;
    bracketed_root(|k| mu(k) + k * k, 0.0, k_hi, 1e-13, 0.0)
        .map(Some)
        .ok_or_else(|| TheoryError::Numerics(format!("no k with mu(k) = -k^2 at lambda {lambda}, f {f}")))
}

/// Log-spaced f from 1e-5 to 0.99 (the windows where solutions exist are narrow and move to
/// small f as Λ grows).
pub fn f_scan(points: usize) -> Vec<f64> {
    let (a, b) = (1e-5f64.ln(), 0.99f64.ln());
    (0..points).map(|i| (a + (b - a) * i as f64 / (points - 1).max(1) as f64).exp()).collect()
}

/// The largest marginal k over f at fixed Λ (golden-section search around the best point of
/// a log-spaced scan of `scan` points), with the f where it occurs.
pub fn k_max(lambda: f64, scan: usize) -> Result<Option<(f64, f64)>, TheoryError> {
    let fs = f_scan(scan);
    let mut best: Option<(usize, f64)> = None;
    for (i, &f) in fs.iter().enumerate() {
        if let Some(k) = k_shooting(lambda, f)?
            && best.is_none_or(|b| k > b.1)
        {
            best = Some((i, k));
        }
    }
    let Some((i, _)) = best else { return Ok(None) };
    let (mut a, mut b) = (fs[i.saturating_sub(1)], fs[(i + 1).min(fs.len() - 1)]);
    let kf = |f: f64| k_shooting(lambda, f).ok().flatten().unwrap_or(0.0);
    let phi = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - phi * (b - a), a + phi * (b - a));
    let (mut fc, mut fd) = (kf(c), kf(d));
    for _ in 0..40 {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - phi * (b - a);
            fc = kf(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + phi * (b - a);
            fd = kf(d);
        }
    }
    let f = 0.5 * (a + b);
    Ok(Some((kf(f), f)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Q'/F against a numerical derivative of Q(z) = Q̃ √(z−1) divided by F = F̃/√(z−1).
    #[test]
    fn potential_matches_numerical_derivative() {
        for &z in &[1.001f64, 1.3, 2.0, 10.0] {
            let q = |z: f64| Grossman::q_tilde(0.5 * (z - 1.0).ln()) * (z - 1.0).sqrt();
            let h = 1e-6 * (z - 1.0);
            let dq = (q(z + h) - q(z - h)) / (2.0 * h);
            let y = 0.5 * (z - 1.0).ln();
            let fz = Grossman::f_tilde(y) / (z - 1.0).sqrt();
            assert!((q_prime_over_f(y) / (dq / fz) - 1.0).abs() < 1e-6, "z = {z}");
        }
    }

    /// The two methods agree to 1e-4 in k where a solution exists, and agree on where it does not.
    #[test]
    fn shooting_and_matrix_agree() {
        let mut found = 0;
        // Inside the windows where solutions exist (including k near 0 at a window's edge), and
        // outside them.
        for &(lam, f) in &[
            (5e4, 0.012),
            (5e4, 0.015),
            (1e5, 0.01),
            (1e5, 0.012),
            (1e6, 0.004),
            (1e6, 0.008),
            (5e4, 0.1),
            (1e5, 0.6),
            (1e3, 0.3),
        ] {
            let a = k_shooting(lam, f).unwrap();
            let b = k_matrix(lam, f, 100_000).unwrap();
            match (a, b) {
                (Some(a), Some(b)) => {
                    found += 1;
                    assert!((a - b).abs() < 1e-4, "lambda {lam} f {f}: {a} vs {b}");
                }
                (None, None) => {}
                other => panic!("lambda {lam} f {f}: methods disagree on existence: {other:?}"),
            }
        }
        assert!(found >= 6, "the test must compare existing solutions");
    }

    /// The study's conclusion: k_max stays below 1 (no integer mode can go unstable: the
    /// circular cluster is stable) and grows slowly with Λ.
    #[test]
    fn k_max_stays_below_one_and_grows_slowly() {
        // The three Λ are independent: computed side by side (this is the unit tests' longest).
        let lambdas = [5e4, 1e6, 1e8];
        let found: Vec<(f64, f64)> = std::thread::scope(|s| {
            let hs: Vec<_> = lambdas.iter().map(|&lam| s.spawn(move || k_max(lam, 240))).collect();
            hs.into_iter().map(|h| h.join().unwrap().unwrap().expect("a window of solutions exists")).collect()
        });
        let mut prev = 0.0;
        for (&lam, &(k, f)) in lambdas.iter().zip(&found) {
            eprintln!("lambda {lam:e}: k_max = {k:.5} at f = {f:.5}");
            assert!(k < 1.0 && k > prev, "lambda {lam}: k_max {k} (previous {prev})");
            prev = k;
        }
    }
}
