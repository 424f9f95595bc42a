//! Reading a calibration's measured points at any N: log–log interpolation between the
//! measured N, and the nearest measurement carried beyond them.

/// A value read off measured points at some N, and how it was obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lookup {
    /// The value.
    pub value: f64,
    /// Measured N it was read from: (below, above); equal when measured at N itself.
    pub from: (usize, usize),
    /// Outside the measured range (the end point's value or law carried on).
    pub extrapolated: bool,
}

/// Piecewise power law through `points` (N, y > 0), sorted here: linear in ln N – ln y
/// between neighbours; outside the range the nearest end's value, marked extrapolated (the
/// caller may apply a physical law instead). `None` when there are no points.
pub fn loglog(points: &[(usize, f64)], n: usize) -> Option<Lookup> {
    let mut p: Vec<(usize, f64)> = points.iter().copied().filter(|&(_, y)| y.is_finite() && y > 0.0).collect();
    p.sort_by_key(|&(n, _)| n);
    p.dedup_by_key(|q| q.0);
    let (first, last) = (*p.first()?, *p.last()?);
    if n <= first.0 {
        return Some(Lookup { value: first.1, from: (first.0, first.0), extrapolated: n < first.0 });
    }
    if n >= last.0 {
        return Some(Lookup { value: last.1, from: (last.0, last.0), extrapolated: n > last.0 });
    }
    let i = p.iter().position(|&(m, _)| m >= n).expect("inside the range");
    let (a, b) = (p[i - 1], p[i]);
    if b.0 == n {
        return Some(Lookup { value: b.1, from: (n, n), extrapolated: false });
    }
    let s = ((n as f64).ln() - (a.0 as f64).ln()) / ((b.0 as f64).ln() - (a.0 as f64).ln());
    let value = (a.1.ln() + s * (b.1.ln() - a.1.ln())).exp();
    Some(Lookup { value, from: (a.0, b.0), extrapolated: false })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loglog_returns_measured_points_and_power_laws_between() {
        // y = 3 N² through N = 10 and 1000: exact at N = 100 (a power law is a line in log-log).
        let p = [(1000, 3e6), (10, 300.0)];
        let mid = loglog(&p, 100).unwrap();
        approx::assert_relative_eq!(mid.value, 3e4, max_relative = 1e-12);
        assert_eq!(mid.from, (10, 1000));
        assert!(!mid.extrapolated);
        assert_eq!(loglog(&p, 10).unwrap().value, 300.0);
        let out = loglog(&p, 5000).unwrap();
        assert!(out.extrapolated && out.value == 3e6 && out.from == (1000, 1000));
        assert!(loglog(&[], 5).is_none());
    }
}
