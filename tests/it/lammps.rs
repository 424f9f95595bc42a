//! The LAMMPS harness against real LAMMPS (Debian's `lmp`; scripts/test.sh installs it and sets
//! GRANCLUST_REQUIRE_LAMMPS=1, so that a missing binary fails rather than skips there).

use crate::common::{bin, tmp};
use granclust::lammps::{checks, deck, runner};
use std::path::PathBuf;

fn golden(name: &str) -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(name)
}

/// A ready scene of `scenes/` (the small cross-check scene the README runs).
fn ready_scene(name: &str) -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

fn lmp() -> Option<PathBuf> {
    match runner::find(None) {
        Ok(p) => Some(p),
        Err(e) => {
            assert!(std::env::var_os("GRANCLUST_REQUIRE_LAMMPS").is_none(), "{e}");
            eprintln!("skipped: {e}");
            None
        }
    }
}

/// Cross-check options for one seed at z = 3 into `out`, with LAMMPS at `lmp`.
fn one_seed_options(out: &std::path::Path, lmp: PathBuf) -> granclust::crosscheck::CrossCheckOptions {
    granclust::crosscheck::CrossCheckOptions {
        out: out.to_path_buf(),
        lmp: Some(lmp),
        time_limit: None,
        z: 3.0,
        force: false,
        progress: false,
        seeds: 1,
        jobs: 1,
        model_errors: None,
        wall_runs: None,
        native_dirs: vec![],
        lammps_dirs: vec![],
        native_engine: granclust::crosscheck::NativeEngine::AsGiven,
        scene_given: false,
        pricing: granclust::cost::Pricing::Inside,
    }
}

/// The deck for a fixed scene is stable: any change to the generated text must be deliberate.
#[test]
fn deck_matches_the_golden_file() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let scene =
        granclust::scene::Scene::parse(&std::fs::read_to_string(root.join("scene.toml")).unwrap(), &[]).unwrap();
    let d = deck::build(&scene).unwrap();
    let golden = std::fs::read_to_string(root.join("in.granclust")).unwrap();
    assert_eq!(d.input, golden, "deck text changed; regenerate tests/golden/in.granclust if intended");
    // Only what the scene requires: a periodic elastic scene has neither wall nor thermostat.
    let periodic = granclust::scene::Scene::parse(
        "[container]\nkind = \"periodic\"\nside = 30.0\n[particles]\nn = 100\n[collisions]\nrestitution = 1.0\n[run]\nproduction = 10.0\n",
        &[],
    )
    .unwrap();
    let p = deck::build(&periodic).unwrap();
    assert!(
        !p.input.contains("wall/gran") && !p.input.contains("langevin") && p.input.contains("boundary        p p p")
    );
    assert!(d.input.contains("langevin") && d.input.contains("zcylinder 25"));
    // Progress: a thermo line every 100 series rows, and at least ~100 per run, in whole rows.
    let thermo = |d: &deck::Deck| {
        d.input.lines().find_map(|l| l.strip_prefix("thermo ")).unwrap().trim().parse::<u64>().unwrap()
    };
    for (production, rows_per_line) in [(100.0, 1), (1000.0, 10), (1.0e5, 100)] {
        let mut s = scene.clone();
        (s.run.warmup, s.run.production, s.run.series_interval) = (0.0, production, 1.0);
        let d = deck::build(&s).unwrap();
        assert_eq!(thermo(&d), rows_per_line * d.series_every, "production {production}");
        assert_eq!(deck::thermo_every(d.series_every, d.production_steps), thermo(&d));
    }
}

/// A head-on pair in LAMMPS reproduces the target restitution within 0.5 % at dt = t_c/50 for
/// the seed's ε = 0.888 and near-elastic disks. Strong damping needs finer steps: ε = 0.5 is
/// 1.3 % high at t_c/50 (first seen here) and within 0.5 % at t_c/200.
#[test]
fn two_disk_collision_gives_the_target_restitution() {
    let Some(lmp) = lmp() else { return };
    for &(eps, nc) in &[(0.888, 50.0), (0.99, 50.0), (0.5, 200.0)] {
        let dir = tmp(&format!("two-disk-{eps}"));
        let got = checks::two_disk_restitution(&lmp, &dir, 1e5, eps, nc).unwrap();
        eprintln!("eps {eps}, t_c/{nc}: LAMMPS gives {got}");
        assert!(approx::relative_eq!(got, eps, max_relative = 0.005), "eps {eps}: LAMMPS gives {got}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// One disk off the elastic zcylinder wall: speed kept to 1e-3, centre past R − d/2 by no
/// more than the Hookean overlap v √(m/kn) ≈ 0.003 d.
#[test]
fn one_disk_bounces_off_the_wall() {
    let Some(lmp) = lmp() else { return };
    let dir = tmp("wall");
    let (speed, excess) = checks::wall_bounce(&lmp, &dir, 1e5, 5.0).unwrap();
    assert!(approx::abs_diff_eq!(speed, 1.0, epsilon = 1e-3), "speed after the bounce {speed}");
    assert!(excess > 0.0 && excess < 0.005, "centre beyond R - d/2 by {excess}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Elastic disks with the thermostatted layer, and with the exact hard thermal wall
/// (fix python/invoke): equilibrium systems, so either must hold the whole gas at T0 (mean
/// kinetic energy per disk = T0 in 2D) within 3 %.
#[test]
fn thermostat_layer_holds_an_ideal_gas_at_t0() {
    thermal_wall_holds_t0("layer");
}

#[test]
fn exact_thermal_wall_holds_an_ideal_gas_at_t0() {
    thermal_wall_holds_t0("exact");
}

fn thermal_wall_holds_t0(mode: &str) {
    let Some(_) = lmp() else { return };
    let dir = tmp(&format!("thermostat-{mode}"));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_granclust"))
        .arg("lammps-run")
        .arg("--out")
        .arg(&dir)
        .args(["--set", &format!("lammps.wall={mode}")])
        .args([
            "--set",
            "particles.n=60",
            "--set",
            "container.radius=12",
            "--set",
            "collisions.restitution=1.0",
            "--set",
            "particles.temperature=0.5",
            "--set",
            "run.warmup=50",
            "--set",
            "run.production=250",
            "--set",
            "run.snapshot_interval=10",
            "--set",
            "lammps.kn=1e4",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ts = std::fs::read_to_string(dir.join("timeseries.csv")).unwrap();
    let ke: Vec<f64> = ts
        .lines()
        .skip(1)
        .filter_map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (f[0] >= 50.0).then_some(f[3])
        })
        .collect();
    let t = ke.iter().sum::<f64>() / ke.len() as f64 / 60.0;
    assert!(approx::abs_diff_eq!(t, 1.0, epsilon = 0.03), "{mode} wall holds T = {t}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["engine"], "lammps");
    assert!(s["snapshots_written"].as_u64().unwrap() == 26);
    let w = &s["lammps"]["exact_wall"];
    if mode == "exact" {
        exact_wall_statistics(w, t);
        // The Python wall times itself: a positive part of the one segment's loop time.
        let python = w["python_seconds"].as_f64().unwrap();
        let share = w["python_share_of_loop"].as_f64().unwrap();
        let loop_seconds = s["lammps"]["loop_seconds"].as_f64().unwrap();
        assert!(python > 0.0 && share > 0.0 && share < 1.0, "{w}");
        approx::assert_relative_eq!(share * loop_seconds, python, max_relative = 1e-9);
    } else {
        assert!(w.is_null(), "only the exact wall reports wall statistics: {w}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The exact wall's own statistics in the elastic gas (N = 60, R = 12, T0 = 1, gas at `t`):
/// - disks leave with the flux-weighted 2D Maxwellian's mean kinetic energy (3/2) T0, and
///   arrive, in equilibrium, with (3/2) T (its variance is (3/2) T², so 3σ is
///   3·1.2247·T/√hits);
/// - the stream's realised temperature (summary key) is that mean energy over (3/2) T0;
/// - they hit the wall at the effusion rate n_w √(T/(2π m)) · 2π(R − d/2), where n_w = Z n
///   is the contact density of a hard-disk fluid at a hard wall (contact theorem: p = n_w T)
///   and Z = (1 + φ²/8)/(1 − φ)² is Henderson's equation of state (Mol. Phys. 30, 971, 1975)
///   at the centres' mean density n = N/(π(R − d/2)²). Tolerance: 3 Poisson σ plus 5 % for
///   the finite circle, whose bulk density differs from the mean by its wall layer;
/// - the Python fix, called every few steps, sees a disk at most ~0.01 d beyond R − d/2 at
///   three thermal speeds (the deck's choice); 0.02 d bounds six;
/// - what the gas really receives, each re-drawn disk's velocity once it is back inside
///   R − d/2: inward normal speed Rayleigh, F(v) = 1 − exp(−v²/2) at T0/m = 1, tangential
///   Normal(0, 1) (the flux-weighted Maxwellian, KS p > 0.001 each), mean kinetic energy
///   (3/2) T0 within 3σ (variance (3/2) T0²: ½v_n² is Exp(1), ½v_t² is ½χ²₁).
fn exact_wall_statistics(w: &serde_json::Value, t: f64) {
    let g = |k: &str| w[k].as_f64().unwrap_or_else(|| panic!("exact_wall.{k} in {w}"));
    let hits = g("hits");
    assert!(hits > 500.0, "{w}");
    let sd = 3.0 * 1.5f64.sqrt() / hits.sqrt();
    assert!((g("mean_kinetic_energy_out") - 1.5).abs() < sd, "out: {w}");
    assert!((g("mean_kinetic_energy_in") - 1.5 * t).abs() < sd * t, "in at T = {t}: {w}");
    // The stream's realised temperature: the mean energy out over (3/2) T0, its error
    // √(1/(1.5 hits)) (a re-draw's energy has variance (3/2) T0²).
    approx::assert_relative_eq!(
        g("realized_wall_temperature_over_T0"),
        g("mean_kinetic_energy_out") / 1.5,
        max_relative = 1e-12
    );
    approx::assert_relative_eq!(
        g("realized_wall_temperature_over_T0_error"),
        (1.0 / (1.5 * hits)).sqrt(),
        max_relative = 1e-9
    );
    let (n, r_c) = (60.0, 12.0 - 0.5);
    let dens = n / (std::f64::consts::PI * r_c * r_c);
    let phi = dens * std::f64::consts::PI / 4.0;
    let z = (1.0 + phi * phi / 8.0) / (1.0 - phi).powi(2);
    let rate = z * dens * (t / (2.0 * std::f64::consts::PI)).sqrt() * 2.0 * std::f64::consts::PI * r_c;
    let tol = 3.0 / hits.sqrt() + 0.05;
    eprintln!(
        "exact wall: {} hits per time unit, effusion predicts {rate:.3} (±{:.1} %)",
        g("hits_per_time_unit"),
        100.0 * tol
    );
    assert!((g("hits_per_time_unit") / rate - 1.0).abs() < tol, "rate {rate}: {w}");
    assert!(g("mean_overshoot_over_d") < 0.01 && g("max_overshoot_over_d") < 0.02, "{w}");
    let deps = g("departures");
    eprintln!(
        "exact wall: {deps} departures, mean kinetic energy {:.4} T0, KS p normal {:.3}, tangential {:.3}",
        g("mean_kinetic_energy_departing"),
        g("departing_normal_ks_p_value"),
        g("departing_tangential_ks_p_value")
    );
    // Every re-drawn disk is followed on one rank; a few may still be in flight at the end.
    assert!(deps > 0.95 * hits && deps <= hits, "{w}");
    assert!((g("mean_kinetic_energy_departing") - 1.5).abs() < 3.0 * 1.5f64.sqrt() / deps.sqrt(), "departing: {w}");
    assert!(g("departing_normal_ks_p_value") > 1e-3 && g("departing_tangential_ks_p_value") > 1e-3, "{w}");
}

/// A missing binary and a failing LAMMPS give clear errors, and the partial output is kept.
#[test]
fn missing_or_failing_lammps_is_reported() {
    let dir = tmp("missing");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_granclust"))
        .arg("lammps-run")
        .arg("--out")
        .arg(&dir)
        .args(["--lmp", "/nonexistent/lmp", "--set", "particles.n=10"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("LAMMPS not found"));
    let Some(lmp) = lmp() else { return };
    // A deck LAMMPS refuses: the error names LAMMPS's own ERROR line.
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("in.granclust"), "units lj\nbogus_command 1 2 3\n").unwrap();
    let err = runner::run(&lmp, &dir, None, Some(60.0), |_| {}).unwrap_err().to_string();
    assert!(err.contains("ERROR"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// CI regression: the small-N cross-check with real LAMMPS agrees on every quantity and bin
/// (through the library; the binary's part, arguments and exit codes, is tested below).
#[test]
fn small_cross_check_agrees() {
    use granclust::crosscheck::cross_check;
    let Some(lmp) = lmp() else { return };
    let dir = tmp("crosscheck");
    let text = std::fs::read_to_string(ready_scene("crosscheck-small.toml")).unwrap();
    let scene = granclust::scene::Scene::parse(&text, &[]).unwrap();
    let opts = one_seed_options(&dir, lmp);
    let r = cross_check(&scene, &opts).unwrap();
    assert!(r.agree, "{r:?}");
    // The small scene runs long against its relaxation time: every bar is trusted, so the
    // engines agree outright rather than inconclusively.
    assert_eq!(r.outcome, granclust::record::verdict::Outcome::Agree, "{r:?}");
    assert_eq!(r.verdicts.len(), 5);
    assert_eq!(r.profile_bins, 50);
    // What the files say is what the report says.
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("crosscheck.json")).unwrap()).unwrap();
    assert_eq!(j["agree"], true);
    assert_eq!(j["verdicts"].as_array().unwrap().len(), 5);
    for f in ["crosscheck.md", "crosscheck.csv", "crosscheck_profile.png"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // The layer wall has no random stream of its own to realise a temperature: nothing is
    // recorded or divided out (the exact wall's case is tested below).
    assert!(j["compared"].get("lammps_realized_wall_temperature_over_T0").is_none(), "{}", j["compared"]);
    let md = std::fs::read_to_string(dir.join("crosscheck.md")).unwrap();
    assert!(!md.contains("realised T_w"), "{md}");
}

/// Without LAMMPS on PATH (and no --lmp) the cross-check says so and compares engine and
/// theory only (exit 0); an explicit --lmp that does not exist fails before any work (exit 2).
#[test]
fn cross_check_without_lammps_skips_it() {
    let dir = tmp("crosscheck-nolmp");
    let small = [
        "--set",
        "particles.n=100",
        "--set",
        "container.radius=20",
        "--set",
        "run.warmup=50",
        "--set",
        "run.production=300",
        "--set",
        "run.snapshot_interval=5",
    ];
    let o = bin()
        .arg("cross-check")
        .args(["--lmp", "/nonexistent/lmp"])
        .args(small)
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.contains("LAMMPS not found: --lmp /nonexistent/lmp: no such file"), "{e}");
    assert!(!dir.exists(), "nothing is written before the inputs are valid");
    // `--lmp` naming something that is not LAMMPS: it does not run `-h` successfully.
    let o = bin().arg("cross-check").args(["--lmp", "/bin/false"]).args(small).arg("--out").arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is it LAMMPS?"), "{}", String::from_utf8_lossy(&o.stderr));
    let o = bin().arg("cross-check").env("PATH", "/nonexistent").args(small).arg("--out").arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("LAMMPS not found: skipped"));
    assert!(std::fs::read_to_string(dir.join("crosscheck.md")).unwrap().contains("LAMMPS not found: skipped"));
}

/// Stored reference values of the native engine at small N: any change in the physics that
/// moves n_max or σ by more than 4 of their error bars fails here.
#[test]
fn native_engine_matches_stored_reference_values() {
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(golden("native_reference.json")).unwrap()).unwrap();
    let dir = tmp("reference");
    let text = std::fs::read_to_string(ready_scene("crosscheck-small.toml")).unwrap();
    let scene = granclust::scene::Scene::parse(&text, &[]).unwrap();
    let s = granclust::run::run_scene(&scene, &granclust::run::RunOptions::new(&*dir)).unwrap().summary;
    let k = r["tolerance_in_errors"].as_f64().unwrap();
    for (q, got) in [("n_max_over_nc", s.n_max_over_nc.unwrap()), ("sigma_over_R", s.sigma_over_r.unwrap())] {
        let (want, err) = (r[q].as_f64().unwrap(), r[&format!("{q}_error")].as_f64().unwrap());
        assert!((got - want).abs() <= k * err, "{q}: {got} vs reference {want} ± {err}");
    }
}

/// A LAMMPS that writes more to stderr than a pipe holds (1 MB) is drained while it runs: it
/// ends and its error line is reported, instead of blocking on a full pipe until the time limit.
#[test]
fn a_chatty_lammps_does_not_block_on_its_stderr() {
    use std::os::unix::fs::PermissionsExt;
    let dir = crate::common::tmp_dir("chatty-lmp");
    let fake = dir.join("lmp");
    std::fs::write(
        &fake,
        "#!/bin/sh\nhead -c 1048576 /dev/zero | tr '\\0' 'x' >&2\necho >&2\necho 'ERROR: fake lammps ran out of luck' >&2\nexit 1\n",
    )
    .unwrap();
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    std::fs::write(dir.join("in.granclust"), "units lj\n").unwrap();
    let err = runner::run(&fake, &dir, None, Some(60.0), |_| {}).unwrap_err();
    match err {
        granclust::error::LammpsError::Failed { last_error, .. } => {
            assert_eq!(last_error, "ERROR: fake lammps ran out of luck")
        }
        other => panic!("expected the fake's failure, got {other}"),
    }
}

/// A cross-check too short for the relaxation time's error bar is inconclusive on it, not a
/// false disagreement: it exits 0 and says how long to run.
#[test]
fn a_short_cross_check_is_inconclusive_not_a_false_disagreement() {
    use granclust::crosscheck::cross_check;
    use granclust::record::verdict::Outcome;
    let Some(lmp) = lmp() else { return };
    let dir = tmp("crosscheck-short");
    let text = std::fs::read_to_string(ready_scene("crosscheck-small.toml")).unwrap();
    let mut scene = granclust::scene::Scene::parse(&text, &[]).unwrap();
    scene.run.warmup = 100.0;
    scene.run.production = 150.0;
    scene.lammps.wall = granclust::scene::LammpsWall::Exact;
    let scene = scene.validated().unwrap();
    let opts = one_seed_options(&dir, lmp);
    let r = cross_check(&scene, &opts).unwrap();
    // The LAMMPS run made here had the exact wall: the temperature its stream realised is
    // recorded beside the comparison as the run's own summary has it, and divided out.
    let own: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("lammps/summary.json")).unwrap()).unwrap();
    let c = &r.compared.as_ref().expect("LAMMPS ran");
    let w = &own["lammps"]["exact_wall"];
    approx::assert_relative_eq!(
        c.lammps_realized_wall_temperature_over_t0.expect("recorded"),
        w["realized_wall_temperature_over_T0"].as_f64().unwrap(),
        max_relative = 1e-12
    );
    approx::assert_relative_eq!(
        c.lammps_realized_wall_temperature_over_t0_error.expect("recorded"),
        w["realized_wall_temperature_over_T0_error"].as_f64().unwrap(),
        max_relative = 1e-12
    );
    let h = r.verdicts.iter().find(|v| v.quantity == "relaxation_time").unwrap();
    assert_eq!(h.outcome, Outcome::Inconclusive, "{h:?}");
    assert!(!h.a.reliable || !h.b.reliable);
    assert_ne!(r.outcome, Outcome::Agree);
    let need = r.production_needed.expect("it says how long to run");
    assert!(need > scene.run.production, "{need}");
    let md = std::fs::read_to_string(dir.join("crosscheck.md")).unwrap();
    assert!(md.contains("inconclusive") && md.contains("run at least"), "{md}");
    assert!(md.contains("its random stream realised T_w = "), "{md}");
    // The same LAMMPS run against six native runs of its own scene: each native number is
    // their mean with the spread of one run, sd·√(1 + 1/K); the LAMMPS value stands alone.
    let same = tmp("crosscheck-same-start");
    let mut o = one_seed_options(&same, PathBuf::from("/nonexistent/lmp"));
    o.lmp = None;
    o.seeds = 6;
    o.jobs = 2;
    o.lammps_dirs = vec![dir.join("lammps")];
    let other = granclust::scene::Scene::default_scene();
    let r = cross_check(&other, &o).unwrap();
    assert!(r.same_start && r.lammps && r.seeds == 6);
    let t = r.verdicts.iter().find(|v| v.quantity == "mean_temperature_over_T0").unwrap();
    let runs: Vec<serde_json::Value> = (3..9)
        .map(|seed| {
            let p = same.join(format!("native/seed-{seed}/summary.json"));
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
                .unwrap()
        })
        .collect();
    // The native runs took the LAMMPS run's scene (N = 150, 150 time units), not `other`.
    assert!(runs.iter().all(|s| s["n"] == 150 && s["production_time"].as_f64() == Some(150.0)));
    let v: Vec<f64> = runs.iter().map(|s| s["analysis"]["mean_temperature_over_T0"].as_f64().unwrap()).collect();
    let mean = v.iter().sum::<f64>() / 6.0;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 5.0).sqrt();
    approx::assert_relative_eq!(t.a.value, mean, max_relative = 1e-12);
    approx::assert_relative_eq!(t.a.error, sd * (1.0 + 1.0 / 6.0f64).sqrt(), max_relative = 1e-12);
    let lammps_t = r.verdicts.iter().find(|v| v.quantity == "mean_temperature_over_T0").unwrap().b;
    assert_eq!(lammps_t.error, 0.0);
    let own: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("lammps/summary.json")).unwrap()).unwrap();
    assert_eq!(Some(lammps_t.value), own["analysis"]["mean_temperature_over_T0"].as_f64());
    // A dilute gas agrees on T (z = 3 with the model error besides), and the bars are reliable.
    assert_eq!(t.outcome, Outcome::Agree, "{t:?}");
    let md = std::fs::read_to_string(same.join("crosscheck.md")).unwrap();
    assert!(md.contains("Same-start comparison") && md.contains("one LAMMPS run against 6 native runs"), "{md}");
    // A finished native run is compared one against one.
    let mut o = one_seed_options(&tmp("crosscheck-native-seeds"), PathBuf::from("/nonexistent/lmp"));
    o.lmp = None;
    o.seeds = 4;
    o.native_dirs = vec![dir.join("native")];
    let e = cross_check(&other, &o).unwrap_err().to_string();
    assert!(e.starts_with("--seeds = 4 with --native"), "{e}");
}
