//! Engine against engine against theory: quantities with errors, differences with combined
//! statistical errors, and verdicts that allow a model error derived from measurements.

use crate::record::verdict::{Measured, Outcome, Verdict};

pub mod model_error;
pub mod stiffness;
pub mod wall_runs;

/// Welch–Satterthwaite degrees of freedom of a − b (Satterthwaite, Biometrics Bulletin 2, 110
/// (1946), Eq. 3; Welch, Biometrika 34, 28 (1947)): ν = (σ_a² + σ_b²)² / (σ_a⁴/ν_a + σ_b⁴/ν_b),
/// an error without degrees of freedom counting as exact (its term 0). `None` when neither
/// error is a spread over few runs, or both errors vanish.
pub fn welch_degrees_of_freedom(a: &Measured, b: &Measured) -> Option<f64> {
    let term = |m: &Measured| m.degrees_of_freedom.map_or(0.0, |nu| m.error.powi(4) / nu);
    let (va, vb) = (a.error * a.error, b.error * b.error);
    let den = term(a) + term(b);
    let nu = (va + vb).powi(2) / den;
    (den > 0.0 && nu.is_finite()).then_some(nu)
}

/// The multiple of the combined error a difference may reach: z itself when the errors are
/// known well, or, with ν degrees of freedom, Student's t quantile of the same two-sided tail
/// probability as z has under the normal (2(1 − Φ(z))), so that a spread over few seeds, whose
/// own scatter makes (a − b)/σ t-distributed, keeps the false-alarm rate z promises. For
/// z = 3: 9.22 at ν = 3, 4.90 at 6, 3.64 at 14, 3.13 at 60. Beyond ν = 10⁵, where t differs from
/// z by less than 10⁻⁴ of it (z + (z³ + z)/(4ν)), it is z (statrs's incomplete beta loses digits
/// there).
pub fn error_multiplier(z: f64, degrees_of_freedom: Option<f64>) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal, StudentsT};
    let Some(nu) = degrees_of_freedom.filter(|&nu| nu <= 1e5) else { return z };
    let p = Normal::standard().cdf(z);
    match StudentsT::new(0.0, 1.0, nu) {
        Ok(t) if p > 0.5 && p < 1.0 => t.inverse_cdf(p),
        _ => z,
    }
}

/// Compares two measurements: they agree when |a − b| ≤ m √(σ_a² + σ_b²) + rel·max(|a|,|b|) + abs,
/// with m = z, or Student's t at the Welch–Satterthwaite degrees of freedom when either error
/// is a spread over few runs ([`error_multiplier`]); the outcome is inconclusive when either
/// error bar is flagged unreliable (the statistical error and the declared model error stay
/// separate columns).
pub fn compare(quantity: &str, a: Measured, b: Measured, z: f64, model_rel: f64, model_abs: f64) -> Verdict {
    let difference = a.value - b.value;
    let combined_error = (a.error * a.error + b.error * b.error).sqrt();
    let model_error = model_rel * a.value.abs().max(b.value.abs()) + model_abs;
    let welch_degrees_of_freedom = welch_degrees_of_freedom(&a, &b);
    let error_multiplier = error_multiplier(z, welch_degrees_of_freedom);
    let agree = difference.is_finite() && difference.abs() <= error_multiplier * combined_error + model_error;
    let outcome = if !(a.reliable && b.reliable) {
        Outcome::Inconclusive
    } else if agree {
        Outcome::Agree
    } else {
        Outcome::Disagree
    };
    Verdict {
        quantity: quantity.into(),
        a,
        b,
        difference,
        combined_error,
        model_error,
        z,
        welch_degrees_of_freedom,
        error_multiplier,
        agree,
        outcome,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn verdicts_use_combined_error_and_model_error() {
        let m = |v, e| Measured::new(v, e);
        assert!(compare("x", m(1.0, 0.1), m(1.4, 0.1), 3.0, 0.0, 0.0).agree); // 0.4 < 3·0.141
        assert!(!compare("x", m(1.0, 0.1), m(1.5, 0.1), 3.0, 0.0, 0.0).agree); // 0.5 > 3·0.141
        assert!(!compare("x", m(1.0, 0.01), m(1.5, 0.01), 3.0, 0.0, 0.0).agree);
        assert!(compare("x", m(1.0, 0.01), m(1.05, 0.01), 3.0, 0.05, 0.0).agree); // model 0.0525
        assert!(!compare("x", m(f64::NAN, 0.0), m(1.0, 0.0), 3.0, 1.0, 1.0).agree);
        // An unreliable bar makes any difference inconclusive, however large.
        let shaky = Measured { reliable: false, production_needed: Some(3e4), ..m(1.0, 0.01) };
        let v = compare("x", shaky, m(2.0, 0.01), 3.0, 0.0, 0.0);
        assert_eq!((v.agree, v.outcome), (false, Outcome::Inconclusive));
        assert_eq!(compare("x", m(1.0, 0.1), m(1.1, 0.1), 3.0, 0.0, 0.0).outcome, Outcome::Agree);
        assert_eq!(compare("x", m(1.0, 0.01), m(1.5, 0.01), 3.0, 0.0, 0.0).outcome, Outcome::Disagree);
    }

    #[test]
    fn student_t_multipliers_match_closed_forms() {
        let p = 0.998_650_101_968_369_9; // Φ(3) (Abramowitz & Stegun Table 26.1)
        assert_relative_eq!(crate::observe::com::normal_cdf(3.0), p, max_relative = 1e-12);
        // ν = 1 (Cauchy): t = tan(π(p − ½)); ν = 2: t = α √(2/(1 − α²)), α = 2p − 1.
        let cauchy = (std::f64::consts::PI * (p - 0.5)).tan();
        let a = 2.0 * p - 1.0;
        let two = a * (2.0 / (1.0 - a * a)).sqrt();
        assert_relative_eq!(error_multiplier(3.0, Some(1.0)), cauchy, max_relative = 1e-3);
        assert_relative_eq!(error_multiplier(3.0, Some(2.0)), two, max_relative = 1e-4);
        // ν = 3: the CDF 1/2 + [t/(√3 (1 + t²/3)) + atan(t/√3)]/π at the multiplier is Φ(3).
        let t = error_multiplier(3.0, Some(3.0));
        let s3 = 3f64.sqrt();
        let cdf = 0.5 + (t / (s3 * (1.0 + t * t / 3.0)) + (t / s3).atan()) / std::f64::consts::PI;
        assert_relative_eq!(cdf, p, max_relative = 1e-6);
        assert_relative_eq!(t, 9.22, epsilon = 0.01);
        // No degrees of freedom: z itself.
        // Many degrees of freedom: Cornish–Fisher's z + (z³ + z)/(4ν) (Abramowitz & Stegun 26.7.5)
        // at ν = 10⁴ and 10⁵; beyond, z.
        for nu in [1e4, 1e5] {
            assert_relative_eq!(error_multiplier(3.0, Some(nu)), 3.0 + 30.0 / (4.0 * nu), max_relative = 1e-7);
        }
        assert_eq!(error_multiplier(3.0, Some(1e7)), 3.0);
        assert_eq!(error_multiplier(3.0, None), 3.0);
    }

    #[test]
    fn welch_degrees_of_freedom_combine_the_two_spreads() {
        let spread = |e: f64, nu: f64| Measured { degrees_of_freedom: Some(nu), ..Measured::new(1.0, e) };
        // Equal errors on K − 1 = 3 each: ν = 2·3; one side exact: the other's ν.
        assert_relative_eq!(welch_degrees_of_freedom(&spread(0.1, 3.0), &spread(0.1, 3.0)).unwrap(), 6.0);
        assert_relative_eq!(welch_degrees_of_freedom(&spread(0.1, 3.0), &Measured::new(1.0, 0.0)).unwrap(), 3.0);
        // A well-known error beside a spread raises ν: (0.01 + 0.01)² / (0.01²/3) = 12.
        assert_relative_eq!(welch_degrees_of_freedom(&spread(0.1, 3.0), &Measured::new(1.0, 0.1)).unwrap(), 12.0);
        assert_eq!(welch_degrees_of_freedom(&Measured::new(1.0, 0.1), &Measured::new(1.0, 0.1)), None);
        assert_eq!(welch_degrees_of_freedom(&spread(0.0, 3.0), &spread(0.0, 3.0)), None);
    }

    /// Two engines that agree, four seeds each: the Welch threshold keeps the false-alarm rate
    /// at the normal tail of z = 3 (0.27 %); the normal z on the same spreads raises it about
    /// tenfold (t on ≈ 6 degrees of freedom beyond 3).
    #[test]
    fn four_seeds_per_side_keep_the_false_alarm_rate_z_promises() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (trials, k) = (40_000, 4);
        let (mut welch, mut normal) = (0, 0);
        for _ in 0..trials {
            let mut side = || {
                let v: Vec<f64> = (0..k).map(|_| StandardNormal.sample(&mut rng)).collect();
                let m = crate::observe::stats::mean(&v);
                let e = crate::observe::stats::standard_error_of_mean(&v);
                Measured { degrees_of_freedom: Some(k as f64 - 1.0), ..Measured::new(m, e) }
            };
            let (a, b) = (side(), side());
            welch += usize::from(compare("x", a, b, 3.0, 0.0, 0.0).outcome == Outcome::Disagree);
            let plain = |m: Measured| Measured { degrees_of_freedom: None, ..m };
            normal += usize::from(compare("x", plain(a), plain(b), 3.0, 0.0, 0.0).outcome == Outcome::Disagree);
        }
        let (welch, normal) = (welch as f64 / trials as f64, normal as f64 / trials as f64);
        // 0.27 % of 40 000 is 108 ± 10 false alarms; Welch's approximation is good to ~20 % here.
        assert!((0.0015..0.0040).contains(&welch), "Welch false-alarm rate {welch}");
        assert!(normal > 0.015, "normal-z false-alarm rate {normal}");
    }
}
