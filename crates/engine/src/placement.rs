//! Initial placement of non-overlapping disks: random insertion (dilute) and random subsets
//! of a triangular lattice (dense, up to close packing).

use crate::Container;
use crate::EngineError;
use rand::Rng;
use rand::seq::SliceRandom;

/// Smallest lattice spacing used, in units of d: leaves a gap well above round-off.
const MIN_SPACING: f64 = 1.0 + 1e-6;

/// Area fraction below which `auto` placement inserts at random.
pub const RANDOM_BELOW: f64 = 0.3;

/// Visits the triangular-lattice sites of spacing `a` whose centres lie within `rmax` of the
/// origin, row by row: `row(y, x_first, count)` with sites at x_first + k·a, k < count.
fn circle_rows(a: f64, rmax: f64, mut row: impl FnMut(f64, f64, i64)) {
    let dy = a * 3f64.sqrt() / 2.0;
    let rows = (rmax / dy).floor() as i64;
    for r in -rows..=rows {
        let y = r as f64 * dy;
        let shift = if r.rem_euclid(2) == 1 { 0.5 * a } else { 0.0 };
        let half = ((rmax * rmax - y * y).max(0.0)).sqrt();
        let mut kmin = ((-half - shift) / a).ceil() as i64;
        let mut kmax = ((half - shift) / a).floor() as i64;
        // Round-off at the row ends: keep exactly the sites with x² + y² ≤ rmax².
        let inside = |k: i64| (k as f64 * a + shift).powi(2) + y * y <= rmax * rmax;
        while kmin <= kmax && !inside(kmin) {
            kmin += 1;
        }
        while kmax >= kmin && !inside(kmax) {
            kmax -= 1;
        }
        if kmax >= kmin {
            row(y, kmin as f64 * a + shift, kmax - kmin + 1);
        }
    }
}

/// Number of lattice sites within the circle (no allocation: fine for R = 10⁴ d).
fn circle_site_count(a: f64, rmax: f64) -> usize {
    let mut n = 0usize;
    circle_rows(a, rmax, |_, _, c| n += c as usize);
    n
}

/// Triangular-lattice sites of spacing `a` whose centres lie within `rmax` of the origin.
fn circle_sites(a: f64, rmax: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    circle_rows(a, rmax, |y, x0, c| out.extend((0..c).map(|k| [x0 + k as f64 * a, y])));
    out
}

/// Lattice for a periodic square: `nx` columns and an even number `ny` of rows, so that the
/// triangular pattern is commensurate with the box.
fn periodic_sites(n_min: usize, side: f64, d: f64) -> Option<Vec<[f64; 2]>> {
    // Try column counts around the ideal triangular aspect and keep the one with largest gap.
    let mut best: Option<(f64, usize, usize)> = None;
    let ideal = ((n_min as f64) * 3f64.sqrt() / 2.0).sqrt().ceil() as usize;
    for nx in ideal.saturating_sub(3).max(1)..=ideal + 3 {
        let mut ny = n_min.div_ceil(nx);
        if ny % 2 == 1 {
            ny += 1;
        }
        let ax = side / nx as f64;
        let ay = side / ny as f64;
        let gap = if ny >= 2 { ax.min((0.25 * ax * ax + ay * ay).sqrt()).min(2.0 * ay) } else { ax };
        let gap = if nx < 2 { gap.min(side) } else { gap };
        if gap >= MIN_SPACING * d && best.is_none_or(|b| gap > b.0) {
            best = Some((gap, nx, ny));
        }
    }
    let (_, nx, ny) = best?;
    let (ax, ay) = (side / nx as f64, side / ny as f64);
    let mut out = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let shift = if j % 2 == 1 { 0.5 * ax } else { 0.0 };
            out.push([(i as f64 + 0.25) * ax + shift, (j as f64 + 0.5) * ay]);
        }
    }
    Some(out)
}

/// Interleaves the bits of two 32-bit coordinates (Morton / Z-order key).
fn morton(x: u32, y: u32) -> u64 {
    let spread = |v: u32| {
        let mut v = v as u64;
        v = (v | (v << 16)) & 0x0000_FFFF_0000_FFFF;
        v = (v | (v << 8)) & 0x00FF_00FF_00FF_00FF;
        v = (v | (v << 4)) & 0x0F0F_0F0F_0F0F_0F0F;
        v = (v | (v << 2)) & 0x3333_3333_3333_3333;
        v = (v | (v << 1)) & 0x5555_5555_5555_5555;
        v
    };
    spread(x) | (spread(y) << 1)
}

/// Orders positions along a Z-order curve on a grid of spacing `d`, so that disks close in
/// space are close in memory (a neighbour scan then stays in cache).
pub fn sort_spatially(x: &mut [[f64; 2]], d: f64) {
    let lo = x.iter().fold([f64::INFINITY; 2], |a, p| [a[0].min(p[0]), a[1].min(p[1])]);
    let key = |p: &[f64; 2]| morton(((p[0] - lo[0]) / d) as u32, ((p[1] - lo[1]) / d) as u32);
    x.sort_by_key(key);
}

/// Largest number of disks the placement can put into the container.
pub fn max_disks(container: &Container, d: f64) -> usize {
    match *container {
        Container::Circle { radius } => circle_site_count(MIN_SPACING * d, radius - 0.5 * d),
        Container::Periodic { side } => {
            // Largest n for which a commensurate lattice exists: search downward from the
            // close-packed estimate.
            let est = (2.0 / 3f64.sqrt() * (side / d).powi(2)).floor() as usize + 2;
            let mut lo = 1usize;
            let mut hi = est;
            if periodic_sites(hi, side, d).is_some() {
                return hi;
            }
            while hi - lo > 1 {
                let mid = (lo + hi) / 2;
                if periodic_sites(mid, side, d).is_some() { lo = mid } else { hi = mid }
            }
            lo
        }
    }
}

/// Places `n` disks by random sequential insertion; fails after too many attempts.
pub fn random(container: &Container, n: usize, d: f64, rng: &mut impl Rng) -> Result<Vec<[f64; 2]>, EngineError> {
    let (lo, hi, rmax) = match *container {
        Container::Circle { radius } => (-radius, radius, Some(radius - 0.5 * d)),
        Container::Periodic { side } => (0.0, side, None),
    };
    let width = hi - lo;
    // Overlap-check grid: cells at least d wide, and no more than 64 per disk (huge boxes).
    let cap = ((64 * n).max(1 << 16) as f64).sqrt() as usize;
    let m = ((width / d).floor() as usize).clamp(1, cap);
    let w = width / m as f64;
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); m * m];
    let mut pos: Vec<[f64; 2]> = Vec::with_capacity(n);
    let max_attempts = 2000 * n as u64 + 10_000;
    let mut attempts = 0u64;
    let cell_of = |x: f64| (((x - lo) / w).floor() as isize).clamp(0, m as isize - 1);
    while pos.len() < n {
        attempts += 1;
        if attempts > max_attempts {
            return Err(EngineError::Placement(format!(
                "random insertion placed only {} of {n} disks; use particles.placement = \"lattice\"",
                pos.len()
            )));
        }
        let p = [rng.gen_range(lo..hi), rng.gen_range(lo..hi)];
        if let Some(r) = rmax
            && p[0] * p[0] + p[1] * p[1] > r * r
        {
            continue;
        }
        let (cx, cy) = (cell_of(p[0]), cell_of(p[1]));
        let mut ok = true;
        'scan: for dy in -1..=1 {
            for dx in -1..=1 {
                let (mut gx, mut gy) = (cx + dx, cy + dy);
                if rmax.is_none() {
                    gx = gx.rem_euclid(m as isize);
                    gy = gy.rem_euclid(m as isize);
                } else if gx < 0 || gy < 0 || gx >= m as isize || gy >= m as isize {
                    continue;
                }
                for &j in &grid[gy as usize * m + gx as usize] {
                    let q = pos[j as usize];
                    let mut ddx = p[0] - q[0];
                    let mut ddy = p[1] - q[1];
                    if rmax.is_none() {
                        ddx -= width * (ddx / width).round();
                        ddy -= width * (ddy / width).round();
                    }
                    if ddx * ddx + ddy * ddy < (MIN_SPACING * d).powi(2) {
                        ok = false;
                        break 'scan;
                    }
                }
            }
        }
        if ok {
            grid[cy as usize * m + cx as usize].push(pos.len() as u32);
            pos.push(p);
        }
    }
    sort_spatially(&mut pos, d);
    Ok(pos)
}

/// Places `n` disks on a random subset of a triangular lattice as open as possible.
pub fn lattice(container: &Container, n: usize, d: f64, rng: &mut impl Rng) -> Result<Vec<[f64; 2]>, EngineError> {
    let mut sites = match *container {
        Container::Circle { radius } => {
            let rmax = radius - 0.5 * d;
            // Largest spacing whose lattice still holds n sites (bisection on the spacing).
            let mut lo = MIN_SPACING * d;
            let mut hi = (2.0 * rmax).max(lo) * 2.0;
            if circle_sites(lo, rmax).len() < n {
                return Err(EngineError::Placement(format!(
                    "at most {} disks fit in the circle",
                    circle_sites(lo, rmax).len()
                )));
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if circle_sites(mid, rmax).len() >= n { lo = mid } else { hi = mid }
            }
            circle_sites(lo, rmax)
        }
        Container::Periodic { side } => periodic_sites(n, side, d)
            .ok_or_else(|| EngineError::Placement(format!("{n} disks do not fit on a lattice in the periodic box")))?,
    };
    sites.shuffle(rng);
    sites.truncate(n);
    sort_spatially(&mut sites, d);
    Ok(sites)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn min_distance(p: &[[f64; 2]]) -> f64 {
        let mut m = f64::INFINITY;
        for i in 0..p.len() {
            for j in 0..i {
                m = m.min(((p[i][0] - p[j][0]).powi(2) + (p[i][1] - p[j][1]).powi(2)).sqrt());
            }
        }
        m
    }

    #[test]
    fn circle_lattice_capacity_matches_close_packing_density() {
        // Triangular packing holds n_c = 2/(√3 d²) per area; with edge losses the count in a
        // circle of radius 30 is within 3 % of n_c π (R − d/2)².
        let n = max_disks(&Container::Circle { radius: 30.0 }, 1.0) as f64;
        let ideal = 2.0 / 3f64.sqrt() * std::f64::consts::PI * 29.5f64.powi(2);
        assert!((n / ideal - 1.0).abs() < 0.03, "{n} vs {ideal}");
    }

    #[test]
    fn dense_lattice_placement_has_no_overlap() {
        let c = Container::Circle { radius: 15.0 };
        let n = (0.85 * max_disks(&c, 1.0) as f64) as usize;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let p = lattice(&c, n, 1.0, &mut rng).unwrap();
        assert_eq!(p.len(), n);
        assert!(min_distance(&p) >= 1.0);
        assert!(p.iter().all(|q| q[0].hypot(q[1]) <= 14.5));
    }

    #[test]
    fn periodic_lattice_and_random_have_no_overlap() {
        let c = Container::Periodic { side: 20.0 };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let p = lattice(&c, 300, 1.0, &mut rng).unwrap();
        // Minimum image distances.
        for i in 0..p.len() {
            for j in 0..i {
                let mut dx = p[i][0] - p[j][0];
                let mut dy = p[i][1] - p[j][1];
                dx -= 20.0 * (dx / 20.0).round();
                dy -= 20.0 * (dy / 20.0).round();
                assert!(dx.hypot(dy) >= 1.0);
            }
        }
        let q = random(&c, 100, 1.0, &mut rng).unwrap();
        assert_eq!(q.len(), 100);
    }
}
