//! Collision rules for smooth equal-mass disks: constant normal restitution and the TC model.

/// Outcome of one binary collision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairOutcome {
    /// New velocity of i.
    pub vi: [f64; 2],
    /// New velocity of j.
    pub vj: [f64; 2],
    /// Kinetic energy dissipated, (1 − ε²) m g_n² / 4 (docs/physics.md §1).
    pub dissipated: f64,
    /// Collision virial r_ij · Δp_i (> 0), for the pressure of a periodic box.
    pub virial: f64,
}

/// Constant-restitution rule (docs/physics.md §1; Pöschel & Schwager, Computational Granular
/// Dynamics, 2005, eq. 2.5): with e = (r_i − r_j)/|r_i − r_j| and g_n = (v_i − v_j)·e,
/// v_i' = v_i − (1+ε)/2 g_n e, v_j' = v_j + (1+ε)/2 g_n e. Momentum is conserved exactly up to
/// round-off and the normal relative velocity becomes −ε g_n.
#[inline]
pub fn restitution(rij: [f64; 2], vi: [f64; 2], vj: [f64; 2], eps: f64, mass: f64) -> PairOutcome {
    let r = (rij[0] * rij[0] + rij[1] * rij[1]).sqrt();
    let e = [rij[0] / r, rij[1] / r];
    let gn = (vi[0] - vj[0]) * e[0] + (vi[1] - vj[1]) * e[1];
    let delta = 0.5 * (1.0 + eps) * gn;
    PairOutcome {
        vi: [vi[0] - delta * e[0], vi[1] - delta * e[1]],
        vj: [vj[0] + delta * e[0], vj[1] + delta * e[1]],
        dissipated: 0.25 * (1.0 - eps * eps) * mass * gn * gn,
        virial: -mass * delta * r,
    }
}

/// The TC model (Luding & McNamara, Granular Matter 1, 113 (1998)): a collision is elastic
/// when either partner collided less than `tc` ago; every collision updates both partners'
/// last-collision times. Exists only when a scene asks for it.
#[derive(Debug, Clone)]
pub struct TcModel {
    tc: f64,
    last: Vec<f64>,
    /// Collisions made elastic by the model.
    pub elastic_collisions: u64,
}

impl TcModel {
    /// Bytes of the per-particle times.
    pub fn memory_bytes(&self) -> usize {
        self.last.capacity() * std::mem::size_of::<f64>()
    }

    /// The model as a checkpoint saved it: its duration, every particle's last collision
    /// time and the count of collisions made elastic.
    pub fn restored(tc: f64, last: Vec<f64>, elastic_collisions: u64) -> TcModel {
        TcModel { tc, last, elastic_collisions }
    }

    /// The duration t_c.
    pub fn duration(&self) -> f64 {
        self.tc
    }

    /// Every particle's last collision time (−∞ before its first), for checkpoints.
    pub fn last_times(&self) -> &[f64] {
        &self.last
    }

    /// A model for `n` particles that have never collided.
    pub fn new(tc: f64, n: usize) -> TcModel {
        TcModel { tc, last: vec![f64::NEG_INFINITY; n], elastic_collisions: 0 }
    }

    /// Restitution to use for the collision of i and j at time t, and records it.
    #[inline]
    pub fn restitution(&mut self, i: usize, j: usize, t: f64, eps: f64) -> f64 {
        let recent = t - self.last[i] < self.tc || t - self.last[j] < self.tc;
        self.last[i] = t;
        self.last[j] = t;
        if recent {
            self.elastic_collisions += 1;
            1.0
        } else {
            eps
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ke(v: [f64; 2]) -> f64 {
        0.5 * (v[0] * v[0] + v[1] * v[1])
    }

    #[test]
    fn momentum_conserved_and_energy_loss_exact() {
        let (vi, vj) = ([0.7, -0.2], [-0.4, 0.9]);
        let rij = [0.6, -0.8]; // unit length, i is at lower right of j
        for &eps in &[0.1, 0.5, 0.888, 1.0] {
            let o = restitution(rij, vi, vj, eps, 1.0);
            for k in 0..2 {
                assert!((o.vi[k] + o.vj[k] - vi[k] - vj[k]).abs() < 1e-15);
            }
            let gn = (vi[0] - vj[0]) * 0.6 + (vi[1] - vj[1]) * -0.8;
            let loss = ke(vi) + ke(vj) - ke(o.vi) - ke(o.vj);
            assert!((loss - (1.0 - eps * eps) * gn * gn / 4.0).abs() < 1e-15);
            assert!((o.dissipated - loss).abs() < 1e-15);
            // Normal relative velocity reversed and scaled by ε.
            let gn2 = (o.vi[0] - o.vj[0]) * 0.6 + (o.vi[1] - o.vj[1]) * -0.8;
            assert!((gn2 + eps * gn).abs() < 1e-15);
        }
        let o = restitution(rij, vi, vj, 1.0, 1.0);
        assert_eq!(o.dissipated, 0.0);
    }

    #[test]
    fn tc_model_makes_recent_colliders_elastic() {
        let mut tc = TcModel::new(0.1, 3);
        assert_eq!(tc.restitution(0, 1, 1.0, 0.5), 0.5);
        assert_eq!(tc.restitution(1, 2, 1.05, 0.5), 1.0); // 1 collided 0.05 ago
        assert_eq!(tc.restitution(0, 2, 1.2, 0.5), 0.5); // 0 at 1.0, 2 at 1.05: both > 0.1 ago
        assert_eq!(tc.elastic_collisions, 1);
    }
}
