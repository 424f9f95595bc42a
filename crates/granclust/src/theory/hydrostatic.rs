//! Azimuthally symmetric hydrostatic profiles by two independent methods: shooting on the
//! core value with an adaptive Runge–Kutta integrator, and a finite-difference Newton solve
//! with Richardson extrapolation. Both work in the log variable y of
//! [`crate::theory::constitutive`].

use super::constitutive::Reduced;
use super::numerics::{bracketed_root, dopri5, tridiagonal};
use crate::error::TheoryError;

/// A solved profile on a grid of r/R.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Profile {
    /// Which constitutive relation.
    pub relation: &'static str,
    /// Λ.
    pub lambda: f64,
    /// Mean density f = n̄/n_c.
    pub f: f64,
    /// r/R.
    pub r: Vec<f64>,
    /// y = ln s at each r.
    pub y: Vec<f64>,
    /// n/n_c at each r.
    pub density: Vec<f64>,
    /// T/T0 at each r.
    pub temperature: Vec<f64>,
    /// y at the centre.
    pub y_centre: f64,
    /// n/n_c at the centre (the maximum).
    pub n_max_over_nc: f64,
    /// 1 − n_max/n_c computed from y without cancellation (Grossman: (z−1)/z); 0 once it
    /// underflows, see `log10_one_minus_n_max_over_nc`.
    pub one_minus_n_max_over_nc: f64,
    /// log₁₀(1 − n_max/n_c), finite even where the difference underflows (Grossman:
    /// (2 y0 − ln(1 + e^{2 y0}))/ln 10).
    pub log10_one_minus_n_max_over_nc: f64,
    /// p/(n_c T0).
    pub pressure_over_nc_t0: f64,
    /// |2∫₀¹ r n/n_c dr − f| / f.
    pub normalization_residual: f64,
    /// Method used.
    pub method: &'static str,
}

/// Checks (Λ, f) before any work.
pub fn check_inputs(lambda: f64, f: f64) -> Result<(), TheoryError> {
    if !(lambda.is_finite() && (0.0..=1e12).contains(&lambda)) {
        return Err(TheoryError::Input(format!("lambda = {lambda}: must be a finite number in [0, 1e12]")));
    }
    if !(f.is_finite() && f > 0.0 && f < 1.0) {
        return Err(TheoryError::Input(format!(
            "f = {f}: the mean density over close packing must be in (0, 1) (f >= 1 cannot fit in the box)"
        )));
    }
    Ok(())
}

/// The state (y, w = r P y') near the centre, from the series y ≈ y0 + Λ S0 r²/(4 P0),
/// w ≈ Λ S0 r²/2 (the ODE is singular at r = 0, so integrations start at small r).
pub fn centre_series<C: Reduced>(c: &C, y0: f64, r: f64) -> (f64, f64) {
    let s0 = c.s(y0);
    (y0 + 0.25 * c.lambda() * s0 / c.p(y0) * r * r, 0.5 * c.lambda() * s0 * r * r)
}

/// The hydrostatic ODE as a first-order system in r: y' = w/(r P), w' = r Λ S − w y'
/// (y held below the relation's dilute end).
#[inline]
pub fn rhs<C: Reduced>(c: &C, r: f64, y: f64, w: f64) -> (f64, f64) {
    let y = y.min(c.y_max());
    let yp = w / (r * c.p(y));
    (yp, r * c.lambda() * c.s(y) - w * yp)
}

/// Integrates the IVP from the centre value y0 to the output radii; returns y at each
/// output and J = 2∫₀¹ r n/n_c dr / f.
fn integrate<C: Reduced>(c: &C, y0: f64, f: f64, r_out: &[f64], tol: f64) -> Result<(Vec<f64>, f64), TheoryError> {
    // Start where the series is accurate (Λ S0 r²/P0 ≪ 1); J ≈ n0 r²/f there.
    let k2 = c.lambda() * c.s(y0) / c.p(y0);
    let rs = 1e-6 * (1.0f64).min(1.0 / k2.max(1e-300).sqrt());
    let ymax = c.y_max();
    let (ys0, ws0) = centre_series(c, y0, rs);
    let y_start = [ys0, ws0, c.density(y0) * rs * rs / f];
    let mut ys = vec![f64::NAN; r_out.len()];
    // Output radii below the start radius take the series value.
    let first = r_out.partition_point(|&r| r <= rs);
    for (k, &r) in r_out[..first].iter().enumerate() {
        ys[k] = centre_series(c, y0, r).0;
    }
    let end = dopri5(
        |r, u: &[f64; 3], du| {
            (du[0], du[1]) = rhs(c, r, u[0], u[1]);
            du[2] = 2.0 * r * c.density(u[0].min(ymax)) / f;
            du[0].is_finite() && du[1].is_finite() && du[2].is_finite()
        },
        rs,
        y_start,
        &r_out[first..],
        tol,
        |k, u| ys[first + k] = u[0].min(ymax),
    )
    .map_err(|e| TheoryError::Numerics(format!("shooting from y0 = {y0}: {} at r = {}", e.why, e.t)))?;
    Ok((ys, end[2]))
}

/// Output grid: n + 1 points uniform in r/R from 0 to 1 (the solvers integrate adaptively
/// between them, so the core needs no extra points).
pub fn default_grid(n: usize) -> Vec<f64> {
    (0..=n).map(|k| k as f64 / n as f64).collect()
}

fn finish<C: Reduced>(c: &C, f: f64, r: Vec<f64>, y: Vec<f64>, residual: f64, method: &'static str) -> Profile {
    let density: Vec<f64> = y.iter().map(|&v| c.density(v)).collect();
    let tw = c.temperature_scale(*y.last().expect("grid has points"));
    let temperature: Vec<f64> = y.iter().map(|&v| c.temperature_scale(v) / tw).collect();
    let y0 = y[0];
    Profile {
        relation: c.name(),
        lambda: c.lambda(),
        f,
        n_max_over_nc: c.density(y0),
        one_minus_n_max_over_nc: c.one_minus_density(y0),
        log10_one_minus_n_max_over_nc: c.log10_one_minus_density(y0),
        pressure_over_nc_t0: c.pressure_over_nc_t0(*y.last().expect("grid has points")),
        normalization_residual: residual,
        y_centre: y0,
        r,
        y,
        density,
        temperature,
        method,
    }
}

/// Shooting: find the centre value y0 for which the profile holds mean density f, to a
/// relative normalisation residual below 1e-11.
pub fn shoot<C: Reduced>(c: &C, f: f64, r_out: &[f64]) -> Result<Profile, TheoryError> {
    check_inputs(c.lambda(), f)?;
    let tol = 1e-13;
    let mismatch = |y0: f64| -> f64 {
        match integrate(c, y0, f, &[1.0], tol) {
            Ok((_, j)) => j - 1.0,
            Err(_) => f64::NAN,
        }
    };
    // A uniform state at f is the upper bracket (the real centre is denser); step down, doubling.
    let y_hi = c.y_of_density(f);
    let g_hi = mismatch(y_hi);
    if g_hi.is_nan() || g_hi > 0.0 {
        return Err(TheoryError::Numerics(format!("no upper bracket at y0 = {y_hi} (mismatch {g_hi})")));
    }
    let mut step = 1.0;
    let mut y_lo = y_hi - step;
    let mut g_lo = mismatch(y_lo);
    while g_lo.is_nan() || g_lo <= 0.0 {
        step *= 2.0;
        y_lo = y_hi - step;
        if step > 1e7 {
            return Err(TheoryError::Numerics(format!("no lower bracket down to y0 = {y_lo}")));
        }
        g_lo = mismatch(y_lo);
        if g_lo.is_nan() {
            return Err(TheoryError::Numerics(format!("integration failed at y0 = {y_lo}")));
        }
    }
    let y0 = bracketed_root(
        |y| {
            let g = mismatch(y);
            if g.is_nan() { f64::INFINITY } else { g }
        },
        y_lo,
        y_hi,
        1e-15 * (1.0 + y_lo.abs()),
        1e-12,
    )
    .ok_or_else(|| TheoryError::Numerics("root finding on the centre value failed".into()))?;
    let (y, j) = integrate(c, y0, f, r_out, tol)?;
    Ok(finish(c, f, r_out.to_vec(), y, (j - 1.0).abs(), "shooting"))
}

/// Finite differences on a uniform grid of `m` intervals: conservative second-order stencil
/// for (1/r)(r P y')' + P y'² = Λ S, the centre by symmetry (y_{−1} = y_1, (1/r)(r q)' → 2q'),
/// and the normalisation (trapezoid) as the last equation closing the system. Newton with a
/// bordered tridiagonal solve; the start is found by continuation in Λ from the uniform state.
fn fd_solve<C: Reduced>(c: &C, f: f64, m: usize, guess: Option<&[f64]>) -> Result<Vec<f64>, TheoryError> {
    let h = 1.0 / m as f64;
    let r: Vec<f64> = (0..=m).map(|i| i as f64 * h).collect();
    let lam = c.lambda();
    let mut y: Vec<f64> = match guess {
        Some(g) => g.to_vec(),
        None => vec![c.y_of_density(f); m + 1],
    };
    // Trapezoid weights of J = 2 ∫ r n dr / f.
    let wt: Vec<f64> = (0..=m).map(|i| 2.0 * r[i] * h * if i == 0 || i == m { 0.5 } else { 1.0 } / f).collect();
    let eps_d = 1e-7;
    for _iter in 0..100 {
        // Residuals of nodes 0..m−1 and the normalisation; Jacobian by finite differences of
        // the local stencil (each residual depends on y_{i−1}, y_i, y_{i+1} only).
        let res = |y: &[f64], i: usize| -> f64 {
            if i == 0 {
                // At r = 0: 2 (P y')' + P y'² = Λ S with y' = 0, (P y')' = P y''; y'' = 2(y1 − y0)/h².
                let p = c.p(y[0]);
                2.0 * p * 2.0 * (y[1] - y[0]) / (h * h) - lam * c.s(y[0])
            } else {
                let pp = 0.5 * (c.p(y[i]) + c.p(y[i + 1]));
                let pm = 0.5 * (c.p(y[i]) + c.p(y[i - 1]));
                let rp = r[i] + 0.5 * h;
                let rm = r[i] - 0.5 * h;
                let div = (rp * pp * (y[i + 1] - y[i]) - rm * pm * (y[i] - y[i - 1])) / (r[i] * h * h);
                let d1 = (y[i + 1] - y[i - 1]) / (2.0 * h);
                div + c.p(y[i]) * d1 * d1 - lam * c.s(y[i])
            }
        };
        let norm = |y: &[f64]| -> f64 { y.iter().zip(&wt).map(|(&v, &w)| w * c.density(v)).sum::<f64>() - 1.0 };
        let mut rvec: Vec<f64> = (0..m).map(|i| res(&y, i)).collect();
        let rn = norm(&y);
        // Tridiagonal part: rows 0..m−1 in unknowns 0..m−1; column m enters row m−1 only.
        let (mut a, mut b, mut cc) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let mut col_m = 0.0;
        for i in 0..m {
            for (j, slot) in [(i.wrapping_sub(1), 0), (i, 1), (i + 1, 2)] {
                if j > m {
                    continue;
                }
                let dy = eps_d * (1.0 + y[j].abs());
                let mut yp = y.clone();
                yp[j] += dy;
                let d = (res(&yp, i) - rvec[i]) / dy;
                match slot {
                    0 => a[i] = d,
                    1 => b[i] = d,
                    _ if j == m => col_m = d,
                    _ => cc[i] = d,
                }
            }
        }
        // Normalisation row: dJ/dy_j = w_j dn/dy.
        let dn: Vec<f64> = (0..=m)
            .map(|j| {
                let dy = eps_d * (1.0 + y[j].abs());
                wt[j] * (c.density(y[j] + dy) - c.density(y[j])) / dy
            })
            .collect();
        // Solve J δ = −R: δ_{0..m−1} = u + v δ_m with T u = −R, T v = −col_m e_{m−1}.
        for v in rvec.iter_mut() {
            *v = -*v;
        }
        let u = tridiagonal(&a, &b, &cc, &rvec).ok_or_else(|| TheoryError::Numerics("singular Jacobian".into()))?;
        let mut e = vec![0.0; m];
        e[m - 1] = -col_m;
        let v = tridiagonal(&a, &b, &cc, &e).ok_or_else(|| TheoryError::Numerics("singular Jacobian".into()))?;
        let su: f64 = (0..m).map(|j| dn[j] * u[j]).sum();
        let sv: f64 = (0..m).map(|j| dn[j] * v[j]).sum();
        let dm = (-rn - su) / (sv + dn[m]);
        let mut step: Vec<f64> = (0..m).map(|j| u[j] + v[j] * dm).collect();
        step.push(dm);
        // Damped update: at most 2 in y per iteration. Converged when the Newton step is at
        // round-off level (residuals carry 1/h² and cannot fall to round-off themselves).
        let big = step.iter().fold(0.0f64, |acc, s| acc.max(s.abs()));
        let ybig = y.iter().fold(0.0f64, |acc, v| acc.max(v.abs()));
        let mut damp: f64 = if big > 2.0 { 2.0 / big } else { 1.0 };
        // Keep every node on the physical side of a near-vacuum density (the Enskog
        // coefficients diverge as ν → 0): move at most 90 % of the way to that cap.
        let cap = c.y_of_density(1e-9 * f);
        for (yi, s) in y.iter().zip(&step) {
            if *s > 0.0 && yi + damp * s > cap {
                damp = damp.min(0.9 * (cap - yi) / s);
            }
        }
        for (yi, s) in y.iter_mut().zip(&step) {
            *yi = (*yi + damp * s).min(c.y_max());
        }
        if big < 1e-12 * (1.0 + ybig) {
            return Ok(y);
        }
        if y.iter().any(|v| !v.is_finite()) {
            return Err(TheoryError::Numerics("finite-difference Newton diverged".into()));
        }
    }
    Err(TheoryError::Numerics("finite-difference Newton did not converge in 100 iterations".into()))
}

/// The finite-difference method with continuation in Λ and Richardson extrapolation
/// (grids of m and 2m intervals; the error is O(h²), so (4 y_{2m} − y_m)/3 is O(h⁴)).
/// Returns the profile on the grid of m intervals.
pub fn finite_difference<C: Reduced + Clone>(
    c: &C,
    f: f64,
    m: usize,
    with_lambda: impl Fn(&C, f64) -> C,
) -> Result<Profile, TheoryError> {
    check_inputs(c.lambda(), f)?;
    let target = c.lambda();
    // Continuation from Λ = min(1, target) upward by factors of 3.
    let mut lams = vec![];
    let mut l = target.min(1.0);
    while l < target {
        lams.push(l);
        l *= 3.0;
    }
    lams.push(target);
    let mut guess_m: Option<Vec<f64>> = None;
    for &l in &lams {
        let cl = with_lambda(c, l);
        guess_m = Some(fd_solve(&cl, f, m, guess_m.as_deref())?);
    }
    let ym = guess_m.expect("at least one continuation step");
    // Fine grid started from the interpolated coarse solution.
    let mut g2 = vec![0.0; 2 * m + 1];
    for i in 0..=m {
        g2[2 * i] = ym[i];
        if i < m {
            g2[2 * i + 1] = 0.5 * (ym[i] + ym[i + 1]);
        }
    }
    let y2 = fd_solve(c, f, 2 * m, Some(&g2))?;
    // Richardson on the density (the quantity compared), mapped back to y through the coarse grid.
    let r: Vec<f64> = (0..=m).map(|i| i as f64 / m as f64).collect();
    let y: Vec<f64> = (0..=m).map(|i| (4.0 * y2[2 * i] - ym[i]) / 3.0).collect();
    let mut p = finish(c, f, r, y, 0.0, "finite_difference");
    // The residual of the fine grid's own (trapezoid) normalisation, which Newton enforces.
    let h2 = 0.5 / m as f64;
    let sum: f64 = y2
        .iter()
        .enumerate()
        .map(|(k, &v)| (if k == 0 || k == 2 * m { 0.5 } else { 1.0 }) * (k as f64 * h2) * c.density(v))
        .sum();
    p.normalization_residual = (2.0 * sum * h2 / f - 1.0).abs();
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::constitutive::{Enskog, Grossman};

    fn max_diff(a: &Profile, b: &Profile, stride: usize) -> f64 {
        (0..a.r.len()).map(|k| (a.density[k] - b.density[k * stride]).abs()).fold(0.0, f64::max)
    }

    /// Λ → 0: no dissipation, the uniform profile n/n_c = f, T = T0.
    #[test]
    fn vanishing_lambda_gives_the_uniform_profile() {
        for &f in &[1e-4, 0.3, 0.99] {
            let p = shoot(&Grossman { lambda: 1e-9 }, f, &default_grid(50)).unwrap();
            for (n, t) in p.density.iter().zip(&p.temperature) {
                assert!((n / f - 1.0).abs() < 1e-8 && (t - 1.0).abs() < 1e-8, "f = {f}: n = {n}, T = {t}");
            }
            let e = shoot(&Enskog { lambda: 1e-9, eps: 0.9 }, f, &default_grid(50)).unwrap();
            assert!(e.density.iter().all(|n| (n / f - 1.0).abs() < 1e-8));
        }
    }

    /// Shooting and finite differences (Richardson-extrapolated, 2000 and 4000 intervals) agree
    /// to 1e-6 in n/n_c over Λ ≤ 10⁶ and 10⁻⁴ ≤ f ≤ 0.99, for both relations. (At Λ = 10⁸ the
    /// boundary layer, of width ~1/√(0.05 Λ) ≈ 5e-4 R, is finer than a uniform grid of 4000
    /// resolves; shooting alone covers it.)
    #[test]
    fn two_methods_agree_over_the_working_range() {
        let grid = default_grid(100);
        for &lam in &[1.0, 1e2, 1e4, 1e6] {
            for &f in &[1e-4, 0.01, 0.1, 0.5, 0.9, 0.99] {
                let g = Grossman { lambda: lam };
                let s = shoot(&g, f, &grid).unwrap();
                let d = finite_difference(&g, f, 2000, |_, l| Grossman { lambda: l }).unwrap();
                let diff = max_diff(&s, &d, 20);
                assert!(diff < 1e-6, "grossman lambda {lam} f {f}: {diff:e}");
            }
        }
        for &(r, f) in &[(10.0, 0.1), (100.0, 0.0765), (100.0, 0.5), (300.0, 0.2)] {
            let e = Enskog::from_system(r, 0.888);
            let s = shoot(&e, f, &grid).unwrap();
            let d = finite_difference(&e, f, 2000, |c, l| Enskog { lambda: l, eps: c.eps })
                .unwrap_or_else(|err| panic!("enskog R {r} f {f}: {err} (shooting y0 {})", s.y_centre));
            let diff = max_diff(&s, &d, 20);
            assert!(diff < 1e-6, "enskog R {r} f {f}: {diff:e}");
        }
    }

    /// The corners of the range: Λ from 1 to 10⁸, f from 10⁻⁴ to 0.99. No NaN, normalisation
    /// residual ≤ 1e-10, Grossman density never above close packing, the core resolved in y
    /// even where 1 − n/n_c underflows (y0 ≈ −2150 at Λ = 10⁸, f = 0.99).
    #[test]
    fn extremes_are_finite_normalised_and_resolved() {
        let grid = default_grid(200);
        for &lam in &[1.0, 1e8] {
            for &f in &[1e-4, 0.99] {
                let p = shoot(&Grossman { lambda: lam }, f, &grid).unwrap();
                assert!(p.normalization_residual <= 1e-10, "{lam} {f}: {}", p.normalization_residual);
                assert!(p.density.iter().chain(&p.temperature).chain(&p.y).all(|v| v.is_finite()));
                assert!(p.density.iter().all(|&n| n <= 1.0 && n > 0.0));
                assert!(p.temperature.windows(2).all(|w| w[1] >= w[0] - 1e-12), "T rises towards the wall");
            }
        }
        let p = shoot(&Grossman { lambda: 1e8 }, 0.99, &grid).unwrap();
        assert!(p.y_centre < -2000.0 && p.y_centre.is_finite());
    }

    /// The study: Enskog-type relations predict densities above close packing at large N,
    /// Grossman's never do. Seed system R = 100, ε = 0.888.
    #[test]
    fn enskog_exceeds_close_packing_grossman_does_not() {
        let grid = default_grid(100);
        for &f in &[0.1, 0.3, 0.6] {
            let g = shoot(&Grossman::from_system(100.0, 0.888), f, &grid).unwrap();
            let e = shoot(&Enskog::from_system(100.0, 0.888), f, &grid).unwrap();
            assert!(g.n_max_over_nc <= 1.0);
            assert!(e.n_max_over_nc > 1.05, "f = {f}: Enskog n_max/n_c = {}", e.n_max_over_nc);
        }
    }

    #[test]
    fn bad_inputs_are_refused() {
        let g = Grossman { lambda: 10.0 };
        for f in [0.0, 1.0, 1.5, -0.1, f64::NAN] {
            assert!(shoot(&g, f, &default_grid(10)).unwrap_err().to_string().contains("f = "));
        }
        assert!(
            shoot(&Grossman { lambda: f64::NAN }, 0.5, &default_grid(10)).unwrap_err().to_string().contains("lambda")
        );
    }
}
