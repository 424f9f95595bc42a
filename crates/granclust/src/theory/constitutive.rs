//! Constitutive relations of granular hydrostatics reduced to one ODE in a log variable.
//!
//! Both relations lead to a hydrostatic state (no flow: p = const, ∇·(κ∇T) = I, T(R) = T0)
//! that, in a variable s that vanishes at the density where the relation is singular, reads
//! (r in units of R)
//!
//!   (1/r) (r P(s) s')' = Λ S(s) s,   s'(0) = 0,   ∫₀¹ r n/n_c dr = f/2,
//!
//! with P and S finite and positive at s = 0. Dividing by s and writing y = ln s gives
//!
//!   (1/r) (r P y')' + P y'² = Λ S,
//!
//! which stays well scaled even when s falls far below double-precision resolution of the
//! density (docs/physics.md §3: "carry Z − 1 or its logarithm as the unknown"): y = −2000 is an
//! ordinary number, while Z − 1 = e^{−4000} is not. The pressure cancels; T(R) = T0 fixes it.
//!
//! **Grossman, Zhou & Ben-Naim, Phys. Rev. E 55, 4200 (1997)** (docs/physics.md §3): with
//! z = n_c/n, the study's equation (1/r)(r F(z) z')' = Λ Q(z) has F = F̃/√(z−1) and
//! Q = Q̃ √(z−1), F̃ = (z²+2z−1)[α z(z−1) + √(32/3)(z−a)]² / [(z−a) z^{3/2} (z+1)^{5/2}],
//! Q̃ = (z−a)/[(z+1)^{3/2} z^{1/2}]. With s = √(z−1), z' = 2 s s', so P = 2F̃, S = Q̃ and
//! Λ = (32/(3γ)) (R/d)² (1−ε²), a = 1 − √(3/8), α = 1.15, γ = 2.26. T ∝ z(z−1)/(z+1).
//!
//! **Enskog-type relations (Jenkins & Richman, Phys. Fluids 28, 3485 (1985), 2D smooth disks;
//! in the form of Khain & Meerson, Phys. Rev. E 66, 021306 (2002))**: ν = π n d²/4,
//! G = ν(1 − 7ν/16)/(1−ν)², p = nT h with h = 1 + (1+ε)G, κ = (2/√π) n d G T^{1/2} K with
//! K = 1 + (9π/16)(1 + 2/(3G))², I = (4/√π)(1−ε²) n G T^{3/2}/d. Derivation (d = 1):
//! T = p/(n h) gives ∇T = −p (h + n h_n)/(n h)² ∇n, so κ∇T = −p^{3/2} A(n) ∇n with
//! A = (2/√π) G K (h + n h_n) n^{−3/2} h^{−5/2}, while I = p^{3/2} B(n),
//! B = (4/√π)(1−ε²) G n^{−1/2} h^{−3/2}. The p^{3/2} cancel: (1/r)(r A n')' = −R² B, r in
//! units of R. G diverges at ν = 1 (above close packing, ν_c = π/(2√3)), so take
//! s = q = 1 − ν: n' = −(4/π) q'. Near q = 0, G ~ q^{−2}, h ~ q^{−2}, n h_n ~ q^{−3}, hence A
//! is finite and B ∝ q. Multiplying out the powers of q with Ĝ = G q² = ν(1 − 7ν/16),
//! ĥ = h q² = q² + (1+ε)Ĝ and m̂ = q³(h + n h_n) = q³ + (1+ε)[Ĝ q + ν((1 − 7ν/8) q + 2Ĝ)]:
//!   P = (8/π^{3/2}) Ĝ K m̂ n^{−3/2} ĥ^{−5/2},   S = (4/√π)(1−ε²) Ĝ n^{−1/2} ĥ^{−3/2},
//!   Λ = (R/d)²,   n = 4ν/π,   T ∝ q²/(ν ĥ),   n/n_c = ν/ν_c,
//! all finite as q → 0. The Enskog profile depends on ε and R/d separately, not only on the
//! Grossman Λ. Unlike Grossman's, its density can exceed close packing (up to ν → 1).

/// One constitutive relation in the reduced form above.
pub trait Reduced {
    /// Short name for outputs.
    fn name(&self) -> &'static str;
    /// Λ, the dissipation-to-conduction number multiplying S.
    fn lambda(&self) -> f64;
    /// P(y), the conduction coefficient (> 0).
    fn p(&self, y: f64) -> f64;
    /// S(y), the dissipation coefficient (> 0).
    fn s(&self, y: f64) -> f64;
    /// n/n_c at y.
    fn density(&self, y: f64) -> f64;
    /// 1 − n/n_c at y; relations whose y measures the distance from close packing override it
    /// to avoid the cancellation.
    fn one_minus_density(&self, y: f64) -> f64 {
        1.0 - self.density(y)
    }
    /// log₁₀(1 − n/n_c), finite where the difference itself underflows (NaN above close packing).
    fn log10_one_minus_density(&self, y: f64) -> f64 {
        self.one_minus_density(y).log10()
    }
    /// A quantity proportional to the temperature at y.
    fn temperature_scale(&self, y: f64) -> f64;
    /// p/(n_c T0) given y at the wall, where T = T0.
    fn pressure_over_nc_t0(&self, y_wall: f64) -> f64;
    /// y of a uniform state at mean density f = n/n_c.
    fn y_of_density(&self, f: f64) -> f64;
    /// Largest y the profile may reach (the dilute end).
    fn y_max(&self) -> f64;
}

/// a = 1 − √(3/8) (Grossman et al. 1997).
pub const GROSSMAN_A: f64 = 0.387_627_564_304_205_5;
/// α = 1.15 (Grossman et al. 1997).
pub const GROSSMAN_ALPHA: f64 = 1.15;
/// γ = 2.26 (Grossman et al. 1997).
pub const GROSSMAN_GAMMA: f64 = 2.26;

/// Grossman–Zhou–Ben-Naim relations, y = ln √(z − 1), z = n_c/n.
#[derive(Debug, Clone, Copy)]
pub struct Grossman {
    /// Λ = (32/(3γ)) (R/d)² (1−ε²).
    pub lambda: f64,
}

impl Grossman {
    /// Λ per unit (R/d)²: (32/(3γ)) (1 − ε²) (docs/physics.md §3).
    pub fn lambda_per_area(eps: f64) -> f64 {
        32.0 / (3.0 * GROSSMAN_GAMMA) * (1.0 - eps * eps)
    }

    /// Λ from the scene's R/d and ε: Λ = (32/(3γ)) (R/d)² (1 − ε²) (docs/physics.md §3).
    pub fn from_system(r_over_d: f64, eps: f64) -> Grossman {
        Grossman { lambda: Grossman::lambda_per_area(eps) * r_over_d * r_over_d }
    }

    /// z = 1 + e^{2y} (z − 1 carried exactly as e^{2y}).
    #[inline]
    fn z(y: f64) -> f64 {
        1.0 + (2.0 * y).exp()
    }

    /// F̃(z) = (z²+2z−1)[α z(z−1) + √(32/3)(z−a)]² / [(z−a) z^{3/2} (z+1)^{5/2}], evaluated
    /// with u = 1/z as z (1+2u−u²)(α(1−u) + √(32/3) u(1−au))² / [(1−au)(1+u)^{5/2}] so that
    /// no power of z overflows in the dilute gas (z up to 1e260).
    pub fn f_tilde(y: f64) -> f64 {
        let z = Self::z(y);
        let u = 1.0 / z;
        let a = GROSSMAN_A;
        // z − 1 = e^{2y} exactly, so 1 − u = e^{2y}/z.
        let one_minus_u = (2.0 * y).exp() * u;
        let bracket = GROSSMAN_ALPHA * one_minus_u + (32.0f64 / 3.0).sqrt() * u * (1.0 - a * u);
        z * (1.0 + 2.0 * u - u * u) * bracket * bracket / ((1.0 - a * u) * (1.0 + u).powf(2.5))
    }

    /// Q̃(z) = (z−a)/[(z+1)^{3/2} z^{1/2}] = (1 − a u)/[z (1+u)^{3/2}], u = 1/z.
    pub fn q_tilde(y: f64) -> f64 {
        let z = Self::z(y);
        let u = 1.0 / z;
        (1.0 - GROSSMAN_A * u) / (z * (1.0 + u).powf(1.5))
    }

    /// Grossman's equation of state p/(nT) = (n_c + n)/(n_c − n) = (z + 1)/(z − 1).
    pub fn compressibility(n_over_nc: f64) -> f64 {
        (1.0 + n_over_nc) / (1.0 - n_over_nc)
    }
}

impl Reduced for Grossman {
    fn name(&self) -> &'static str {
        "grossman"
    }
    fn lambda(&self) -> f64 {
        self.lambda
    }
    fn p(&self, y: f64) -> f64 {
        2.0 * Self::f_tilde(y)
    }
    fn s(&self, y: f64) -> f64 {
        Self::q_tilde(y)
    }
    fn density(&self, y: f64) -> f64 {
        1.0 / Self::z(y)
    }
    /// 1 − 1/z = (z−1)/z = e^{2y}/(1 + e^{2y}).
    fn one_minus_density(&self, y: f64) -> f64 {
        let e = (2.0 * y).exp();
        e / (1.0 + e)
    }
    /// (2y − ln(1 + e^{2y}))/ln 10.
    fn log10_one_minus_density(&self, y: f64) -> f64 {
        (2.0 * y - (2.0 * y).exp().ln_1p()) / std::f64::consts::LN_10
    }
    fn temperature_scale(&self, y: f64) -> f64 {
        let z = Self::z(y);
        z * (2.0 * y).exp() / (z + 1.0)
    }
    fn pressure_over_nc_t0(&self, y_wall: f64) -> f64 {
        let z = Self::z(y_wall);
        (z + 1.0) / (z * (2.0 * y_wall).exp())
    }
    fn y_of_density(&self, f: f64) -> f64 {
        // z − 1 = (1 − f)/f.
        0.5 * ((1.0 - f) / f).ln()
    }
    fn y_max(&self) -> f64 {
        300.0
    }
}

/// Area fraction of hexagonal close packing, ν_c = π/(2√3).
pub const NU_CLOSE: f64 = 0.906_899_682_117_108_9;

/// Enskog-type (Jenkins–Richman) relations, y = ln(1 − ν).
#[derive(Debug, Clone, Copy)]
pub struct Enskog {
    /// Λ = (R/d)².
    pub lambda: f64,
    /// ε.
    pub eps: f64,
}

impl Enskog {
    /// From the scene's R/d and ε.
    pub fn from_system(r_over_d: f64, eps: f64) -> Enskog {
        Enskog { lambda: r_over_d * r_over_d, eps }
    }

    /// (q, ν, Ĝ, ĥ, n) at y, with ν = −expm1(y) accurate in the dilute limit.
    #[inline]
    fn parts(&self, y: f64) -> (f64, f64, f64, f64, f64) {
        let q = y.exp();
        let nu = (-y.exp_m1()).max(1e-300);
        let g = nu * (1.0 - 7.0 * nu / 16.0);
        let h = q * q + (1.0 + self.eps) * g;
        (q, nu, g, h, 4.0 * nu / std::f64::consts::PI)
    }

    /// The Enskog-type equation of state p/(nT) = 1 + (1+ε) G(ν).
    pub fn compressibility(&self, nu: f64) -> f64 {
        1.0 + (1.0 + self.eps) * nu * (1.0 - 7.0 * nu / 16.0) / (1.0 - nu).powi(2)
    }
}

impl Reduced for Enskog {
    fn name(&self) -> &'static str {
        "enskog"
    }
    fn lambda(&self) -> f64 {
        self.lambda
    }
    fn p(&self, y: f64) -> f64 {
        let (q, nu, g, h, n) = self.parts(y);
        let k = 1.0 + 9.0 * std::f64::consts::PI / 16.0 * (1.0 + 2.0 * q * q / (3.0 * g)).powi(2);
        let m = q * q * q + (1.0 + self.eps) * (g * q + nu * ((1.0 - 7.0 * nu / 8.0) * q + 2.0 * g));
        8.0 / std::f64::consts::PI.powf(1.5) * g * k * m * n.powf(-1.5) * h.powf(-2.5)
    }
    fn s(&self, y: f64) -> f64 {
        let (_, _, g, h, n) = self.parts(y);
        4.0 / std::f64::consts::PI.sqrt() * (1.0 - self.eps * self.eps) * g * n.powf(-0.5) * h.powf(-1.5)
    }
    fn density(&self, y: f64) -> f64 {
        (-y.exp_m1()) / NU_CLOSE
    }
    fn temperature_scale(&self, y: f64) -> f64 {
        let (q, nu, _, h, _) = self.parts(y);
        q * q / (nu * h)
    }
    fn pressure_over_nc_t0(&self, y_wall: f64) -> f64 {
        let (q, nu, _, h, _) = self.parts(y_wall);
        nu / NU_CLOSE * h / (q * q)
    }
    fn y_of_density(&self, f: f64) -> f64 {
        (-f * NU_CLOSE).ln_1p()
    }
    fn y_max(&self) -> f64 {
        -1e-300
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Grossman's equation of state tends to the ideal gas at low density:
    /// p/(nT) = 1 + 2n/n_c + O(n²).
    #[test]
    fn grossman_eos_is_ideal_at_low_density() {
        for &x in &[1e-6, 1e-4, 1e-3] {
            let z = Grossman::compressibility(x);
            assert!((z - 1.0 - 2.0 * x).abs() < 3.0 * x * x, "{x}: {z}");
        }
        let e = Enskog { lambda: 1.0, eps: 0.9 };
        assert!((e.compressibility(1e-6) - 1.0).abs() < 3e-6);
    }

    /// The reduced coefficients reproduce the study's F and Q: F(z) = F̃/√(z−1),
    /// Q(z) = Q̃ √(z−1), checked at a few z against the formulas written out directly.
    #[test]
    fn grossman_reduced_form_matches_f_and_q() {
        let a = GROSSMAN_A;
        for &z in &[1.01f64, 1.5, 3.0, 20.0] {
            let f = (z * z + 2.0 * z - 1.0)
                * (GROSSMAN_ALPHA * z * (z - 1.0) + (32.0f64 / 3.0).sqrt() * (z - a)).powi(2)
                / ((z - a) * (z - 1.0).sqrt() * z.powf(1.5) * (z + 1.0).powf(2.5));
            let q = (z - a) * (z - 1.0).sqrt() / ((z + 1.0).powf(1.5) * z.sqrt());
            let y = 0.5 * (z - 1.0).ln();
            let s = (z - 1.0).sqrt();
            assert!((Grossman::f_tilde(y) / s / f - 1.0).abs() < 1e-12);
            assert!((Grossman::q_tilde(y) * s / q - 1.0).abs() < 1e-12);
        }
        assert!((GROSSMAN_A - (1.0 - (3.0f64 / 8.0).sqrt())).abs() <= 1.2e-16);
        assert!((NU_CLOSE - std::f64::consts::PI / (2.0 * 3f64.sqrt())).abs() < 1e-16);
    }

    /// Enskog reduced coefficients against a direct evaluation of A(n) and B(n)/q away from
    /// the singularity, and finite at q → 0.
    #[test]
    fn enskog_reduced_form_matches_direct_formulas() {
        let e = Enskog { lambda: 1.0, eps: 0.888 };
        let pi = std::f64::consts::PI;
        for &nu in &[0.01f64, 0.3, 0.8] {
            let n = 4.0 * nu / pi;
            let g = nu * (1.0 - 7.0 * nu / 16.0) / (1.0 - nu).powi(2);
            let gp = ((1.0 - 7.0 * nu / 8.0) * (1.0 - nu) + 2.0 * nu * (1.0 - 7.0 * nu / 16.0)) / (1.0 - nu).powi(3);
            let h = 1.0 + 1.888 * g;
            let nhn = nu * 1.888 * gp;
            let k = 1.0 + 9.0 * pi / 16.0 * (1.0 + 2.0 / (3.0 * g)).powi(2);
            let a = 2.0 / pi.sqrt() * g * k * (h + nhn) * n.powf(-1.5) * h.powf(-2.5);
            let b = 4.0 / pi.sqrt() * (1.0 - 0.888f64.powi(2)) * g * n.powf(-0.5) * h.powf(-1.5);
            let y = (1.0 - nu).ln();
            assert!((e.p(y) / (4.0 / pi * a) - 1.0).abs() < 1e-12, "P at {nu}");
            assert!((e.s(y) * (1.0 - nu) / b - 1.0).abs() < 1e-12, "S at {nu}");
        }
        for y in [-40.0, -400.0, -4000.0] {
            assert!(e.p(y).is_finite() && e.p(y) > 0.0 && e.s(y).is_finite() && e.s(y) > 0.0);
        }
    }
}
