//! Observables on engine trajectories against exact results, and error bars that are honest
//! over repeated seeds (issue 3).

use crate::common::{analyse, scene, simulate};
use approx::assert_abs_diff_eq;
use approx::assert_relative_eq;

/// ε = 1 with a thermal wall is equilibrium at T0 in a dilute gas: flat profile at
/// n = N/(π R_w²), T(r) = T0, and a centre of mass close to the mean of N independent uniform
/// points in the disk of radius R_w = R − d/2, for which ⟨r_m²⟩ = ⟨r²⟩/N = R_w²/(2N).
///
/// Hard disks are not quite independent: r_m is a long-wavelength density mode, whose
/// fluctuations are reduced by the structure factor S(k→0) = [∂(βp)/∂n]⁻¹ = [d(φZ)/dφ]⁻¹,
/// with Z(φ) from Henderson's equation of state, (1 + φ²/8)/(1 − φ)². At φ = N d²/(4R_w²)
/// = 0.016 that is S = 0.938, a 6 % effect that this run resolves (first seen as a 3σ miss of
/// the bare independent-particle value). The test checks both: the corrected value within 3σ,
/// the independent-particle value within 10 %.
#[test]
fn elastic_thermal_wall_gives_flat_profile_t0_and_independent_particle_sigma() {
    let (r, n) = (40.0, 100usize);
    let s = scene(&format!(
        "[container]\nradius = {r}\n[particles]\nn = {n}\n[collisions]\nrestitution = 1.0\n[wall]\nkind = \"thermal\"\n[run]\nseed = 3\nproduction = 1.0\n"
    ));
    let tr = simulate(&s, 500.0, 60_000.0, 20.0, 2.0);
    let an = analyse(&tr, r, 500.0, 8);
    let rw = r - 0.5;
    let nc = 2.0 / 3f64.sqrt();
    let want = n as f64 / (std::f64::consts::PI * rw * rw) / nc;
    let mut chi2 = 0.0;
    // The last bin straddles R_w (centres cannot pass it): use the bins inside.
    for b in &an.profile[..7] {
        chi2 += ((b.density_box.value - want) / b.density_box.error).powi(2);
        assert!(
            (b.temperature - 1.0).abs() < 4.0 * b.temperature_error + 0.01,
            "T = {} ± {}",
            b.temperature,
            b.temperature_error
        );
    }
    // χ² with 7 degrees of freedom: P(χ² > 24.3) = 0.001.
    assert!(chi2 < 24.3, "profile not flat: chi2 = {chi2}");
    assert_abs_diff_eq!(an.mean_temperature_over_t0, 1.0, epsilon = 0.02);
    let s2 = an.com.sigma2_over_r2;
    let independent = rw * rw / (2.0 * n as f64) / (r * r);
    let phi = n as f64 / (4.0 * rw * rw);
    let z = (1.0 + phi * phi / 8.0) / (1.0 - phi).powi(2);
    let dz = (phi / 4.0) / (1.0 - phi).powi(2) + 2.0 * (1.0 + phi * phi / 8.0) / (1.0 - phi).powi(3);
    let s0 = 1.0 / (z + phi * dz);
    let corrected = independent * s0;
    eprintln!("sigma^2/R^2 = {} ± {}; independent {independent}, with S(0) = {s0:.4}: {corrected}", s2.value, s2.error);
    assert!((s2.value - corrected).abs() < 3.0 * s2.error, "sigma^2/R^2 = {} ± {} vs {corrected}", s2.value, s2.error);
    assert_relative_eq!(s2.value, independent, max_relative = 0.1);
    assert!(s2.error / independent < 0.05, "the test must resolve sigma^2 to 5 %");
    assert!(an.com.gaussian, "the mean of 100 uniform points is Gaussian to good accuracy");
}

/// Over 8 seeds of the same small seed scene, the spread of n_max/n_c and σ/R matches the
/// error bars each run reports: the ratio (std over seeds)/(mean reported error) must lie in
/// [0.5, 2] (with 8 seeds the sample std itself is uncertain by ~27 %).
#[test]
fn error_bars_match_the_spread_over_seeds() {
    let (r, n) = (30.0, 300usize);
    let mut nmax = vec![];
    let mut nmax_err = vec![];
    let mut sig = vec![];
    let mut sig_err = vec![];
    for seed in 1..=8 {
        let s = scene(&format!(
            "[container]\nradius = {r}\n[particles]\nn = {n}\n[collisions]\nrestitution = 0.888\n[wall]\nkind = \"thermal\"\n[run]\nseed = {seed}\nproduction = 1.0\n"
        ));
        let tr = simulate(&s, 1000.0, 12_000.0, 10.0, 1.0);
        let an = analyse(&tr, r, 1000.0, 10);
        nmax.push(an.n_max_over_nc);
        nmax_err.push(an.n_max_over_nc_error);
        sig.push(an.com.sigma_over_r);
        sig_err.push(an.com.sigma_over_r_error);
    }
    let std = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    for (name, v, e) in [("n_max", &nmax, &nmax_err), ("sigma", &sig, &sig_err)] {
        let ratio = std(v) / mean(e);
        eprintln!("{name}: values {v:?}, spread/reported = {ratio:.2}");
        assert!((0.5..=2.0).contains(&ratio), "{name}: spread {} vs reported {}", std(v), mean(e));
    }
}
