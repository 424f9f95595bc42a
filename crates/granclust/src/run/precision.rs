//! The f64-precision watch of a native run: at every time-series row, each disk's gap to its
//! nearest neighbour in ulps of its coordinates; a warning with the numbers and the remedy
//! when the close-packed core's gaps approach what f64 positions can resolve, and the
//! smallest gaps seen in `summary.json`'s `precision`.

use super::observer::{Control, Observer, RunObserver, words};
use crate::edmd::{Engine, engine::ulp};
use crate::error::{Error, Result};
use crate::record::Summary;
use crate::record::summary::Precision;
use crate::scene::{Container, Scene, Wall};
use crate::theory::constitutive::{Grossman, Reduced};
use crate::theory::hydrostatic;

/// The share of disks whose nearest-neighbour gap is watched: the 1st percentile. A gas's
/// nearest gaps are spread over the mean free path, so its 1st percentile sits ~10⁻² λ
/// (10¹¹ ulps and more); a close-packed core holds far more than 1 % of the disks.
pub const WATCHED_QUANTILE: f64 = 0.01;

/// Warn when the watched percentile falls below this many ulps: a gap of g ulps carries a
/// relative error ~1/g into the contact time (`Engine::gap_ulps`), 0.1 % here, while
/// collisions go wrong (overlaps, missed contacts) only near a few ulps. The warning comes
/// orders of magnitude before the failure.
pub const WARN_GAP_ULPS: f64 = 1e3;

/// Pair collisions per disk between two scans at least: a scan costs about a fifth of a
/// collision per disk, so the watch costs ≤ 1 % of the events. A gas of N = 2761 (0.4
/// collisions per disk per time unit) is scanned every ~50 time units; a forming
/// close-packed core (10² and more per disk per time unit) at every time-series row.
pub const COLLISIONS_PER_DISK_BETWEEN_SCANS: u64 = 20;

/// The steady close-packed core the hydrostatic theory predicts for a scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictedCore {
    /// 1 − n_max/n_c at the centre (Grossman relation).
    pub one_minus_n_max_over_nc: f64,
    /// Gap between neighbours of a triangular lattice at that density, in d.
    pub gap_over_d: f64,
    /// Radius (in d) within which 1 − n/n_c stays within tenfold of its central value.
    pub core_radius_over_d: f64,
    /// The gap in ulps of a coordinate at the core's radius.
    pub gap_ulps: f64,
}

/// The core the Grossman hydrostatics predicts (Meerson, Pöschel & Bromberg, PRL 91, 024301
/// (2003); relation of Grossman, Zhou & Ben-Naim, PRE 55, 4200 (1997); docs/physics.md §3) for a
/// circle with a thermal wall and constant ε < 1; `None` for other scenes (the TC model, an
/// elastic wall or ε = 1 have no such steady core) or when the theory has no solution. The
/// gap of a triangular lattice at density n is a − d with a = d √(n_c/n), written
/// d·u/(√(1−u)(1 + √(1−u))) with u = 1 − n/n_c to keep its digits when u ~ 10⁻¹⁵.
pub fn predicted_core(scene: &Scene) -> Option<PredictedCore> {
    let Container::Circle { radius } = scene.container else { return None };
    let eps = scene.collisions.restitution;
    if !matches!(scene.wall, Some(Wall::Thermal { .. })) || scene.collisions.tc.is_some() || eps >= 1.0 {
        return None;
    }
    let d = scene.particles.diameter;
    let f = crate::theory::mean_density_over_close_packing(scene.particles.n, radius, d);
    if !(f > 0.0 && f < 1.0) {
        return None;
    }
    let c = Grossman::from_system(radius / d, eps);
    let grid = hydrostatic::default_grid(400);
    let prof = hydrostatic::shoot(&c, f, &grid).ok()?;
    let u: Vec<f64> = prof.y.iter().map(|&y| c.one_minus_density(y)).collect();
    let u0 = u[0];
    let edge = u.iter().position(|&v| v > 10.0 * u0).unwrap_or(u.len() - 1);
    let core_radius_over_d = prof.r[edge] * radius / d;
    let s = (1.0 - u0).sqrt();
    let gap_over_d = u0 / (s * (1.0 + s));
    let gap_ulps = gap_over_d * d / ulp((core_radius_over_d * d).max(d));
    Some(PredictedCore { one_minus_n_max_over_nc: u0, gap_over_d, core_radius_over_d, gap_ulps })
}

/// Measures the gaps at rows k·interval (k ≥ 0) once [`COLLISIONS_PER_DISK_BETWEEN_SCANS`]
/// collisions per disk have happened since the last scan, and warns once on stderr.
pub struct PrecisionObserver {
    interval: f64,
    next: u64,
    /// Pair collisions at the last scan (u64::MAX: none yet).
    scanned_at: u64,
    label: String,
    predicted: Option<PredictedCore>,
    p: Precision,
}

impl PrecisionObserver {
    /// A watch every `interval` of simulated time; `label` names the run in the warnings;
    /// `predicted` is the theory's core for the scene, if any ([`predicted_core`]).
    pub fn new(interval: f64, label: impl Into<String>, predicted: Option<PredictedCore>) -> PrecisionObserver {
        PrecisionObserver {
            interval,
            next: 0,
            scanned_at: u64::MAX,
            label: label.into(),
            predicted,
            p: Precision {
                checks: 0,
                smallest_gap_ulps: f64::INFINITY,
                smallest_first_percentile_gap_ulps: f64::INFINITY,
                warn_below_ulps: WARN_GAP_ULPS,
                warning_time: None,
                predicted_core_gap_over_d: predicted.map(|c| c.gap_over_d),
                predicted_core_gap_ulps: predicted.map(|c| c.gap_ulps),
            },
        }
    }

    /// The warning before a run whose predicted steady core is finer than f64 positions
    /// resolve (None when it is not).
    pub fn prediction_warning(&self) -> Option<String> {
        let c = self.predicted.filter(|c| c.gap_ulps < WARN_GAP_ULPS)?;
        Some(format!(
            "granclust: warning: {}: the hydrostatic theory (Grossman) predicts a steady core with 1 - n_max/n_c = {:.1e}: \
             gaps of {:.1e} d between neighbours, {:.2} ulps of f64 positions at the core's radius {:.0} d (contact times lose \
             precision below {WARN_GAP_ULPS:.0} ulps, disks overlap near 1); the run is exact only until its core gets there: use the \
             TC model (collisions.tc) or LAMMPS (`granclust lammps-run`) for the steady state",
            self.label, c.one_minus_n_max_over_nc, c.gap_over_d, c.gap_ulps, c.core_radius_over_d
        ))
    }
}

/// The smallest value and the `q`-quantile (lower order statistic) of `gaps`.
pub fn smallest_and_quantile(gaps: &mut [f64], q: f64) -> (f64, f64) {
    if gaps.is_empty() {
        return (f64::INFINITY, f64::INFINITY);
    }
    let k = ((q * gaps.len() as f64).floor() as usize).min(gaps.len() - 1);
    let (lo, kth, _) = gaps.select_nth_unstable_by(k, f64::total_cmp);
    let kth = *kth;
    (lo.iter().copied().fold(kth, f64::min), kth)
}

impl Observer<Error> for PrecisionObserver {
    fn name(&self) -> &'static str {
        "precision"
    }

    fn next_time(&self) -> f64 {
        self.next as f64 * self.interval
    }

    fn start(&mut self, _e: &Engine) -> Result<()> {
        if let Some(w) = self.prediction_warning() {
            eprintln!("{w}");
        }
        Ok(())
    }

    fn observe(&mut self, e: &Engine) -> Result<Control> {
        self.next += 1;
        let collisions = e.counts().pair_collisions;
        let due = COLLISIONS_PER_DISK_BETWEEN_SCANS * e.len() as u64;
        if self.scanned_at != u64::MAX && collisions - self.scanned_at < due {
            return Ok(Control::Continue);
        }
        self.scanned_at = collisions;
        let mut gaps = e.gap_ulps();
        let (smallest, pct) = smallest_and_quantile(&mut gaps, WATCHED_QUANTILE);
        let p = &mut self.p;
        p.checks += 1;
        p.smallest_gap_ulps = p.smallest_gap_ulps.min(smallest);
        p.smallest_first_percentile_gap_ulps = p.smallest_first_percentile_gap_ulps.min(pct);
        if pct < WARN_GAP_ULPS && p.warning_time.is_none() {
            p.warning_time = Some(e.now());
            let remedy = match e.tc_duration() {
                Some(tc) => format!("raise the TC model's collisions.tc (now {tc:e})"),
                None => "turn on the TC model (collisions.tc)".to_string(),
            };
            eprintln!(
                "granclust: warning: {}: at t = {}, 1 % of the disks are within {:.0} ulps of a neighbour (smallest gap {:.1} ulps): \
                 f64 positions no longer resolve the close-packed core (contact times lose precision below {WARN_GAP_ULPS:.0} ulps, \
                 disks overlap near 1); {remedy}, or run LAMMPS (`granclust lammps-run`)",
                self.label,
                e.now(),
                pct,
                smallest
            );
        }
        Ok(Control::Continue)
    }

    fn save(&mut self) -> Result<Vec<u8>> {
        let p = &self.p;
        let w = p.warning_time.unwrap_or(f64::NAN);
        let words = [
            self.next,
            self.scanned_at,
            p.checks,
            p.smallest_gap_ulps.to_bits(),
            p.smallest_first_percentile_gap_ulps.to_bits(),
            w.to_bits(),
        ];
        Ok(words.iter().flat_map(|x| x.to_le_bytes()).collect())
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let [next, scanned_at, checks, s, q, w] = words::<6>(bytes, "precision")?;
        self.next = next;
        self.scanned_at = scanned_at;
        let w = f64::from_bits(w);
        self.p = Precision {
            checks,
            smallest_gap_ulps: f64::from_bits(s),
            smallest_first_percentile_gap_ulps: f64::from_bits(q),
            warning_time: (!w.is_nan()).then_some(w),
            ..self.p
        };
        Ok(())
    }
}

impl RunObserver for PrecisionObserver {
    fn finish(&mut self, _e: &Engine, summary: &mut Summary) -> Result<()> {
        summary.precision = Some(self.p);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::edmd::RunRng;

    /// A triangular patch of `rows`² disks around (10, 10) with spacing d (1 + gap).
    fn patch(gap: f64, rows: usize) -> Engine {
        let a = 1.0 + gap;
        let mut x = vec![];
        for r in 0..rows {
            for c in 0..rows {
                x.push([10.0 + a * (c as f64 + 0.5 * (r % 2) as f64), 10.0 + a * 3f64.sqrt() / 2.0 * r as f64]);
            }
        }
        let cfg = crate::edmd::config(&Scene::default_scene());
        let v = vec![[0.0, 0.0]; x.len()];
        Engine::new(&cfg, &x, &v, RunRng::from_seed(1)).expect("placed")
    }

    #[test]
    fn warns_when_the_core_is_within_a_thousand_ulps() {
        // ulp(~20) = 3.6e-15: a gap of 1e-13 d is ~30 ulps, of 1e-9 d ~3e5 ulps.
        for (gap, warns) in [(1e-13, true), (1e-9, false)] {
            let e = patch(gap, 12);
            let mut o = PrecisionObserver::new(1.0, "test", None);
            o.observe(&e).expect("observed");
            let p = o.p;
            assert_eq!(p.warning_time.is_some(), warns, "gap {gap}: {p:?}");
            let want = gap / ulp(21.0);
            assert!(p.smallest_gap_ulps > 0.2 * want && p.smallest_gap_ulps < 2.0 * want, "gap {gap}: {p:?}");
        }
    }

    #[test]
    fn saved_state_restores_exactly() {
        let e = patch(1e-13, 6);
        let mut a = PrecisionObserver::new(1.0, "a", None);
        a.observe(&e).expect("observed");
        let bytes = a.save().expect("saved");
        let mut b = PrecisionObserver::new(1.0, "b", None);
        b.restore(&bytes).expect("restored");
        assert_eq!((b.next, b.scanned_at), (a.next, a.scanned_at));
        assert_eq!(b.p, a.p);
        assert!(b.restore(&bytes[8..]).is_err(), "a short state is refused");
    }

    #[test]
    fn predicted_core_follows_the_theory() {
        let mut s = Scene::default_scene();
        s.particles.n = 30_000;
        let c = predicted_core(&s).expect("a core");
        // `granclust theory --set particles.n=30000`: log10(1 − n_max/n_c) = −14.419.
        assert!((c.one_minus_n_max_over_nc.log10() + 14.419).abs() < 0.01, "{c:?}");
        // Triangular lattice: gap ≈ d u / 2 for small u.
        assert!((c.gap_over_d / (0.5 * c.one_minus_n_max_over_nc) - 1.0).abs() < 1e-6, "{c:?}");
        let o = PrecisionObserver::new(1.0, "n30000", Some(c));
        assert!(o.prediction_warning().is_some_and(|w| w.contains("ulps")));
        // The default N = 2761 core is far from the resolution; the TC model has no such core.
        let d = predicted_core(&Scene::default_scene()).expect("a core");
        assert!(d.gap_ulps > 1e9, "{d:?}");
        assert!(PrecisionObserver::new(1.0, "n2761", Some(d)).prediction_warning().is_none());
        s.collisions.tc = Some(1e-4);
        assert!(predicted_core(&s).is_none());
    }

    #[test]
    fn smallest_and_first_percentile() {
        let mut g: Vec<f64> = (0..1000).rev().map(|k| k as f64 + 0.5).collect();
        g.push(f64::INFINITY);
        let (s, q) = smallest_and_quantile(&mut g, 0.01);
        assert_eq!(s, 0.5);
        // The 10th smallest of 1001 (lower order statistic at floor(0.01 · 1001) = 10).
        assert_eq!(q, 10.5);
        assert_eq!(smallest_and_quantile(&mut [], 0.01), (f64::INFINITY, f64::INFINITY));
    }
}
