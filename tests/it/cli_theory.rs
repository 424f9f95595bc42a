//! `granclust theory` through the binary: outputs and refusals.

use crate::common::{bin, tmp};
use approx::assert_relative_eq;

#[test]
fn theory_writes_profiles_and_refuses_bad_input() {
    let out = tmp("theory");
    let o = bin().arg("theory").arg("--out").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("theory.json")).unwrap()).unwrap();
    // Default scene: Λ = (32/(3·2.26)) 100² (1 − 0.888²), f = (√3/2π) 2761 / 100².
    let lam = 32.0 / 6.78 * 1e4 * (1.0 - 0.888f64 * 0.888);
    assert_relative_eq!(j["lambda"].as_f64().unwrap(), lam, max_relative = 1e-12);
    assert!((j["f"].as_f64().unwrap() - 3f64.sqrt() / (2.0 * std::f64::consts::PI) * 0.2761).abs() < 1e-12);
    for cr in ["grossman", "enskog"] {
        assert!(j[cr]["normalization_residual"].as_f64().unwrap() <= 1e-10);
        assert!(j[cr]["second_method"]["max_abs_difference_n_over_nc"].as_f64().unwrap() < 1e-6);
    }
    assert!(j["grossman"]["n_max_over_nc"].as_f64().unwrap() < 1.0);
    assert!(j["enskog"]["n_max_over_nc"].as_f64().unwrap() > 1.0);
    let csv = std::fs::read_to_string(out.join("theory_profile.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "r_over_R,n_over_nc_grossman,T_over_T0_grossman,n_over_nc_enskog,T_over_T0_enskog"
    );
    assert_eq!(csv.lines().count(), 202);
    assert!(out.join("theory_profile.png").exists() && out.join("theory_profile.svg").exists());

    for (args, want) in [
        (vec!["--f", "1.0"], "f = 1: the mean density over close packing must be in (0, 1)"),
        (vec!["--f=-0.2"], "f = -0.2"),
        (vec!["--lambda", "nan"], "--lambda = NaN"),
        (vec!["--set", "particles.n=40000"], "particles.n"),
    ] {
        let o = bin().arg("theory").arg("--out").arg(&out).args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(want), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1);
    }
    // Λ = 10⁸ and f = 0.99 directly: the core resolved in the log variable.
    let o = bin()
        .arg("theory")
        .arg("--out")
        .arg(&out)
        .args(["--lambda", "1e8", "--f", "0.99", "--cr", "grossman"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("theory.json")).unwrap()).unwrap();
    assert!(j["grossman"]["log10_one_minus_n_max_over_nc"].as_f64().unwrap() < -1000.0);
}

#[test]
fn stability_writes_the_marginal_curve_and_refuses_bad_input() {
    let out = tmp("stability");
    let o = bin()
        .arg("stability")
        .args(["--lambda", "1e5", "--f-range", "0.008,0.013", "--points", "11", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("stability_kf.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "f,k_shooting,k_matrix");
    let mut found = 0;
    for l in csv.lines().skip(1) {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        if v[1].is_finite() {
            found += 1;
            assert!(v[1] < 1.0 && (v[1] - v[2]).abs() < 1e-4, "{l}");
        }
    }
    assert!(found >= 5, "the curve must exist on the window: {csv}");
    assert!(out.join("stability_kf.png").exists() && out.join("stability_kf.svg").exists());
    for (args, want) in [
        (vec!["--lambda=-3"], "--lambda = -3"),
        (vec!["--kmax", "5,1"], "--kmax = \"5,1\": must be two numbers"),
        (vec!["--lambda", "1e5", "--f-range", "0.5,1.5"], "f must stay below 1"),
        (vec![], "give --lambda"),
    ] {
        let o = bin().arg("stability").args(&args).arg("--out").arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains(want), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    }
}
