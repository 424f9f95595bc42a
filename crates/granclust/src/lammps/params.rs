//! Mapping hard disks onto LAMMPS's Hookean soft disks (docs/physics.md §5): damping from the
//! restitution, contact time, time step, expected overlaps.

/// Parameters of a `gran/hooke` contact that stands in for a hard-disk collision.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Contact {
    /// Normal stiffness kn.
    pub kn: f64,
    /// Normal damping γ_n (1/time) giving restitution ε for a pair (m_eff = m/2).
    pub gamma_n: f64,
    /// Duration of a binary contact, t_c.
    pub contact_time: f64,
    /// Time step t_c / n_c.
    pub dt: f64,
    /// Peak overlap of a head-on collision at the thermal speed, in d (rms estimate).
    pub typical_overlap: f64,
}

/// For a linear spring–dashpot m_eff x'' + m_eff γ x' + kn x = 0 (LAMMPS gran/hooke's normal
/// force kn δ + m_eff γ_n δ'), the half period t_c = π/ω with ω = √(kn/m_eff − γ²/4), and
/// ε = exp(−γ t_c / 2) = exp(−π γ/(2ω)). Solving for γ:
/// γ_n = −2 ln ε √(kn/m_eff) / √(π² + ln² ε),  t_c = √(m_eff/kn) √(π² + ln² ε)
/// (docs/physics.md §5; Pöschel & Schwager, Computational Granular Dynamics, 2005, ch. 3).
pub fn contact(kn: f64, eps: f64, mass: f64, diameter: f64, temperature: f64, steps_per_contact: f64) -> Contact {
    let m_eff = 0.5 * mass;
    let l = eps.ln();
    let root = (std::f64::consts::PI.powi(2) + l * l).sqrt();
    let gamma_n = -2.0 * l * (kn / m_eff).sqrt() / root;
    let contact_time = (m_eff / kn).sqrt() * root;
    // Head-on at relative speed g: δ_max ≈ g √(m_eff/kn) (undamped); g_rms = √(2·2T/m) in 2D.
    // docs/physics.md §5 gives the rms peak overlap as ≈ 1.33 √(T/(kn d²)) d.
    let typical_overlap = 1.33 * (temperature / (kn * diameter * diameter)).sqrt();
    Contact { kn, gamma_n, contact_time, dt: contact_time / steps_per_contact, typical_overlap }
}

/// Restitution a damping γ_n gives (the inverse map, for checks).
pub fn restitution_of(kn: f64, gamma_n: f64, mass: f64) -> f64 {
    let m_eff = 0.5 * mass;
    let omega = (kn / m_eff - 0.25 * gamma_n * gamma_n).sqrt();
    (-std::f64::consts::PI * gamma_n / (2.0 * omega)).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn damping_round_trips_to_the_restitution() {
        for &eps in &[0.3, 0.888, 0.99, 1.0] {
            for &kn in &[1e2, 1e5, 1e8] {
                let c = contact(kn, eps, 1.0, 1.0, 1.0, 50.0);
                assert!((restitution_of(kn, c.gamma_n, 1.0) - eps).abs() < 1e-12, "eps {eps} kn {kn}");
                assert!(c.gamma_n >= 0.0);
            }
        }
        // Elastic: no damping and t_c = π √(m_eff/kn).
        let c = contact(1e4, 1.0, 1.0, 1.0, 1.0, 50.0);
        assert_eq!(c.gamma_n, 0.0);
        assert!((c.contact_time - std::f64::consts::PI * (0.5f64 / 1e4).sqrt()).abs() < 1e-15);
        assert!((c.dt * 50.0 - c.contact_time).abs() < 1e-15);
    }
}
