//! How close the disks come to the resolution of their f64 positions: each disk's gap to its
//! nearest neighbour in units of the spacing of f64 numbers at its coordinates (ulps).

use super::{Engine, EventQueue};

/// Spacing of f64 numbers at |x| (its unit in the last place); the smallest subnormal at 0.
pub fn ulp(x: f64) -> f64 {
    let a = x.abs();
    if a.is_finite() { f64::from_bits(a.to_bits() + 1) - a } else { f64::NAN }
}

impl<Q: EventQueue> Engine<Q> {
    /// For every disk, the surface gap |r_ij| − d to its nearest neighbour in the 3×3 cells
    /// around it, in units of the ulp of the pair's largest coordinate (∞ when no neighbour is there,
    /// 0 when round-off leaves the pair overlapping). A pair's contact time is solved from
    /// r_ij² − d² ≈ 2 d·gap, whose round-off is a few ulps of the coordinates, so a gap of g
    /// ulps carries a relative error of order 1/g into the collision time.
    pub fn gap_ulps(&self) -> Vec<f64> {
        let n = self.len();
        let x: Vec<[f64; 2]> = (0..n).map(|i| self.position(i)).collect();
        let mut gap = vec![f64::INFINITY; n];
        self.for_each_near_pair(&x, |i, j, rx, ry| {
            let r2 = rx * rx + ry * ry;
            // |r| − d without cancellation: (r² − d²)/(|r| + d).
            let g = ((r2 - self.d2) / (r2.sqrt() + self.diameter)).max(0.0);
            let scale = x[i][0].abs().max(x[i][1].abs()).max(x[j][0].abs()).max(x[j][1].abs());
            let g = g / ulp(scale);
            gap[i] = gap[i].min(g);
            gap[j] = gap[j].min(g);
        });
        gap
    }
}

#[cfg(test)]
mod tests {
    use super::ulp;
    use crate::wall::WallRule;
    use crate::{Container, Engine, EngineConfig, RunRng};

    fn engine(x: &[[f64; 2]]) -> Engine {
        // The study's seed system: R = 100, ε = 0.888, a thermal wall at T0 = m = 1.
        let cfg =
            EngineConfig::new(Container::Circle { radius: 100.0 }, 0.888, Some(WallRule::Thermal { t_over_m: 1.0 }));
        let v = vec![[0.0, 0.0]; x.len()];
        Engine::new(&cfg, x, &v, RunRng::from_seed(1)).expect("placed")
    }

    #[test]
    fn gap_of_a_near_touching_pair_in_ulps() {
        // Centres 1 + 1e-12 apart at x ≈ 10: the gap is 1e-12 d in ulps of 11 (2^-52 · 8).
        let g = 1e-12;
        let x = [[10.0, 0.0], [11.0 + g, 0.0], [-40.0, 0.0]];
        let gaps = engine(&x).gap_ulps();
        // The representable neighbour of 11 + 1e-12 is within half an ulp: the gap in ulps
        // is exact to ±0.5 of ~563.
        let want = g / ulp(11.0);
        assert!((gaps[0] - want).abs() <= 0.6, "{} vs {want}", gaps[0]);
        assert_eq!(gaps[0], gaps[1]);
        assert_eq!(gaps[2], f64::INFINITY, "a lone disk has no neighbour in its cells");
    }

    #[test]
    fn ulp_is_the_f64_spacing() {
        assert_eq!(ulp(1.0), f64::EPSILON);
        assert_eq!(ulp(-1.5), f64::EPSILON);
        assert_eq!(ulp(100.0), 64.0 * f64::EPSILON);
        assert_eq!(ulp(0.0), f64::from_bits(1));
        assert!(ulp(f64::INFINITY).is_nan());
    }
}
