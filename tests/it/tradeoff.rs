//! The trade-off study (`--quick`) through the library: the native studies always, the LAMMPS
//! ones against real `lmp` (required under scripts/test.sh); the binary's refusals at the end.

use crate::common::{bin, tmp};
use approx::assert_relative_eq;
use granclust::study::tradeoff::{Study, TradeoffOptions, tradeoff};
use std::collections::HashMap;
use std::path::Path;

fn table(path: &Path) -> Vec<HashMap<String, String>> {
    crate::common::csv_table(path)
}

fn f(r: &HashMap<String, String>, k: &str) -> f64 {
    r[k].parse().unwrap_or_else(|_| panic!("{k} = {:?} in {r:?}", r[k]))
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// The quick study of `only` into `out`.
fn quick(out: &Path, only: &[Study], lmp: Option<std::path::PathBuf>) -> Vec<granclust::study::tradeoff::Entry> {
    quick_from(out, only, lmp, vec![])
}

/// The same, with `dem_states` for the dem-cost study.
fn quick_from(
    out: &Path,
    only: &[Study],
    lmp: Option<std::path::PathBuf>,
    dem_states: Vec<std::path::PathBuf>,
) -> Vec<granclust::study::tradeoff::Entry> {
    let opts = TradeoffOptions {
        scene: granclust::scene::Scene::tradeoff_scene(),
        out: out.to_path_buf(),
        quick: true,
        only: only.to_vec(),
        methods_n: None,
        dem_n: None,
        dem_states,
        lmp,
        jobs: 2,
        force: false,
        progress: false,
    };
    tradeoff(&opts).unwrap_or_else(|e| panic!("tradeoff: {e}"))
}

#[test]
fn native_studies_tc_and_production() {
    let out = tmp("tradeoff-native");
    let entries = quick(&out, &[Study::Tc, Study::Production], None);
    let rows = table(&out.join("tradeoff.csv"));
    assert_eq!(rows.len(), entries.len(), "one CSV row per measured configuration");
    let md = std::fs::read_to_string(out.join("tradeoff.md")).unwrap();
    assert!(md.contains("## Native engine: the TC threshold") && md.contains("## Native engine: production time"));
    // TC: the elastic fraction is the runs' own count over their collisions; zero without TC.
    let tc: Vec<_> = rows.iter().filter(|r| r["study"] == "tc").collect();
    assert_eq!(tc.len(), 2);
    for r in &tc {
        let dir = out.join("runs").join(if r["label"] == "off" {
            "tc-off".to_string()
        } else {
            format!("tc-{:e}", f(r, "tc"))
        });
        let s = summary(&dir);
        let coll = s["collisions"].as_f64().unwrap();
        assert_eq!(f(r, "elastic_fraction"), s["tc_elastic_collisions"].as_f64().unwrap() / coll);
        assert_eq!(f(r, "collisions_per_time_unit"), coll / s["simulated_time"].as_f64().unwrap());
    }
    assert_eq!(f(tc[0], "elastic_fraction"), 0.0);
    assert!(f(tc[1], "elastic_fraction") > 0.0, "t_c = 1e-2 must make some collisions elastic");
    // Production: the full-length prefix is the run's own analysis (an independent path:
    // analyze on the directory), and the errors shrink from the shortest prefix to the longest.
    let pr: Vec<_> = rows.iter().filter(|r| r["study"] == "production").collect();
    assert!(pr.len() >= 3);
    let last = pr.last().unwrap();
    let s = summary(&out.join("runs/production"));
    assert_eq!(f(last, "production"), s["production_time"].as_f64().unwrap());
    assert_eq!(f(last, "n_max_over_nc"), s["analysis"]["n_max_over_nc_com_frame"].as_f64().unwrap());
    assert_eq!(f(last, "sigma_over_R_error"), s["sigma_over_R_error"].as_f64().unwrap());
    let rel = |r: &HashMap<String, String>| f(r, "n_max_over_nc_error") / f(r, "n_max_over_nc");
    assert!(rel(pr[0]) > rel(last), "16 times the data must give a smaller error: {} vs {}", rel(pr[0]), rel(last));
    assert!(md.contains("1 % relative error on n_max/n_c needs about"));
    assert!(out.join("tradeoff_production.png").exists() && out.join("tradeoff_production.svg").exists());
    // A finished study is not overwritten.
    let o = bin().args(["tradeoff", "--quick", "--only", "tc", "--out"]).arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("already holds a trade-off study"));
    // --dem-states must name finished runs, before any work: one line, exit 2, no directory.
    let refused = |states: &Path| {
        let o = bin()
            .args(["tradeoff", "--quick", "--only", "tc", "--dem-states"])
            .arg(states)
            .arg("--out")
            .arg(out.join("x"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert_eq!(err.lines().count(), 1, "{err}");
        err
    };
    let nowhere = out.join("no-such-dir");
    let err = refused(&nowhere);
    assert!(err.contains(&format!("--dem-states {}: no such directory", nowhere.display())), "{err}");
    let empty = crate::common::tmp_dir("tradeoff-empty");
    let err = refused(&empty);
    assert!(err.contains("holds no finished run with a final_state.bin"), "{err}");
    // A finished run in another box is not a start for this one (quick: R = 20).
    let other = crate::common::tmp("tradeoff-other");
    let o = bin()
        .args(["run", "--out"])
        .arg(other.join("r100"))
        .args(["--set", "particles.n=50", "--set", "run.warmup=1", "--set", "run.production=5"])
        .args(["--set", "run.snapshots=false"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = refused(&other);
    assert!(err.contains("in the study's circle of radius 20"), "{err}");
    assert!(!out.join("x").exists(), "a refused study leaves no directory");
    let o = bin().args(["tradeoff", "--only", "speed"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("`speed` is not a study; allowed: lammps, wall, tc, production, methods, dem-cost")
    );
}

#[test]
fn lammps_studies_quick() {
    if !crate::common::have_lammps() {
        return;
    }
    let out = tmp("tradeoff-lammps");
    let lmp = granclust::lammps::runner::find(None).unwrap();
    // A formed cluster for the dem-cost study: a native run of its quick stand-in (N = 300,
    // R = 20), found one level down.
    let formed = tmp("tradeoff-formed");
    let o = bin()
        .args(["run", "--out"])
        .arg(formed.join("n300"))
        .args(["--set", "container.radius=20", "--set", "particles.n=300", "--set", "run.warmup=20"])
        .args(["--set", "run.production=30", "--set", "run.snapshots=false"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    quick_from(&out, &[Study::Lammps, Study::Methods, Study::DemCost], Some(lmp), vec![formed.to_path_buf()]);
    let rows = table(&out.join("tradeoff.csv"));
    let grid: Vec<_> = rows.iter().filter(|r| r["study"] == "lammps").collect();
    assert_eq!(grid.len(), 4);
    for r in &grid {
        let (kn, nc) = (f(r, "kn"), f(r, "steps_per_contact"));
        // The γ_n mapping gives the target ε within 0.5 % at n_c ≥ 25 (docs/physics.md §5).
        assert!(
            approx::relative_eq!(f(r, "restitution_achieved"), f(r, "restitution_target"), max_relative = 5e-3),
            "{r:?}"
        );
        // The largest overlap LAMMPS saw exceeds the rms estimate for a thermal head-on pair.
        assert!(f(r, "max_overlap_over_d") > f(r, "typical_overlap_over_d"), "{r:?}");
        // Stiff disks at the default mapping agree with the engine's profile.
        if kn == 1e5 && nc == 50.0 {
            assert!(f(r, "profile_chi2_per_bin") < 2.0, "{r:?}");
        }
    }
    // Steps per time unit ∝ √kn · n_c (dt = t_c/n_c, t_c = sqrt(m_eff/kn)·sqrt(π² + ln² ε)):
    // the deterministic work behind the cost. The measured seconds are reported in
    // tradeoff.md, never asserted (a shared machine makes any timing ratio noisy).
    let steps = |kn: f64, nc: f64| {
        grid.iter()
            .find(|r| f(r, "kn") == kn && f(r, "steps_per_contact") == nc)
            .map(|r| f(r, "steps_per_time_unit"))
            .unwrap()
    };
    assert_relative_eq!(steps(1e5, 50.0) / steps(1e3, 50.0), 10.0, max_relative = 1e-12);
    assert_relative_eq!(steps(1e5, 50.0) / steps(1e5, 25.0), 2.0, max_relative = 1e-12);
    // Every row of the grid, not only those two ratios: steps/(√kn · n_c) is one constant.
    let unit = steps(1e5, 50.0) / (1e5f64.sqrt() * 50.0);
    for r in &grid {
        let per = f(r, "steps_per_time_unit") / (f(r, "kn").sqrt() * f(r, "steps_per_contact"));
        assert_relative_eq!(per, unit, max_relative = 1e-12);
    }
    // Peak overlap ∝ g √(m_eff/kn): 100x kn, a tenth of the overlap (measured in LAMMPS's series).
    let overlap = |kn: f64| {
        grid.iter()
            .find(|r| f(r, "kn") == kn && f(r, "steps_per_contact") == 50.0)
            .map(|r| f(r, "max_overlap_over_d"))
            .unwrap()
    };
    let ov_ratio = overlap(1e3) / overlap(1e5);
    assert!((4.0..25.0).contains(&ov_ratio), "overlap ratio {ov_ratio}, expected about 10");
    // EDMD against DEM: the soft-disk code pays per time step, the event-driven one per event.
    let methods: Vec<_> = rows.iter().filter(|r| r["study"] == "methods").collect();
    assert_eq!(methods.len(), 4);
    for n in ["100", "300"] {
        let nat = methods.iter().find(|r| r["n"] == n && r["label"] == "native").unwrap();
        let lam = methods.iter().find(|r| r["n"] == n && r["label"] == "lammps").unwrap();
        // Elementary updates per time unit: N disk-steps for the DEM against the engine's
        // collisions (each costs a few neighbour predictions): far more for the soft disks.
        let dem_work = f(lam, "steps_per_time_unit") * f(lam, "n");
        assert!(dem_work > 10.0 * f(nat, "collisions_per_time_unit"), "{nat:?} {lam:?}");
    }
    // LAMMPS's cost per atom-step (quick: N = 300 at kn = 1e5, n_c = 25 and 50, one rank):
    // measured and reported (never compared: timings are noisy), over runs of a whole number
    // of steps filling the third of a time unit asked for (dt shrinks slightly to fit whole
    // series rows), from the formed cluster given.
    let dem: Vec<_> = rows.iter().filter(|r| r["study"] == "dem-cost").collect();
    assert_eq!(dem.len(), 2);
    let state = formed.join("n300/final_state.bin");
    for r in &dem {
        assert!(f(r, "ns_per_atom_step") > 0.0 && f(r, "ranks") == 1.0, "{r:?}");
        let steps = f(r, "production") * f(r, "steps_per_time_unit");
        assert!((steps - steps.round()).abs() < 1e-6, "{steps} steps");
        assert_relative_eq!(f(r, "production"), 10.0 / 30.0, max_relative = 1e-3);
        assert_eq!(Path::new(&r["lammps_start"]), state, "{r:?}");
        let dir = out.join("runs").join(format!("dem-cost-n300-kn1e5-nc{}-np1", f(r, "steps_per_contact")));
        let placed = summary(&dir)["scene"]["particles"]["placement"]["file"].as_str().unwrap().to_string();
        assert_eq!(Path::new(&placed), state);
    }
    assert_relative_eq!(f(dem[1], "steps_per_time_unit") / f(dem[0], "steps_per_time_unit"), 2.0, max_relative = 1e-12);
    let md = std::fs::read_to_string(out.join("tradeoff.md")).unwrap();
    assert!(md.contains("## Soft-disk DEM at large N"), "{md}");
    for fig in ["tradeoff_lammps", "tradeoff_methods"] {
        assert!(out.join(format!("{fig}.png")).exists() && out.join(format!("{fig}.svg")).exists(), "{fig}");
    }
    // The native reference the LAMMPS rows are judged against is a row of its own, run
    // REFERENCE_LENGTH times longer; the grid rows name their wall.
    let reference: Vec<_> = rows.iter().filter(|r| r["study"] == "reference").collect();
    assert_eq!(reference.len(), 1);
    assert_eq!(f(reference[0], "production"), 20.0 * f(grid[0], "production"));
    for r in &grid {
        assert_eq!(r["lammps_wall"], "layer w=2 damping=1", "{r:?}");
        assert!(f(r, "profile_mean_relative_shift_error") > 0.0 && f(r, "mean_temperature_over_T0_error") > 0.0);
    }
    // The cross-check's model errors derive from a table like this one: `model-errors --table`
    // reads it and bounds every quantity at the grid's wall from the line's intercept, with
    // a stiffness term that is the fitted slope's 2σ bound at the scene's overlap.
    let o = bin().args(["model-errors", "--json", "--table"]).arg(out.join("tradeoff.csv")).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // Both stored sources are named: the table given and the shipped long wall cross-checks.
    assert_eq!(m["table"], format!("{} and data/wall_runs.csv", out.join("tradeoff.csv").display()));
    let qs = m["quantities"].as_array().unwrap();
    assert_eq!(qs.len(), 6, "{m}");
    for q in qs {
        let g = |k: &str| q[k].as_f64().unwrap_or_else(|| panic!("{k} in {q}"));
        assert_eq!(q["stiffness_runs"], 4, "{q}");
        assert!(q["wall_row"].as_str().unwrap().contains("intercept of the 4 grid runs"), "{q}");
        assert_relative_eq!(
            g("stiffness_term"),
            (g("stiffness_slope_per_overlap").abs() + 2.0 * g("stiffness_slope_error")) * g("typical_overlap_over_d"),
            max_relative = 1e-12
        );
        assert_relative_eq!(g("model_error_relative"), g("stiffness_term") + g("wall_term"), max_relative = 1e-12);
    }
    // A table without the reference row is refused in one line naming the file.
    let bad = out.join("no-reference.csv");
    let text = std::fs::read_to_string(out.join("tradeoff.csv")).unwrap();
    std::fs::write(&bad, text.lines().filter(|l| !l.starts_with("reference,")).collect::<Vec<_>>().join("\n")).unwrap();
    let o = bin().args(["model-errors", "--table"]).arg(&bad).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("no-reference.csv: no `reference` row") && e.trim().lines().count() == 1, "{e}");
}
