//! Granular hydrostatics: constitutive relations, the reduced hydrostatic ODE solved two ways,
//! and the marginal-stability eigenproblem. No dependency on the engine.

pub mod constitutive;
pub mod hydrostatic;
pub mod numerics;
pub mod stability;

/// Mean density over hexagonal close packing, f = n̄/n_c = N / (n_c π R²) with
/// n_c = 2/(√3 d²): f = (√3 / 2π) N (d/R)² (Meerson et al., Granular Matter 2008, Sec. 2;
/// docs/physics.md). f = 1 at N ≈ 36 276 for R = 100 d.
pub fn mean_density_over_close_packing(n: usize, radius: f64, diameter: f64) -> f64 {
    3f64.sqrt() / (2.0 * std::f64::consts::PI) * n as f64 * (diameter / radius).powi(2)
}

#[cfg(test)]
mod tests {
    #[test]
    fn close_packing_of_the_seed_box_is_at_36276_disks() {
        // N_cp = 2π R² / (√3 d²) = 36 275.99 at R = 100 d.
        let f = super::mean_density_over_close_packing(36_276, 100.0, 1.0);
        assert!((f - 1.0).abs() < 1e-6, "{f}");
    }
}
