//! `granclust run` end to end through the real binary: outputs, determinism, errors.

use crate::common::{bin, tmp};
use granclust::io::snapshot;
use std::path::Path;

const SMALL: &[&str] = &[
    "--set",
    "particles.n=200",
    "--set",
    "container.radius=25",
    "--set",
    "run.warmup=50",
    "--set",
    "run.production=200",
    "--set",
    "run.snapshot_interval=10",
];

fn run(out: &Path, extra: &[&str]) -> std::process::Output {
    bin().arg("run").arg("--out").arg(out).args(SMALL).args(extra).output().unwrap()
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn run_writes_documented_outputs() {
    let out = tmp("outputs");
    let o = run(&out, &["--check"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    for key in [
        "scene",
        "seed",
        "crate_version",
        "events",
        "collisions",
        "wall_hits",
        "simulated_time",
        "energy_injected",
        "energy_dissipated",
        "wall_clock_seconds",
        "collisions_per_second",
        "simulated_time_per_wall_second",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(s["simulated_time"], 250.0);
    assert_eq!(s["status"], "completed");
    assert!(s["checks"]["count"].as_u64().unwrap() >= 250);
    // Snapshots: production 200 every 10 from t = 50 → 21 frames, readable by the crate's reader.
    let snaps = snapshot::read(&out.join("snapshots.bin")).unwrap();
    assert_eq!(snaps.frames.len(), 21);
    assert_eq!(s["snapshots_written"], 21);
    assert_eq!(snaps.frames[0].time, 50.0);
    assert_eq!(snaps.frames[20].time, 250.0);
    assert!(!snaps.truncated);
    // Time series: t = 0, 1, …, 250.
    let ts = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert_eq!(ts.lines().count(), 1 + 251);
    // The energy budget closes.
    assert!(s["energy_budget_residual"].as_f64().unwrap().abs() < 1e-12);
    // The final state reloads: a continuation run from it starts where the first ended.
    let out2 = tmp("reload");
    let state = out.join("final_state.bin");
    let o = run(
        &out2,
        &[
            "--set",
            "particles.placement=\"file\"",
            "--set",
            &format!("particles.state={:?}", state.display().to_string()),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (_, f1) = snapshot::read_state(&state).unwrap();
    let ts2 = std::fs::read_to_string(out2.join("timeseries.csv")).unwrap();
    let ke2: f64 = ts2.lines().nth(1).unwrap().split(',').nth(3).unwrap().parse().unwrap();
    let ke1: f64 = f1.v.iter().map(|v| 0.5 * (v[0] * v[0] + v[1] * v[1])).sum();
    assert_eq!(ke1, ke2);
    for d in [out, out2] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn same_seed_same_bytes_different_seed_different_trajectory() {
    let (a, b, c) = (tmp("seed-a"), tmp("seed-b"), tmp("seed-c"));
    assert!(run(&a, &[]).status.success());
    assert!(run(&b, &[]).status.success());
    assert!(run(&c, &["--set", "run.seed=2"]).status.success());
    for f in ["snapshots.bin", "timeseries.csv", "final_state.bin"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
    let strip = |mut v: serde_json::Value| {
        for k in [
            "wall_clock_seconds",
            "collisions_per_second",
            "events_per_second",
            "simulated_time_per_wall_second",
            "wall_seconds_per_time_unit",
        ] {
            v.as_object_mut().unwrap().remove(k);
        }
        v
    };
    assert_eq!(strip(summary(&a)), strip(summary(&b)));
    assert_ne!(std::fs::read(a.join("timeseries.csv")).unwrap(), std::fs::read(c.join("timeseries.csv")).unwrap());
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn bad_input_is_one_line_exit_2_and_no_clobber() {
    let out = tmp("bad");
    let o = run(&out, &["--set", "collisions.restitution=1.5"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim(), "granclust: error: scene key `collisions.restitution` = 1.5: must be in (0, 1]");
    let o = bin().args(["run", "/nonexistent/scene.toml"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/scene.toml"));
    // A finished run is not overwritten without --force.
    assert!(run(&out, &[]).status.success());
    let o = run(&out, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert!(run(&out, &["--force"]).status.success());
    std::fs::remove_dir_all(out).unwrap();
}

#[test]
fn collapse_stops_with_a_clear_error_and_saves_the_state() {
    let out = tmp("collapse");
    let scene = out.with_extension("toml");
    std::fs::write(
        &scene,
        "[container]\nkind = \"periodic\"\nside = 30.0\n[particles]\nn = 400\n[collisions]\nrestitution = 0.3\n[run]\nproduction = 1e6\nsnapshot_interval = 1000.0\n",
    )
    .unwrap();
    let o = bin().arg("run").arg(&scene).arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("inelastic collapse") && err.contains("collisions.tc"), "{err}");
    assert!(out.join("collapse_state.bin").exists());
    assert_eq!(summary(&out)["status"], "inelastic_collapse");
    snapshot::read_state(&out.join("collapse_state.bin")).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_file(&scene).unwrap();
}

#[test]
fn run_ends_with_an_analysis_and_analyze_refuses_what_is_not_a_run() {
    let out = tmp("analysis");
    let o = run(&out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "profile.csv",
        "com_pdf.csv",
        "com_acf.csv",
        "analysis.md",
        "snapshot.png",
        "profile.svg",
        "com_pdf.png",
        "com_acf.png",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let s = summary(&out);
    assert!(s["n_max_over_nc"].as_f64().unwrap() > 0.0);
    assert!(s["sigma_over_R"].as_f64().unwrap() > 0.0);
    assert!(s["analysis"]["steady_state"]["analysed_snapshots"].as_u64().unwrap() >= 10);
    // A 200-time-unit run holds few independent looks at the centre of mass: said plainly.
    let warnings = s["analysis"]["warnings"].as_array().unwrap();
    assert!(warnings.iter().any(|w| w.as_str().unwrap().contains("run too short for sigma")), "{warnings:?}");
    // profile.csv: header + 50 bins; densities integrate to N over the circle.
    let p = std::fs::read_to_string(out.join("profile.csv")).unwrap();
    assert_eq!(p.lines().count(), 51);
    let nc = 2.0 / 3f64.sqrt();
    let total: f64 = p
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            f[3] * nc * std::f64::consts::PI * ((f[1] * 25.0).powi(2) - (f[0] * 25.0).powi(2))
        })
        .sum();
    assert!(approx::abs_diff_eq!(total, 200.0, epsilon = 1e-6), "profile integrates to {total}");
    // analysis.md: units given, errors that were not estimated shown as "—", never NaN.
    let md = std::fs::read_to_string(out.join("analysis.md")).unwrap();
    assert!(md.contains("| quantity | value | error | unit | reliable | note |") && md.contains("| — |"), "{md}");
    // A 200-time-unit run cannot trust its sigma: the table says so, with the production it needs.
    assert!(md.contains("| σ / R |") && md.contains("no: run ≥"), "{md}");
    assert!(!md.contains("NaN") && !md.contains(" ,"), "{md}");
    // The run's own profile figure carries the hydrostatic theory (a thermal wall).
    let svg = std::fs::read_to_string(out.join("profile.svg")).unwrap();
    assert!(svg.contains("Grossman hydrostatics") && svg.contains("Enskog-type hydrostatics"));

    let empty = tmp("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = bin().arg("analyze").arg(&empty).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a granclust run directory"));
    std::fs::write(empty.join("snapshots.bin.partial"), b"x").unwrap();
    let o = bin().arg("analyze").arg(&empty).output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("unfinished run"));
    // Too few snapshots: a clear error naming the fix.
    let short = tmp("short");
    let o = bin()
        .arg("run")
        .arg("--out")
        .arg(&short)
        .args([
            "--set",
            "particles.n=50",
            "--set",
            "run.production=40",
            "--set",
            "run.snapshot_interval=10",
            "--no-analyze",
        ])
        .output()
        .unwrap();
    assert!(o.status.success());
    let o = bin().arg("analyze").arg(&short).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("snapshots") && err.contains("run.production"), "{err}");
    for d in [out, empty, short] {
        std::fs::remove_dir_all(d).unwrap();
    }
}
