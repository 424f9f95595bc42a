//! The circular wall: time to reach it, and the thermal and elastic reflection rules.

use rand::Rng;
use rand_distr::StandardNormal;

/// What happens to a disk that reaches the wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallRule {
    /// Thermal wall at temperature T0 (docs/physics.md §1; Pöschel & Schwager, Computational
    /// Granular Dynamics, 2005): the disk leaves with inward normal speed drawn from the
    /// flux-weighted Maxwellian p(v_n) ∝ v_n exp(−m v_n²/2T0), v_n = sqrt(−2 (T0/m) ln(1−u)),
    /// and tangential speed from Normal(0, T0/m).
    Thermal {
        /// T0 / m.
        t_over_m: f64,
    },
    /// Specular reflection of the normal component.
    Elastic,
}

/// Time after which a disk at `x` (inside the circle of radius `rw` open to centres) moving
/// with `v` reaches the circle; the exit root of |x + v t| = rw, computed in the cancellation-
/// free form. Returns 0 for a disk already (by round-off) outside and moving out, ∞ at rest.
#[inline]
pub fn time_to_wall(x: [f64; 2], v: [f64; 2], rw: f64) -> f64 {
    let a = v[0] * v[0] + v[1] * v[1];
    if a == 0.0 {
        return f64::INFINITY;
    }
    let b = x[0] * v[0] + x[1] * v[1];
    let c = x[0] * x[0] + x[1] * x[1] - rw * rw;
    let disc = (b * b - a * c).max(0.0);
    let t = if b < 0.0 { (-b + disc.sqrt()) / a } else { -c / (b + disc.sqrt()) };
    if t > 0.0 { t } else { 0.0 }
}

impl WallRule {
    /// New velocity for a disk at the wall with outward unit normal `n`.
    #[inline]
    pub fn reflect(&self, v: [f64; 2], n: [f64; 2], rng: &mut impl Rng) -> [f64; 2] {
        let tangent = [-n[1], n[0]];
        match *self {
            WallRule::Thermal { t_over_m } => {
                let u: f64 = rng.r#gen();
                let vn = (-2.0 * t_over_m * (1.0 - u).ln()).sqrt();
                let z: f64 = rng.sample(StandardNormal);
                let vt = z * t_over_m.sqrt();
                [-vn * n[0] + vt * tangent[0], -vn * n[1] + vt * tangent[1]]
            }
            WallRule::Elastic => {
                // The normal component always ends pointing inward, even for a disk that
                // round-off left moving tangentially or slightly inward.
                let vn = v[0] * n[0] + v[1] * n[1];
                let vt = v[0] * tangent[0] + v[1] * tangent[1];
                let vn = -vn.abs();
                [vn * n[0] + vt * tangent[0], vn * n[1] + vt * tangent[1]]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn wall_time_is_the_exit_root() {
        // From the centre at unit speed: rw.
        assert!((time_to_wall([0.0, 0.0], [1.0, 0.0], 5.0) - 5.0).abs() < 1e-15);
        // Sitting on the wall moving inward along the diameter: 2 rw / |v|.
        assert!((time_to_wall([5.0, 0.0], [-2.0, 0.0], 5.0) - 5.0).abs() < 1e-14);
        // Chord: from (0, 3) along +x reaches x = 4.
        assert!((time_to_wall([0.0, 3.0], [1.0, 0.0], 5.0) - 4.0).abs() < 1e-14);
        // Outside by round-off, moving out: at once.
        assert_eq!(time_to_wall([5.0 + 1e-13, 0.0], [1.0, 0.0], 5.0), 0.0);
        assert_eq!(time_to_wall([1.0, 0.0], [0.0, 0.0], 5.0), f64::INFINITY);
    }

    #[test]
    fn thermal_wall_draws_flux_weighted_maxwellian() {
        // ⟨v_n⟩ = sqrt(π T/2m), ⟨v_n²⟩ = 2T/m, ⟨v_t²⟩ = T/m for the flux-weighted distribution.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let rule = WallRule::Thermal { t_over_m: 2.0 };
        let n = [0.0, 1.0];
        let k = 400_000;
        let (mut s1, mut s2, mut t2) = (0.0, 0.0, 0.0);
        for _ in 0..k {
            let v = rule.reflect([0.0, 0.0], n, &mut rng);
            assert!(v[1] <= 0.0);
            s1 += -v[1];
            s2 += v[1] * v[1];
            t2 += v[0] * v[0];
        }
        let kf = k as f64;
        assert!((s1 / kf / (std::f64::consts::PI).sqrt() - 1.0).abs() < 0.005);
        assert!((s2 / kf / 4.0 - 1.0).abs() < 0.01);
        assert!((t2 / kf / 2.0 - 1.0).abs() < 0.01);
    }

    #[test]
    fn elastic_wall_reverses_normal_component() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let v = WallRule::Elastic.reflect([3.0, 4.0], [1.0, 0.0], &mut rng);
        assert!((v[0] + 3.0).abs() < 1e-15 && (v[1] - 4.0).abs() < 1e-15);
    }
}
