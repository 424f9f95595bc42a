//! `cross-check --native DIR --lammps DIR`: finished runs compared without re-running them,
//! their numbers carried into the verdicts unchanged, runs of different systems refused.

use crate::common::{bin, tmp_dir};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/crosscheck_small.toml");

fn run(dir: &std::path::Path, sets: &[&str]) {
    let mut c = bin();
    c.args(["run", SCENE, "--out"]).arg(dir);
    for s in sets {
        c.args(["--set", s]);
    }
    let o = c.output().expect("granclust runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn analysis(dir: &std::path::Path) -> serde_json::Value {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    s["analysis"].clone()
}

/// `granclust cross-check ARGS --native NATIVE [--lammps LAMMPS] --out OUT`.
fn cross_check(
    args: &[&str],
    native: &std::path::Path,
    lammps: Option<&std::path::Path>,
    out: &std::path::Path,
) -> std::process::Output {
    let mut c = bin();
    c.arg("cross-check").args(args).arg("--native").arg(native);
    if let Some(l) = lammps {
        c.arg("--lammps").arg(l);
    }
    c.arg("--out").arg(out).output().expect("granclust runs")
}

#[test]
fn finished_runs_are_compared_as_they_are() {
    let root = tmp_dir("cc-finished");
    let (a, b, c, out) = (root.join("a"), root.join("b"), root.join("c"), root.join("cc"));
    run(&a, &["run.production=600"]);
    // Another seed stands in for the second engine: the comparison reads directories only.
    run(&b, &["run.production=600", "run.seed=4"]);
    let o = cross_check(&[], &a, Some(&b), &out);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1), "{err}");
    assert!(!out.join("native").exists() && !out.join("lammps").exists(), "nothing is re-run");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("crosscheck.json")).unwrap()).unwrap();
    assert!(r["lammps"].as_bool().unwrap());
    assert_eq!(r["lammps_dir"].as_str().unwrap(), b.to_str().unwrap());
    let (aa, ab) = (analysis(&a), analysis(&b));
    let t =
        r["verdicts"].as_array().unwrap().iter().find(|v| v["quantity"] == "mean_temperature_over_T0").unwrap().clone();
    assert_eq!(t["a"]["value"], aa["mean_temperature_over_T0"], "{t}");
    assert_eq!(t["b"]["value"], ab["mean_temperature_over_T0"], "{t}");
    let diff = aa["mean_temperature_over_T0"].as_f64().unwrap() - ab["mean_temperature_over_T0"].as_f64().unwrap();
    assert!((t["difference"].as_f64().unwrap() - diff).abs() < 1e-15, "{t}");
    let md = std::fs::read_to_string(out.join("crosscheck.md")).unwrap();
    assert!(md.contains("not re-run"), "{md}");

    // Another system is refused with the key that differs; --set with --native too.
    run(&c, &["run.production=600", "particles.n=140"]);
    let o = cross_check(&[], &a, Some(&c), &root.join("cc2"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("particles.n = 140") && err.contains("150"), "{err}");
    let o = cross_check(&["--set", "particles.n=100"], &a, None, &root.join("cc3"));
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--set"));
}
