//! The documented outputs against what a real run writes: every key of `summary.json` is in
//! docs/reference/outputs.md, the run directory's README.md lists its files, and its Python lines read
//! the same numbers as the Rust readers (run with the system Python and numpy, which
//! scripts/test.sh installs; GRANCLUST_REQUIRE_LAMMPS=1 there makes a missing numpy fail).

use crate::common::{bin, tmp};

const DOCS: &str = include_str!("../../docs/reference/outputs.md");

fn documented(key: &str) -> bool {
    DOCS.contains(&format!("`{key}`"))
}

/// The keys of a JSON object, and of the objects it holds (arrays: their first element), that
/// docs/reference/outputs.md does not name.
pub fn undocumented_keys(v: &serde_json::Value) -> Vec<String> {
    let mut out = vec![];
    let mut stack = vec![v];
    while let Some(v) = stack.pop() {
        match v {
            serde_json::Value::Object(m) => {
                for (k, inner) in m {
                    if !documented(k) {
                        out.push(k.clone());
                    }
                    stack.push(inner);
                }
            }
            serde_json::Value::Array(a) => stack.extend(a.first()),
            _ => {}
        }
    }
    out.sort();
    out.dedup();
    out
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
    assert!(missing.is_empty(), "summary.json keys not in docs/reference/outputs.md: {missing:?}");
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

/// Every CSV granclust writes has its header line, exactly, in docs/reference/outputs.md
/// (`file`: `header`), so a renamed or added column fails here until the reference says so.
#[test]
fn every_csv_header_the_code_writes_is_in_the_reference() {
    use granclust::io::table::header;
    let headers = [
        ("timeseries.csv", header::<granclust::record::series::SeriesRow>()),
        ("profile.csv", header::<granclust::run::analyze::ProfileRow>()),
        ("com_pdf.csv", header::<granclust::run::analyze::ComPdfRow>()),
        ("com_acf.csv", header::<granclust::run::analyze::ComAcfRow>()),
        ("hexatic.csv", header::<granclust::run::analyze::HexaticRow>()),
        ("hexatic_series.csv", header::<granclust::run::analyze::HexaticSeriesRow>()),
        ("sweep.csv", header::<granclust::sweep::Row>()),
        ("sweep_by_n.csv", header::<granclust::sweep::AggregateRow>()),
        ("crosscheck.csv", header::<granclust::record::crosscheck::ProfileComparisonRow>()),
        ("wall_runs.csv", header::<granclust::record::wall_runs::WallRun>()),
        ("tradeoff.csv", header::<granclust::record::tradeoff::TradeoffRow>()),
        ("coverage.csv", header::<granclust::study::coverage::CoverageRow>()),
        ("theory_profile.csv", header::<granclust::study::theory::TheoryRow>()),
        ("stability_kf.csv", header::<granclust::study::stability::MarginalPoint>()),
        ("stability_kmax.csv", header::<granclust::theory::stability::KmaxRow>()),
        ("fig1_snapshots.csv", header::<granclust::study::figures::Fig1Row>()),
        ("fig2_profiles.csv", header::<granclust::study::figures::Fig2Row>()),
        ("fig2b_marginal.csv", header::<granclust::study::figures::MarginalRow>()),
        ("fig2b_kmax.csv", header::<granclust::study::figures::KmaxRow>()),
        ("fig3_nmax_sigma.csv", header::<granclust::study::figures::Fig3Row>()),
        ("fig4_com_pdf.csv", header::<granclust::study::figures::Fig4Row>()),
        ("fig_relaxation_time.csv", header::<granclust::study::figures::FigHkRow>()),
        ("fig_hexatic_order.csv", header::<granclust::study::figures::FigOrderRow>()),
    ];
    let missing: Vec<String> = headers
        .iter()
        .filter(|(file, head)| !DOCS.contains(&format!("`{file}`: `{head}`")))
        .map(|(file, head)| format!("`{file}`: `{head}`"))
        .collect();
    assert!(missing.is_empty(), "docs/reference/outputs.md lacks these headers:\n{}", missing.join("\n"));
}

/// Every key of a plan (`plan.json`: the report, an entry, a candidate) and of the calibration
/// (`calibration.toml`: its point kinds and their keys) is in docs/reference/outputs.md.
#[test]
fn every_plan_and_calibration_key_is_in_the_reference() {
    use granclust::plan::{Calibration, PlanOptions, Target, plan};
    let scene = granclust::scene::Scene::default_scene();
    let opts =
        PlanOptions { ns: vec![2761], target: Target::Sigma(0.05), cores: 2, calibration: Calibration::embedded() };
    let report = serde_json::to_value(plan(&scene, &opts).unwrap()).unwrap();
    let entry = &report["entries"][0];
    let candidate = &entry["candidates"][0];
    let cal = serde_json::to_value(Calibration::embedded()).unwrap();
    let mut keys: Vec<String> = vec![];
    for v in [&report, entry, candidate, &cal, &cal["system"]] {
        keys.extend(v.as_object().unwrap().keys().cloned());
    }
    for kind in ["native", "collapse", "relaxation", "lammps", "tc_accuracy"] {
        keys.extend(cal[kind][0].as_object().unwrap().keys().cloned());
    }
    let missing: Vec<&String> = keys.iter().filter(|k| !documented(k)).collect();
    assert!(missing.is_empty(), "plan and calibration keys not in docs/reference/outputs.md: {missing:?}");
}
