//! The documented outputs against what a real run writes: every key of `summary.json` is in
//! docs/outputs.md, the run directory's README.md lists its files, and its Python lines read
//! the same numbers as the Rust readers (run with the system Python and numpy, which
//! scripts/test.sh installs; GRANCLUST_REQUIRE_LAMMPS=1 there makes a missing numpy fail).

use crate::common::{bin, tmp};

const DOCS: &str = include_str!("../../docs/outputs.md");

fn documented(key: &str) -> bool {
    DOCS.contains(&format!("`{key}`"))
}

#[test]
fn every_summary_key_is_documented_and_the_readme_reads_from_python() {
    let out = tmp("documented");
    let o = bin()
        .arg("run")
        .arg("--out")
        .arg(&out)
        .args(["--set", "particles.n=200", "--set", "container.radius=20", "--set", "run.warmup=100"])
        .args(["--set", "run.production=600", "--set", "run.snapshot_interval=10"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let mut missing = vec![];
    for (k, v) in s.as_object().unwrap() {
        if !documented(k) {
            missing.push(k.clone());
        }
        if ["events", "checks", "precision", "files"].contains(&k.as_str()) {
            let inner = v.as_object().unwrap();
            let keys: Vec<&String> = if k == "files" {
                inner.values().flat_map(|f| f.as_object().unwrap().keys()).collect()
            } else {
                inner.keys().collect()
            };
            missing.extend(keys.into_iter().filter(|k| !documented(k)).cloned());
        }
    }
    assert!(missing.is_empty(), "summary.json keys not in docs/outputs.md: {missing:?}");
    // The README lists the files present.
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    for f in ["summary.json", "timeseries.csv", "snapshots.bin", "final_state.bin", "profile.csv"] {
        assert!(readme.contains(&format!("| `{f}` |")), "{f} missing from README.md:\n{readme}");
    }
    assert!(!readme.contains("| `collapse_state.bin` |"), "a file not present is not listed");
    assert!(readme.contains(s["run_id"].as_str().unwrap()));
    // Its Python lines, run as written, read what the Rust readers read.
    let py = "/usr/bin/python3";
    let has_numpy = std::process::Command::new(py).args(["-c", "import numpy"]).status().is_ok_and(|s| s.success());
    if !has_numpy {
        assert!(std::env::var_os("GRANCLUST_REQUIRE_LAMMPS").is_none(), "numpy is required here");
        eprintln!("skipped the Python part: no numpy for {py}");
        return;
    }
    let code = readme.split("```python\n").nth(1).unwrap().split("```").next().unwrap();
    let script = format!(
        "{code}print(frames.shape[0], repr(float(frames['time'][-1])), repr(float(frames['xv'][-1, 7, 2])), int(ts['collisions'][-1]))\n"
    );
    let p = std::process::Command::new(py).arg("-c").arg(&script).current_dir(&out).output().unwrap();
    assert!(p.status.success(), "{}", String::from_utf8_lossy(&p.stderr));
    let text = String::from_utf8_lossy(&p.stdout).into_owned();
    let got: Vec<f64> = text.split_whitespace().map(|w| w.parse().unwrap()).collect();
    let snaps = granclust::io::snapshot::read(&out.join("snapshots.bin")).unwrap();
    let last = snaps.frames.last().unwrap();
    let series = granclust::record::series::read(&out.join("timeseries.csv")).unwrap();
    let want = vec![snaps.frames.len() as f64, last.time, last.v[7][0], series.rows.last().unwrap().collisions as f64];
    // Exact: both read the same stored numbers (f32 widened to f64, shortest round-trip text).
    assert_eq!(got, want, "Python (README) against Rust: {text}");
}
