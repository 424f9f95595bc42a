//! Every command's inputs: an empty, missing or foreign directory, a half-finished or
//! interrupted run, too little data, bad numbers: one clear line, exit code 2.

use crate::common::{bin, tmp_dir as fresh_dir};
use std::path::Path;

#[test]
fn commands_refuse_foreign_unfinished_and_thin_inputs() {
    let empty = fresh_dir("in-empty");
    let foreign = fresh_dir("in-foreign");
    std::fs::write(foreign.join("summary.json"), "{\"hello\": 1}").unwrap();
    std::fs::write(foreign.join("sweep.json"), "not json").unwrap();
    let half = fresh_dir("in-half");
    std::fs::write(half.join("timeseries.csv.partial"), "time\n").unwrap();
    let interrupted = fresh_dir("in-interrupted");
    let small = ["--set", "particles.n=60", "--set", "container.radius=10", "--set", "run.warmup=0"];
    let o = bin()
        .args(["run", "--out"])
        .arg(&interrupted)
        .args(small)
        .args(["--set", "run.production=500", "--stop-at", "100"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(130));
    let thin = fresh_dir("in-thin");
    let o = bin()
        .args(["run", "--force", "--no-analyze", "--out"])
        .arg(&thin)
        .args(small)
        .args(["--set", "run.production=15", "--set", "run.snapshot_interval=5"])
        .output()
        .unwrap();
    assert!(o.status.success());
    let missing = empty.join("nope");
    let (lmp_out, ck_out) = (fresh_dir("in-lmp"), fresh_dir("in-ck"));
    let s = |p: &Path| p.display().to_string();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec!["analyze".into(), s(&empty)], "is not a granclust run directory (no summary.json)"),
        (vec!["analyze".into(), s(&missing)], "does not exist or is not a directory"),
        (vec!["analyze".into(), s(&foreign)], "not a granclust run summary (no scene recorded)"),
        (vec!["analyze".into(), s(&half)], "holds an unfinished run (only *.partial files"),
        (vec!["analyze".into(), s(&interrupted)], "holds an interrupted run (checkpoint.bin"),
        (vec!["analyze".into(), s(&thin)], "too little data to analyse: the time series has 16 rows; at least 20"),
        (vec!["figures".into(), s(&empty)], "sweep.json: not a granclust sweep plan: missing"),
        (vec!["figures".into(), s(&foreign)], "sweep.json: not a granclust sweep plan"),
        (vec!["sweep".into(), "--collect".into(), s(&foreign)], "not a granclust sweep plan"),
        (
            vec!["lammps-run".into(), "--lmp".into(), "/nonexistent/lmp".into(), "--out".into(), s(&lmp_out)],
            "LAMMPS not found",
        ),
        (
            vec!["theory".into(), "--f".into(), "2".into()],
            "f = 2: the mean density over close packing must be in (0, 1)",
        ),
        (vec!["theory".into(), "--lambda=-1".into()], "--lambda = -1: must be a finite number in [0, 1e12]"),
        (
            vec!["stability".into(), "--lambda".into(), "1e5".into(), "--f-range".into(), "0.5,0.1".into()],
            "--f-range = \"0.5,0.1\"",
        ),
        (vec!["stability".into()], "give --lambda L for the curve k(f), or --kmax"),
        (vec!["bench".into(), "--long".into(), "5".into()], "--long = 5: allowed: 1e3 to 1e13 events"),
        (
            vec!["run".into(), "--checkpoint-interval=-1".into(), "--out".into(), s(&ck_out)],
            "--checkpoint-interval = -1",
        ),
        (
            vec!["tradeoff".into(), "--only".into(), "tc".into(), "--methods-n".into(), "x".into()],
            "--methods-n = \"x\"",
        ),
    ];
    for (args, want) in cases {
        let o = bin().args(&args).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        assert!(e.contains(want), "{args:?}: want {want:?}, got {e}");
    }
}
