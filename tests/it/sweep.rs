//! `granclust sweep` through the real binary: local parallel runs, resuming, collecting,
//! bad input, and a real single-node Slurm (scripts/slurm-up.sh; scripts/test.sh starts it and
//! sets GRANCLUST_REQUIRE_SLURM=1, so that a missing cluster fails rather than skips there).

use crate::common::{bin, tmp, tmp_dir};
use approx::assert_abs_diff_eq;
use std::path::Path;
use std::process::{Command, Output};

const SMALL: &[&str] = &[
    "--set",
    "container.radius=20",
    "--set",
    "run.warmup=300",
    "--set",
    "run.production=1500",
    "--set",
    "run.snapshot_interval=15",
];

/// `granclust sweep` of the small scene at the N values `n`, two seeds.
fn sweep_n(out: &Path, n: &str, extra: &[&str]) -> Output {
    bin().arg("sweep").arg("--out").arg(out).args(["--n", n, "--seeds", "2"]).args(SMALL).args(extra).output().unwrap()
}

fn sweep(out: &Path, extra: &[&str]) -> Output {
    sweep_n(out, "100,200", extra)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// sweep.csv as rows of named fields.
fn table(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    crate::common::csv_table(path)
}

/// The physics columns of sweep.csv (everything but wall-clock costs), row by row.
fn physics(path: &Path) -> Vec<String> {
    const SKIP: [&str; 2] = ["wall_clock_seconds", "simulated_time_per_wall_second"];
    table(path)
        .into_iter()
        .map(|r| {
            let mut k: Vec<(&String, &String)> = r.iter().filter(|(k, _)| !SKIP.contains(&k.as_str())).collect();
            k.sort();
            format!("{k:?}")
        })
        .collect()
}

fn f(r: &std::collections::HashMap<String, String>, k: &str) -> f64 {
    r[k].parse().unwrap_or_else(|_| panic!("{k} = {:?}", r[k]))
}

#[test]
fn local_sweep_collects_resumes_and_restarts_killed_runs() {
    let out = tmp("sweep-local");
    let o = sweep(&out, &["--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = table(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 4);
    let mut seen: Vec<(String, String)> = rows.iter().map(|r| (r["n"].clone(), r["seed"].clone())).collect();
    seen.sort();
    assert_eq!(seen, [("100", "1"), ("100", "2"), ("200", "1"), ("200", "2")].map(|(a, b)| (a.into(), b.into())));
    for r in &rows {
        assert_eq!(r["status"], "completed", "{r:?}");
        assert!(f(r, "n_max_over_nc") > 0.0 && f(r, "sigma_over_R") > 0.0 && f(r, "relaxation_time") > 0.0);
        assert_eq!(f(r, "simulated_time"), 1800.0);
        // Each row is the run's own summary.json.
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(&r["dir"]).join("summary.json")).unwrap()).unwrap();
        assert_eq!(s["sigma_over_R"].as_f64().unwrap(), f(r, "sigma_over_R"));
        assert_eq!(s["n"].as_u64().unwrap().to_string(), r["n"]);
    }
    // sweep_by_n.csv against the mean and spread recomputed here from sweep.csv.
    let agg = table(&out.join("sweep_by_n.csv"));
    assert_eq!(agg.len(), 2);
    for a in &agg {
        let vals: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r["n"] == a["n"])
            .map(|r| (f(r, "sigma_over_R"), f(r, "sigma_over_R_error")))
            .collect();
        let mean = (vals[0].0 + vals[1].0) / 2.0;
        let spread = (vals[0].0 - vals[1].0).abs() / 2.0; // sd/√2 for two values
        let prop = (vals[0].1.powi(2) + vals[1].1.powi(2)).sqrt() / 2.0;
        assert_abs_diff_eq!(f(a, "sigma_over_R"), mean, epsilon = 1e-14);
        assert_abs_diff_eq!(f(a, "sigma_over_R_spread_error"), spread, epsilon = 1e-14);
        assert_abs_diff_eq!(f(a, "sigma_over_R_error"), prop, epsilon = 1e-14);
        assert_eq!(a["completed"], "2");
    }
    let before = physics(&out.join("sweep.csv"));

    // Rerun: nothing to do.
    let o = sweep(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("4 already finished (skipped), 0 to run"), "{}", stderr(&o));

    // A killed run (partial files, no summary.json) is restarted cleanly and gives the same numbers.
    let killed = out.join("runs/native-n200-s2");
    std::fs::remove_file(killed.join("summary.json")).unwrap();
    std::fs::write(killed.join("timeseries.csv.partial"), "time,garbage\n1,2\n").unwrap();
    let c = bin().arg("sweep").arg("--collect").arg(&out).output().unwrap();
    assert_eq!(c.status.code(), Some(1), "collect must flag the unfinished run: {}", stderr(&c));
    assert!(stderr(&c).contains("unfinished"), "{}", stderr(&c));
    let o = sweep(&out, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("3 already finished (skipped), 1 to run"), "{}", stderr(&o));
    assert!(!killed.join("timeseries.csv.partial").exists());
    assert_eq!(physics(&out.join("sweep.csv")), before);

    // Extending the sweep appends runs; the same directory with another scene is refused.
    let o = sweep_n(&out, "100,200,300", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 runs added"), "{}", stderr(&o));
    assert_eq!(table(&out.join("sweep.csv")).len(), 6);
    let o = sweep(&out, &["--set", "collisions.restitution=0.9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds a sweep of another scene"), "{}", stderr(&o));
}

#[test]
fn sweep_input_errors_are_one_line() {
    let out = tmp("sweep-bad");
    let cases: [(&[&str], &str); 6] = [
        (&["--n", "100,abc"], "--n = \"100,abc\": `abc` is not a whole number; allowed:"),
        (&["--n", "1"], "N = 1 is below 2"),
        (&["--n", "100", "--seeds", "0"], "--seeds = 0: allowed: 1 to 10000"),
        (&["--n", "100", "--engine", "dem"], "--engine = \"dem\": native, lammps, both or auto"),
        (&["--n", "100", "--executor", "pbs"], "--executor = \"pbs\": allowed: local or slurm"),
        (&["--n", "100,5000"], "scene key `particles.n` = 5000: at most"),
    ];
    for (args, want) in cases {
        let o = bin().arg("sweep").arg("--out").arg(&out).args(SMALL).args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains(want), "{args:?}: {e}");
    }
    let empty = tmp("sweep-empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = bin().arg("sweep").arg("--collect").arg(&empty).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("sweep.json: not a granclust sweep plan: missing"), "{}", stderr(&o));
    std::fs::write(empty.join("sweep.json"), "{\"format\": \"other\"}").unwrap();
    let o = bin().arg("sweep").arg("--collect").arg(&empty).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not a granclust sweep plan"), "{}", stderr(&o));
}

fn slurm_up() -> bool {
    let ok = Command::new("scontrol").arg("ping").output().map(|o| String::from_utf8_lossy(&o.stdout).contains("UP"));
    match ok {
        Ok(true) => true,
        _ => {
            assert!(
                std::env::var_os("GRANCLUST_REQUIRE_SLURM").is_none(),
                "no Slurm controller answers (scripts/slurm-up.sh starts one; SLURM_CONF = {:?})",
                std::env::var_os("SLURM_CONF")
            );
            eprintln!("skipped: no Slurm controller answers");
            false
        }
    }
}

#[test]
fn slurm_sweep_matches_the_local_one() {
    if !slurm_up() {
        return;
    }
    let out = tmp("sweep-slurm");
    let o = sweep(&out, &["--executor", "slurm", "--wait", "--slurm-time", "00:10:00", "--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("submitted Slurm job array"), "{}", stderr(&o));
    let script = std::fs::read_to_string(out.join("slurm/sweep.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --array=0-3%2\n"), "{script}");
    // Every task logged its run.
    let logs: Vec<_> = std::fs::read_dir(out.join("slurm"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".out"))
        .collect();
    assert_eq!(logs.len(), 4);
    let rows = table(&out.join("sweep.csv"));
    assert!(rows.iter().all(|r| r["status"] == "completed"), "{rows:?}");
    // The same sweep run locally gives the same numbers: same seed, scene and binary.
    let local = tmp("sweep-slurm-local");
    let o = sweep(&local, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(physics(&out.join("sweep.csv")), physics(&local.join("sweep.csv")));
    // --collect on its own gives the same table again.
    let before = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let c = bin().arg("sweep").arg("--collect").arg(&out).output().unwrap();
    assert!(c.status.success(), "{}", stderr(&c));
    assert_eq!(std::fs::read_to_string(out.join("sweep.csv")).unwrap(), before);
}

#[test]
fn eight_slurm_tasks_finishing_together_leave_every_row() {
    if !slurm_up() {
        return;
    }
    // Eight tiny runs of one size, submitted by hand (no coordinator collects afterwards):
    // each task rewrites sweep.csv under the table lock after its run, so the last one to
    // take it leaves a table with every row.
    let out = tmp("sweep-slurm-8");
    let o = bin()
        .arg("sweep")
        .arg("--out")
        .arg(&out)
        .args(["--n", "40", "--seeds", "8", "--executor", "slurm", "--no-submit"])
        .args(["--set", "container.radius=10", "--set", "run.warmup=50", "--set", "run.production=400"])
        .args(["--set", "run.snapshot_interval=10"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("sweep.csv").exists(), "nothing collected yet");
    let s = Command::new("sbatch").arg("--wait").arg(out.join("slurm/sweep.sbatch")).output().unwrap();
    assert!(s.status.success(), "{}", stderr(&s));
    let rows = table(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 8, "{rows:?}");
    assert!(rows.iter().all(|r| r["status"] == "completed"), "{rows:?}");
    let mut seeds: Vec<u64> = rows.iter().map(|r| r["seed"].parse().unwrap()).collect();
    seeds.sort_unstable();
    assert_eq!(seeds, (1..=8).collect::<Vec<u64>>());
    // Each run directory is whole and of its own run (the reader checks the file record).
    for r in &rows {
        let a = bin().arg("analyze").arg(out.join(&r["dir"])).output().unwrap();
        assert!(a.status.success(), "{}: {}", r["dir"], stderr(&a));
    }
}

/// Numbers of a CSV column.
fn column(path: &Path, name: &str) -> Vec<f64> {
    table(path).iter().map(|r| f(r, name)).collect()
}

#[test]
fn figures_from_a_sweep() {
    let out = tmp("sweep-figures");
    let o = sweep_n(&out, "100,160,220,280,340", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bin().arg("figures").arg(&out).args(["--stability-points", "3", "--kmax-points", "2"]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let figs = out.join("figures");
    let index = std::fs::read_to_string(figs.join("figures.md")).unwrap();
    for stem in [
        "fig1_snapshots",
        "fig2_profiles",
        "fig2b_marginal",
        "fig3_nmax_sigma",
        "fig4_com_pdf",
        "fig_relaxation_time",
        "fig_hexatic_order",
    ] {
        for ext in ["png", "svg"] {
            let p = figs.join(format!("{stem}.{ext}"));
            assert!(std::fs::metadata(&p).map(|m| m.len() > 1000).unwrap_or(false), "{} missing or empty", p.display());
        }
        assert!(index.contains(&format!("**{stem}**")), "figures.md does not list {stem}");
    }
    // Fig. 2: four N spread over the sweep, ends included; engine points are the mean of the
    // runs' own profile.csv.
    let rows = table(&figs.join("fig2_profiles.csv"));
    let mut ns: Vec<String> = rows.iter().map(|r| r["n"].clone()).collect();
    ns.dedup();
    assert_eq!(ns, ["100", "160", "280", "340"]);
    let p1 = table(&out.join("runs/native-n340-s1/profile.csv"));
    let p2 = table(&out.join("runs/native-n340-s2/profile.csv"));
    let r340: Vec<_> = rows.iter().filter(|r| r["n"] == "340").collect();
    assert_eq!(r340.len(), p1.len());
    for (k, r) in r340.iter().enumerate() {
        let want = 0.5 * (f(&p1[k], "n_over_nc_com") + f(&p2[k], "n_over_nc_com"));
        assert_abs_diff_eq!(f(r, "n_over_nc_com"), want, epsilon = 1e-12);
    }
    // The theory columns against `granclust theory` (which builds Λ from ε and R on its own).
    let th = tmp("sweep-figures-theory");
    let o = bin()
        .arg("theory")
        .args(["--set", "particles.n=340", "--set", "container.radius=20", "--points", "50", "--out"])
        .arg(&th)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let tj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(th.join("theory.json")).unwrap()).unwrap();
    let fig3 = table(&figs.join("fig3_nmax_sigma.csv"));
    let at340 = fig3.iter().find(|r| r["n"] == "340").unwrap();
    for (col, rel) in [("n_max_over_nc_grossman", "grossman"), ("n_max_over_nc_enskog", "enskog")] {
        let want = tj[rel]["n_max_over_nc"].as_f64().unwrap();
        assert!(approx::abs_diff_eq!(f(at340, col), want, epsilon = 1e-9), "{col}: {} vs {want}", f(at340, col));
    }
    // Fig. 3 and h/k against sweep_by_n.csv.
    let agg = table(&out.join("sweep_by_n.csv"));
    let a340 = agg.iter().find(|r| r["n"] == "340").unwrap();
    assert_eq!(f(at340, "sigma_over_R"), f(a340, "sigma_over_R"));
    let honest = f(a340, "sigma_over_R_error").max(f(a340, "sigma_over_R_spread_error"));
    assert_eq!(f(at340, "sigma_over_R_error"), honest);
    // Each point's reliability is its runs' own verdict (filled only if every run's is yes),
    // for σ/R and for n_max about the centre of mass and about the box centre.
    for row in &fig3 {
        for (col, key) in [
            ("sigma_over_R_reliable", "sigma_over_R"),
            ("n_max_over_nc_com_reliable", "n_max_over_nc_com"),
            ("n_max_over_nc_box_reliable", "n_max_over_nc"),
        ] {
            let runs: Vec<bool> = std::fs::read_dir(out.join("runs"))
                .unwrap()
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.file_name().unwrap().to_string_lossy().contains(&format!("-n{}-", row["n"])))
                .filter_map(|p| std::fs::read_to_string(p.join("summary.json")).ok())
                .map(|t| {
                    let v: serde_json::Value = serde_json::from_str(&t).unwrap();
                    v["analysis"]["estimates"][key]["reliable"].as_bool().unwrap()
                })
                .collect();
            assert!(!runs.is_empty(), "{row:?}");
            assert_eq!(row[col], runs.iter().all(|&r| r).to_string(), "{col}: {row:?}");
        }
    }
    assert_eq!(
        column(&figs.join("fig_relaxation_time.csv"), "relaxation_time"),
        column(&out.join("sweep_by_n.csv"), "relaxation_time")
    );
    // Fig. 2b inset: k_max at Λ = 1e4 and 1e8 against the values in the README table
    // (granclust stability, 240-point scan): 0.019 and 0.775.
    let km = table(&figs.join("fig2b_kmax.csv"));
    assert_eq!(km.len(), 2);
    assert!(approx::abs_diff_eq!(f(&km[0], "k_max"), 0.019, epsilon = 2e-3), "{:?}", km[0]);
    assert!(approx::abs_diff_eq!(f(&km[1], "k_max"), 0.775, epsilon = 2e-3), "{:?}", km[1]);
    // No sweep, no figures.
    let o = bin().arg("figures").arg(&th).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not a granclust sweep plan"), "{}", stderr(&o));
}

/// A long small-N sweep and a short sweep of other N drawn as one set of figures: each N comes
/// from one sweep (at a shared N the longer production), its numbers are that sweep's, the
/// index names the sweep; sweeps of different systems are refused, naming the key.
#[test]
fn figures_draw_several_sweeps_together() {
    let root = tmp_dir("sweep-figures-several");
    let (long, short, other, figs) = (root.join("long"), root.join("short"), root.join("other"), root.join("figs"));
    let small = |out: &Path, n: &str, production: &str, extra: &[&str]| {
        let o = bin()
            .arg("sweep")
            .arg("--out")
            .arg(out)
            .args(["--n", n, "--set", "container.radius=10", "--set", "run.warmup=50"])
            .args(["--set", &format!("run.production={production}"), "--set", "run.snapshot_interval=5"])
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    };
    small(&long, "40", "400", &[]);
    small(&short, "40,60", "100", &[]);
    let o = bin().arg("figures").arg(&long).arg(&short).arg("--no-stability").output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--out is required with several sweep directories (2 given)"), "{}", stderr(&o));
    let o = bin().arg("figures").arg(&long).arg(&short).args(["--no-stability", "--out"]).arg(&figs).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let fig3 = table(&figs.join("fig3_nmax_sigma.csv"));
    let got: Vec<(&str, &str)> = fig3.iter().map(|r| (r["n"].as_str(), r["production_per_run"].as_str())).collect();
    assert_eq!(got, [("40", "400.0"), ("60", "100.0")]);
    for (r, from) in fig3.iter().zip([&long, &short]) {
        let agg = table(&from.join("sweep_by_n.csv"));
        let a = agg.iter().find(|a| a["n"] == r["n"]).unwrap();
        assert_eq!(f(r, "n_max_over_nc_com"), f(a, "n_max_over_nc_com"), "N = {}", r["n"]);
        assert_eq!(f(r, "sigma_over_R"), f(a, "sigma_over_R"), "N = {}", r["n"]);
    }
    let index = std::fs::read_to_string(figs.join("figures.md")).unwrap();
    assert!(index.contains(&format!("| 40 | {} | native | 1 | 400 | 1 other run |", long.display())), "{index}");
    assert!(index.contains(&format!("| 60 | {} | native | 1 | 100 | – |", short.display())), "{index}");
    // Another restitution is another system.
    small(&other, "80", "100", &["--set", "collisions.restitution=0.95"]);
    let o = bin().arg("figures").arg(&long).arg(&other).args(["--no-stability", "--out"]).arg(&figs).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("collisions.restitution = 0.95") && e.contains("has 0.888"), "{e}");
}

#[test]
fn sweep_runs_lammps_beside_the_engine() {
    if !crate::common::have_lammps() {
        return;
    }
    let out = tmp("sweep-both");
    let o = bin()
        .arg("sweep")
        .arg("--out")
        .arg(&out)
        .args(["--n", "40", "--engine", "both", "--jobs", "2"])
        .args(["--set", "container.radius=10", "--set", "run.warmup=50", "--set", "run.production=200"])
        .args(["--set", "run.snapshot_interval=5", "--set", "collisions.restitution=0.95"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = table(&out.join("sweep.csv"));
    let engines: Vec<&str> = rows.iter().map(|r| r["engine"].as_str()).collect();
    assert_eq!(engines, ["native", "lammps"]);
    for r in &rows {
        assert_eq!(r["status"], "completed", "{r:?}");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(&r["dir"]).join("summary.json")).unwrap()).unwrap();
        assert!(approx::abs_diff_eq!(f(r, "simulated_time"), 250.0, epsilon = 0.01), "{r:?}");
        assert!(f(r, "sigma_over_R") > 0.0 && f(r, "n_max_over_nc") > 0.0);
        if r["engine"] == "lammps" {
            assert_eq!(s["engine"], "lammps");
            assert!(out.join(&r["dir"]).join("in.granclust").exists());
            assert!(r["collisions"].is_empty(), "a soft-disk run counts no collisions");
        } else {
            assert!(f(r, "collisions") > 0.0);
        }
    }
    assert_eq!(table(&out.join("sweep_by_n.csv")).len(), 2);
    // A LAMMPS-only N added to the sweep: the figures draw each N from its engine (native
    // where it ran, LAMMPS elsewhere), say which, and how long each run sampled.
    let o = bin()
        .arg("sweep")
        .arg("--out")
        .arg(&out)
        .args(["--n", "60", "--engine", "lammps"])
        .args(["--set", "container.radius=10", "--set", "run.warmup=50", "--set", "run.production=200"])
        .args(["--set", "run.snapshot_interval=5", "--set", "collisions.restitution=0.95"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let o = bin().arg("figures").arg(&out).args(["--no-stability", "--profile-n", "40,60"]).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let figs = out.join("figures");
    let fig3 = table(&figs.join("fig3_nmax_sigma.csv"));
    let by_n = table(&out.join("sweep_by_n.csv"));
    let kinds: Vec<(&str, &str, &str, &str)> = fig3
        .iter()
        .map(|r| (r["n"].as_str(), r["engine"].as_str(), r["runs"].as_str(), r["production_per_run"].as_str()))
        .collect();
    assert_eq!(kinds, [("40", "native", "1", "200.0"), ("60", "lammps", "1", "200.0")]);
    for r in &fig3 {
        let agg = by_n.iter().find(|a| a["n"] == r["n"] && a["engine"] == r["engine"]).unwrap();
        assert_eq!(f(r, "n_max_over_nc_com"), f(agg, "n_max_over_nc_com"), "N = {}", r["n"]);
    }
    let fig2 = table(&figs.join("fig2_profiles.csv"));
    let mut drawn: Vec<(&str, &str)> = fig2.iter().map(|r| (r["n"].as_str(), r["engine"].as_str())).collect();
    drawn.dedup();
    assert_eq!(drawn, [("40", "native"), ("60", "lammps")]);
    let index = std::fs::read_to_string(figs.join("figures.md")).unwrap();
    assert!(index.contains("| 40 | native | 1 | 200 | 1 other run |"), "{index}");
    assert!(index.contains("| 60 | LAMMPS | 1 | 200 | – |"), "{index}");
    // One engine: its runs only; an N without them is refused for Fig. 2, naming what is allowed.
    let o = bin()
        .arg("figures")
        .arg(&out)
        .args(["--no-stability", "--engine", "native", "--profile-n", "60"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--profile-n = 60: allowed: the N with completed native runs, [40]"), "{}", stderr(&o));
}

/// `--engine both --lmp-np 2` on the single-node Slurm: the LAMMPS runs go in their own job
/// array whose tasks ask for two tasks (`#SBATCH --ntasks=2`) and run LAMMPS through
/// `mpirun -np 2` inside their allocation, the native runs in another asking for one; both
/// arrays are submitted and waited for, and every run completes (LAMMPS recording two ranks).
#[test]
fn slurm_sweep_runs_lammps_on_two_ranks() {
    if !slurm_up() || !crate::lammps_mpi::mpi_lammps() {
        return;
    }
    let _one_at_a_time = crate::lammps_mpi::ranks_lock();
    let out = tmp("sweep-slurm-mpi");
    let o = bin()
        .arg("sweep")
        .arg("--out")
        .arg(&out)
        .args(["--n", "40,60", "--engine", "both", "--lmp-np", "2", "--executor", "slurm", "--wait"])
        .args(["--slurm-time", "00:10:00"])
        .args(["--set", "container.radius=10", "--set", "run.warmup=20", "--set", "run.production=100"])
        .args(["--set", "run.snapshot_interval=5", "--set", "collisions.restitution=0.95"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("slurm/sweep.sbatch").exists(), "two arrays, not one");
    let native = std::fs::read_to_string(out.join("slurm/sweep-1-native.sbatch")).unwrap();
    assert!(native.contains("#SBATCH --ntasks=1\n") && native.contains("#SBATCH --time=00:10:00\n"), "{native}");
    let lammps = std::fs::read_to_string(out.join("slurm/sweep-2-lammps.sbatch")).unwrap();
    assert!(lammps.contains("#SBATCH --ntasks=2\n") && lammps.contains("#SBATCH --time=00:10:00\n"), "{lammps}");
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(plan["lmp_np"], 2);
    // Each array's task ids are the plan's indices of its engine's jobs.
    let index = |engine: &str| -> Vec<usize> {
        let jobs = plan["jobs"].as_array().unwrap();
        (0..jobs.len()).filter(|&i| jobs[i]["engine"] == engine).collect()
    };
    let array_line = |s: &str| s.lines().find_map(|l| l.strip_prefix("#SBATCH --array=")).unwrap().to_string();
    assert_eq!(array_line(&native), granclust::sweep::compress_indices(&index("native")));
    assert_eq!(array_line(&lammps), granclust::sweep::compress_indices(&index("lammps")));
    let jobs_log = std::fs::read_to_string(out.join("slurm/jobs.txt")).unwrap();
    assert_eq!(jobs_log.lines().count(), 2, "{jobs_log}");
    assert!(stderr(&o).contains("submitted Slurm job arrays"), "{}", stderr(&o));
    let rows = table(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 4);
    for r in &rows {
        assert_eq!(r["status"], "completed", "{r:?}");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(&r["dir"]).join("summary.json")).unwrap()).unwrap();
        if r["engine"] == "lammps" {
            assert_eq!(s["lammps"]["ranks"], 2, "{s}");
        }
        assert!(f(r, "n_max_over_nc") > 0.0);
    }
}

/// A LAMMPS run of a sweep stopped by SIGTERM (the sweep exits 130) continues from its restart
/// file when the same sweep command runs again: two segments, every row once.
#[test]
fn an_interrupted_lammps_run_of_a_sweep_continues_from_its_restart() {
    if !crate::common::have_lammps() {
        return;
    }
    let out = tmp("sweep-lammps-resume");
    let cmd = || {
        let mut c = bin();
        c.arg("sweep").arg("--out").arg(&out).args(["--n", "40", "--engine", "lammps", "--jobs", "1"]);
        c.args(["--set", "container.radius=10", "--set", "run.warmup=50", "--set", "run.production=400"])
            .args(["--set", "run.snapshot_interval=10"]);
        c.args(["--set", "run.snapshot_interval=5", "--set", "collisions.restitution=0.95"]);
        c
    };
    let mut child = cmd().stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped()).spawn().unwrap();
    let series = out.join("runs/lammps-n40-s1/series.granclust.txt");
    crate::common::wait_for_rows(&mut child, &series, 150);
    // SAFETY: kill(2) on the pid of a child this test owns and has not yet reaped.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGTERM) }, 0);
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(!series.with_file_name("summary.json").exists());
    let o = cmd().output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(series.with_file_name("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "completed");
    assert_eq!(s["lammps"]["segments"], 2, "continued, not restarted");
    let times = column(&series.with_file_name("timeseries.csv"), "time");
    assert_eq!(times, (0..=450).map(f64::from).collect::<Vec<_>>(), "every row once");
}
