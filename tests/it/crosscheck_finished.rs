//! `cross-check --native DIR --lammps DIR`: finished runs compared without re-running them,
//! their numbers carried into the verdicts unchanged, runs of different systems refused.

use crate::common::{bin, csv_table, tmp_dir};

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/crosscheck-small.toml");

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

/// Four finished LAMMPS runs of one scene at distinct seeds are one side, judged by the spread
/// over them (mean, sd/√4), against the native run's own bars; two or three runs, a repeated
/// seed, another scene, or `--seeds` with them are refused in one line.
#[test]
fn finished_lammps_seeds_are_judged_by_their_spread() {
    let root = tmp_dir("cc-lammps-seeds");
    let a = root.join("a");
    run(&a, &["run.production=600"]);
    // Native runs at other seeds stand in for LAMMPS's: the comparison reads directories only.
    let seeds: Vec<std::path::PathBuf> = (4..8).map(|k| root.join(format!("l{k}"))).collect();
    for (k, d) in (4..8).zip(&seeds) {
        run(d, &["run.production=300", &format!("run.seed={k}")]);
    }
    let cc = |lammps: &[&std::path::Path], extra: &[&str], out: &str| {
        let mut c = bin();
        c.arg("cross-check").args(extra).arg("--native").arg(&a).arg("--lammps");
        c.args(lammps).arg("--out").arg(root.join(out)).output().unwrap()
    };
    let all: Vec<&std::path::Path> = seeds.iter().map(|p| p.as_path()).collect();
    // Every file of the runs compared, with its modification time: a comparison only reads.
    let stamps = || -> Vec<(std::path::PathBuf, std::time::SystemTime)> {
        let mut v = vec![];
        for d in seeds.iter().chain([&a]) {
            for e in std::fs::read_dir(d).unwrap() {
                let e = e.unwrap();
                v.push((e.path(), e.metadata().unwrap().modified().unwrap()));
            }
        }
        v.sort();
        v
    };
    let before = stamps();
    let o = cc(&all, &[], "cc");
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("as Student's t on the seeds' Welch degrees of freedom"), "{stdout}");
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("cc/crosscheck.json")).unwrap()).unwrap();
    assert_eq!(r["lammps_seeds"], 4, "{r}");
    assert_eq!(r["lammps_dirs"].as_array().unwrap().len(), 4);
    let v: Vec<f64> = seeds.iter().map(|d| analysis(d)["mean_temperature_over_T0"].as_f64().unwrap()).collect();
    let mean = v.iter().sum::<f64>() / 4.0;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 3.0).sqrt();
    let t = r["verdicts"].as_array().unwrap().iter().find(|v| v["quantity"] == "mean_temperature_over_T0").unwrap();
    approx::assert_relative_eq!(t["b"]["value"].as_f64().unwrap(), mean, max_relative = 1e-12);
    approx::assert_relative_eq!(t["b"]["error"].as_f64().unwrap(), sd / 2.0, max_relative = 1e-12);
    assert_eq!(t["b"]["reliable"], true);
    // The native side keeps its own run's numbers.
    assert_eq!(t["a"]["value"], analysis(&a)["mean_temperature_over_T0"]);
    // The spread has 3 degrees of freedom and the native bar none, so the difference has
    // Welch's ν = (σ_a² + σ_b²)² / (σ_b⁴/3), and the threshold is Student's t there.
    assert_eq!(t["b"]["degrees_of_freedom"], 3.0);
    assert!(t["a"].get("degrees_of_freedom").is_none(), "{t}");
    let (ea, eb) = (t["a"]["error"].as_f64().unwrap(), t["b"]["error"].as_f64().unwrap());
    let nu = (ea * ea + eb * eb).powi(2) / (eb.powi(4) / 3.0);
    approx::assert_relative_eq!(t["welch_degrees_of_freedom"].as_f64().unwrap(), nu, max_relative = 1e-12);
    approx::assert_relative_eq!(
        t["error_multiplier"].as_f64().unwrap(),
        granclust::compare::error_multiplier(3.0, Some(nu)),
        max_relative = 1e-12
    );
    assert!(t["error_multiplier"].as_f64().unwrap() > 3.0, "{t}");
    let md = std::fs::read_to_string(root.join("cc/crosscheck.md")).unwrap();
    assert!(
        md.contains("LAMMPS by the spread over its 4 seeds")
            && md.contains("The LAMMPS side is the 4 finished runs")
            && md.contains("Student's t at the difference's Welch–Satterthwaite degrees of freedom"),
        "{md}"
    );
    // Refused, one line each, nothing written.
    let refused = |o: std::process::Output, want: &str, out: &str| {
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(want), "{want}: {e}");
        assert_eq!(e.trim().lines().count(), 1, "{e}");
        assert!(!root.join(out).exists(), "{out}");
    };
    refused(cc(&all[..3], &[], "c3"), "--lammps given 3 runs: allowed: 1", "c3");
    refused(cc(&[all[0], all[1], all[2], all[0]], &[], "rep"), "repeats", "rep");
    refused(cc(&[all[0], all[1], all[2], &a], &[], "other"), "differs", "other");
    refused(cc(&all, &["--seeds", "4"], "s4"), "the finished LAMMPS runs are the ensemble", "s4");
    // The same four runs as the native side (how a `--seeds K` cross-check is re-judged):
    // the native side is their spread with 3 degrees of freedom, LAMMPS (here `a`) its own bars.
    let flip = |native: &[&std::path::Path], out: &str| {
        let mut c = bin();
        c.arg("cross-check").arg("--native").args(native).arg("--lammps").arg(&a);
        c.arg("--out").arg(root.join(out)).output().unwrap()
    };
    let o = flip(&all, "flip");
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("flip/crosscheck.json")).unwrap()).unwrap();
    assert_eq!((r["seeds"].as_u64(), r["lammps_seeds"].as_u64()), (Some(4), Some(1)), "{r}");
    assert_eq!(r["native_dirs"].as_array().unwrap().len(), 4);
    let t = r["verdicts"].as_array().unwrap().iter().find(|v| v["quantity"] == "mean_temperature_over_T0").unwrap();
    approx::assert_relative_eq!(t["a"]["value"].as_f64().unwrap(), mean, max_relative = 1e-12);
    approx::assert_relative_eq!(t["a"]["error"].as_f64().unwrap(), sd / 2.0, max_relative = 1e-12);
    let (ea, eb) = (t["a"]["error"].as_f64().unwrap(), t["b"]["error"].as_f64().unwrap());
    let nu = (ea * ea + eb * eb).powi(2) / (ea.powi(4) / 3.0);
    approx::assert_relative_eq!(t["welch_degrees_of_freedom"].as_f64().unwrap(), nu, max_relative = 1e-12);
    let md = std::fs::read_to_string(root.join("flip/crosscheck.md")).unwrap();
    assert!(
        md.contains("the native side judged by the spread over its 4 seeds") && md.contains("The native side is the 4"),
        "{md}"
    );
    refused(flip(&all[..3], "f3"), "--native given 3 runs: allowed: 1", "f3");
    refused(flip(&[all[0], all[1], all[2], &a], "fother"), "its scene differs", "fother");
    assert_eq!(stamps(), before, "the finished runs compared were written to");
}

/// `model-errors --collect`: a cross-check's differences with reliable bars become rows of a
/// wall_runs.csv, recomputed here from crosscheck.json; what is not a one-against-one
/// cross-check is refused in one line, and nothing is written.
#[test]
fn collected_wall_runs_are_the_cross_checks_own_differences() {
    let root = tmp_dir("cc-collect");
    let (a, b, out) = (root.join("a"), root.join("b"), root.join("cc"));
    run(&a, &["run.production=600"]);
    run(&b, &["run.production=600", "run.seed=4", "lammps.wall=exact", "lammps.kn=1e4"]);
    let o = cross_check(&[], &a, Some(&b), &out);
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("crosscheck.json")).unwrap()).unwrap();
    // Every key of the report, its verdicts and its model errors is in the reference.
    let undocumented = crate::outputs::undocumented_keys(&r);
    assert!(undocumented.is_empty(), "crosscheck.json keys not in docs/reference/outputs.md: {undocumented:?}");
    let c = &r["compared"];
    assert_eq!(c["n"], 150, "{c}");
    assert_eq!(c["lammps_kn"], 1e4, "{c}");
    assert_eq!(c["lammps_wall"], "exact", "{c}");
    assert_eq!(c["lammps_production"], 600.0, "{c}");
    // δ/d = 1.33 √(T0/kn) (docs/physics.md §5).
    assert!((c["typical_overlap_over_d"].as_f64().unwrap() - 0.0133).abs() < 1e-4, "{c}");
    let csv = root.join("wall_runs.csv");
    let o = bin()
        .args(["model-errors", "--set", "lammps.wall=exact", "--collect"])
        .arg(&out)
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    let reliable: Vec<&serde_json::Value> = r["verdicts"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|v| v["a"]["reliable"].as_bool().unwrap() && v["b"]["reliable"].as_bool().unwrap())
        .collect();
    if reliable.is_empty() {
        assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stderr).contains("no quantity has reliable error bars"));
        assert!(!csv.exists());
    } else {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rows = csv_table(&csv);
        assert_eq!(rows.len(), reliable.len(), "{rows:?}");
        for (row, v) in rows.iter().zip(&reliable) {
            assert_eq!(row["quantity"], v["quantity"].as_str().unwrap());
            let f = |k: &str| row[k].parse::<f64>().unwrap();
            let (qa, qb) = (v["a"]["value"].as_f64().unwrap(), v["b"]["value"].as_f64().unwrap());
            assert!((f("relative_difference") - (qb / qa - 1.0)).abs() < 1e-12, "{row:?}");
            assert_eq!(f("kn"), 1e4);
            assert_eq!(row["lammps_wall"], "exact");
        }
        // The printed model errors pool them into the exact wall's terms.
        let md = String::from_utf8_lossy(&o.stdout);
        assert!(md.contains("pooled with 1 long run at N = 150"), "{md}");
    }
    // A run directory is not a cross-check; a missing --out is refused by the parser.
    let bad = root.join("bad.csv");
    let o = bin().args(["model-errors", "--collect"]).arg(&a).arg("--out").arg(&bad).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("no crosscheck.json: not a cross-check directory"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!bad.exists());
    let o = bin().args(["model-errors", "--collect"]).arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", String::from_utf8_lossy(&o.stderr));
    // A comparison over K seeds per engine is collected, its streams' temperature not divided
    // out (the spread over seeds holds it); a same-start one is refused. Both are this
    // report with the keys a `--seeds` cross-check writes.
    let as_seeds = |name: &str, same_start: bool| -> std::path::PathBuf {
        let mut j = r.clone();
        j["seeds"] = 4.into();
        j["lammps_seeds"] = (if same_start { 1 } else { 4 }).into();
        j["same_start"] = same_start.into();
        j["compared"]["lammps_realized_wall_temperature_over_T0"] = 0.99.into();
        j["compared"]["lammps_realized_wall_temperature_over_T0_error"] = 0.002.into();
        for v in j["verdicts"].as_array_mut().unwrap() {
            v["a"]["reliable"] = true.into();
            v["b"]["reliable"] = true.into();
        }
        let d = root.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("crosscheck.json"), serde_json::to_string(&j).unwrap()).unwrap();
        d
    };
    let seeds_csv = root.join("seeds.csv");
    let o = bin()
        .args(["model-errors", "--set", "lammps.wall=exact", "--collect"])
        .arg(as_seeds("seeds", false))
        .arg("--out")
        .arg(&seeds_csv)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = csv_table(&seeds_csv);
    assert_eq!(rows.len(), 5, "{rows:?}");
    for row in &rows {
        assert_eq!(row["seeds"], "4", "{row:?}");
        assert!(row["lammps_realized_wall_temperature_over_T0"].parse::<f64>().unwrap().is_nan(), "{row:?}");
    }
    let same_csv = root.join("same.csv");
    let o = bin()
        .args(["model-errors", "--collect"])
        .arg(as_seeds("same", true))
        .arg("--out")
        .arg(&same_csv)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("from one start (a short window)"), "{err}");
    assert!(!same_csv.exists());
}
