//! Generic numerical tools for the theory: an adaptive Dormand–Prince 5(4) integrator, a
//! bracketing root finder, and a bordered tridiagonal solver.

/// Dormand–Prince 5(4) coefficients (Hairer, Nørsett & Wanner, Solving ODEs I, Table 5.2).
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
const B5: [f64; 7] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
const B4: [f64; 7] =
    [5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0];

/// Failure of an ODE integration.
#[derive(Debug, Clone, PartialEq)]
pub struct OdeFailure {
    /// Where it stopped.
    pub t: f64,
    /// Why.
    pub why: String,
}

/// Integrates y' = f(t, y) from `t0` to each of the increasing `stops`, with relative and
/// absolute tolerance `tol`, calling `out(k, y)` at stop k. `f` may return false to abort.
///
/// Dormand–Prince 5(4) with PI step control (Hairer, Nørsett & Wanner, *Solving ODEs I*,
/// §II.4). Kept in the crate rather than taken from an ODE crate because the shooting needs a
/// right-hand side that can refuse a step (the log variable leaving its domain: the step is
/// rejected and shrunk, not an error), exact stops at prescribed r (no interpolation), and a
/// const-generic state on the stack for millions of calls; about 90 lines, tested against the
/// harmonic oscillator to the tolerance.
pub fn dopri5<const N: usize>(
    mut f: impl FnMut(f64, &[f64; N], &mut [f64; N]) -> bool,
    t0: f64,
    y0: [f64; N],
    stops: &[f64],
    tol: f64,
    mut out: impl FnMut(usize, &[f64; N]),
) -> Result<[f64; N], OdeFailure> {
    let mut t = t0;
    let mut y = y0;
    let span = stops.last().copied().unwrap_or(t0) - t0;
    let mut h = (span * 1e-4).max(1e-12);
    let mut k = [[0.0; N]; 7];
    let mut steps = 0u64;
    for (si, &stop) in stops.iter().enumerate() {
        while t < stop {
            steps += 1;
            if steps > 50_000_000 {
                return Err(OdeFailure { t, why: "too many steps".into() });
            }
            let hh = h.min(stop - t);
            let last = hh == stop - t;
            let mut defined = true;
            for s in 0..7 {
                let mut ys = y;
                for (j, kj) in k.iter().enumerate().take(s) {
                    for i in 0..N {
                        ys[i] += hh * A[s][j] * kj[i];
                    }
                }
                let mut ks = [0.0; N];
                if !f(t + C[s] * hh, &ys, &mut ks) {
                    defined = false;
                    break;
                }
                k[s] = ks;
            }
            if !defined {
                // A trial stage left the domain (an over-long step): reject and shrink. At the
                // current point itself the right-hand side is a genuine failure.
                if s_at_point_undefined(&mut f, t, &y) {
                    return Err(OdeFailure { t, why: "right-hand side undefined".into() });
                }
                h = hh * 0.25;
                if h < 1e-300 {
                    return Err(OdeFailure { t, why: "step size underflow".into() });
                }
                continue;
            }
            let mut y5 = y;
            let mut err: f64 = 0.0;
            for i in 0..N {
                let mut d5 = 0.0;
                let mut d4 = 0.0;
                for s in 0..7 {
                    d5 += B5[s] * k[s][i];
                    d4 += B4[s] * k[s][i];
                }
                y5[i] += hh * d5;
                let sc = tol * (1.0 + y[i].abs().max(y5[i].abs()));
                err = err.max((hh * (d5 - d4)).abs() / sc);
            }
            if !err.is_finite() {
                h = hh * 0.1;
                if h < 1e-300 {
                    return Err(OdeFailure { t, why: "step size underflow".into() });
                }
                continue;
            }
            if err <= 1.0 {
                t = if last { stop } else { t + hh };
                y = y5;
            }
            let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
            h = hh * factor;
            if h < 1e-16 * t.abs().max(1.0) && err > 1.0 {
                return Err(OdeFailure { t, why: "step size underflow".into() });
            }
        }
        out(si, &y);
    }
    Ok(y)
}

fn s_at_point_undefined<const N: usize>(
    f: &mut impl FnMut(f64, &[f64; N], &mut [f64; N]) -> bool,
    t: f64,
    y: &[f64; N],
) -> bool {
    let mut d = [0.0; N];
    !f(t, y, &mut d)
}

/// Root of a continuous function bracketed by `lo`, `hi` (f(lo)·f(hi) ≤ 0), by bisection
/// safeguarded secant (Illinois variant of regula falsi), to |hi − lo| ≤ xtol or |f| ≤ ftol.
/// (About 40 lines, kept in the crate: the Illinois halving keeps the bracket from stalling on
/// the steep, one-sided mismatch of the shooting, and the caller controls both tolerances.)
pub fn bracketed_root(mut f: impl FnMut(f64) -> f64, mut lo: f64, mut hi: f64, xtol: f64, ftol: f64) -> Option<f64> {
    let mut flo = f(lo);
    let mut fhi = f(hi);
    if flo == 0.0 {
        return Some(lo);
    }
    if fhi == 0.0 {
        return Some(hi);
    }
    if (flo * fhi).is_nan() || flo * fhi >= 0.0 {
        return None;
    }
    let mut side = 0i8;
    for _ in 0..400 {
        let mut x = (lo * fhi - hi * flo) / (fhi - flo);
        if !x.is_finite() || x <= lo.min(hi) || x >= lo.max(hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x);
        if fx.abs() <= ftol || (hi - lo).abs() <= xtol {
            return Some(x);
        }
        if fx * fhi < 0.0 {
            lo = hi;
            flo = fhi;
            hi = x;
            fhi = fx;
            if side == -1 {
                flo *= 0.5;
            }
            side = -1;
        } else {
            hi = x;
            fhi = fx;
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    Some(0.5 * (lo + hi))
}

/// Solves a tridiagonal system (sub `a`, diagonal `b`, super `c`, right side `d`, all of
/// length n; `a[0]` and `c[n−1]` unused) by the Thomas algorithm. Returns None if a pivot vanishes.
/// (O(n) and a dozen lines; a dense or banded solver from nalgebra would be O(n²) storage for
/// the 10⁵-node grids of the finite-difference checks.)
pub fn tridiagonal(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> Option<Vec<f64>> {
    let n = b.len();
    let mut cp = vec![0.0; n];
    let mut dp = vec![0.0; n];
    let mut m = b[0];
    if m == 0.0 {
        return None;
    }
    cp[0] = c[0] / m;
    dp[0] = d[0] / m;
    for i in 1..n {
        m = b[i] - a[i] * cp[i - 1];
        if m == 0.0 || !m.is_finite() {
            return None;
        }
        cp[i] = if i + 1 < n { c[i] / m } else { 0.0 };
        dp[i] = (d[i] - a[i] * dp[i - 1]) / m;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = dp[n - 1];
    for i in (0..n - 1).rev() {
        x[i] = dp[i] - cp[i] * x[i + 1];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dopri5_integrates_oscillator_to_tolerance() {
        // y'' = −y from (1, 0): y(t) = cos t.
        let stops: Vec<f64> = (1..=10).map(|k| k as f64).collect();
        let mut max_err: f64 = 0.0;
        dopri5(
            |_, y: &[f64; 2], d| {
                d[0] = y[1];
                d[1] = -y[0];
                true
            },
            0.0,
            [1.0, 0.0],
            &stops,
            1e-12,
            |k, y| max_err = max_err.max((y[0] - stops[k].cos()).abs()),
        )
        .unwrap();
        assert!(max_err < 1e-10, "{max_err}");
    }

    #[test]
    fn root_and_tridiagonal() {
        let r = bracketed_root(|x| x * x * x - 2.0, 0.0, 2.0, 1e-15, 0.0).unwrap();
        assert!((r - 2f64.cbrt()).abs() < 1e-14);
        // [2 1 0; 1 2 1; 0 1 2] x = [3 4 3] → x = [1 1 1].
        let x = tridiagonal(&[0.0, 1.0, 1.0], &[2.0, 2.0, 2.0], &[1.0, 1.0, 0.0], &[3.0, 4.0, 3.0]).unwrap();
        for v in x {
            assert!((v - 1.0).abs() < 1e-15);
        }
    }
}
