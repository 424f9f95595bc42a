//! `granclust plan`, `plan --calibrate` and `sweep --engine auto` as a user runs them: the
//! plan's files, a calibration measured and used, the engine per N in the sweep's plan, and the
//! prediction every run records.

use crate::common::{bin, have_lammps, tmp, tmp_dir};

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))).unwrap()
}

fn ok(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{err}");
    err
}

#[test]
fn plan_writes_its_choice_and_rules_out_what_cannot_run() {
    let out = tmp("plan");
    let o = bin()
        .args(["plan", "--n", "2761,30000", "--target", "sigma:0.05", "--cores", "2", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    ok(&o);
    let md = String::from_utf8_lossy(&o.stdout);
    assert!(md.contains("## Plan: σ/R to 5.000 % on 2 core(s)"), "{md}");
    assert_eq!(std::fs::read_to_string(out.join("plan.md")).unwrap(), md);
    let p = json(&out.join("plan.json"));
    assert_eq!(p["target"], serde_json::json!({"kind": "sigma", "value": 0.05}));
    let e = p["entries"].as_array().unwrap();
    assert_eq!((e[0]["n"].as_u64(), e[0]["chosen"].as_str()), (Some(2761), Some("native")));
    let native30 = &e[1]["candidates"].as_array().unwrap()[0];
    assert_eq!(native30["engine"], "native");
    assert_eq!(native30["feasible"], false, "{native30}");
    assert!(
        native30["blocker"].as_str().unwrap().starts_with("inelastic collapse at N = 12000 after 1088.6"),
        "{native30}"
    );
    // Past the collapse: the engine with the smallest calibrated t_c (1e-6); its elastic
    // fraction is counted only up to N = 10 000, so the bias law is not carried to 30 000 and
    // no pair measures it there: its model error is unknown, and the closest to σ to 5 % is
    // LAMMPS (~11 %).
    let tc = &e[1]["candidates"].as_array().unwrap()[1];
    assert_eq!(
        (tc["engine"].as_str(), tc["tc"].as_f64(), tc["chosen"].as_bool()),
        (Some("native"), Some(1e-6), Some(false))
    );
    assert!(tc["model_error_relative"].is_null(), "{tc}");
    assert!(tc["blocker"].as_str().unwrap().contains("at t_c = 1e-6 is not measured"), "{tc}");
    assert_eq!(e[1]["chosen"], "lammps");
    assert!(
        e[1]["reason"].as_str().unwrap().starts_with("no engine meets σ/R to 5.000 %; closest: lammps"),
        "{}",
        e[1]
    );
    // Every candidate of each N, one chosen: native (with TC where the plain engine cannot
    // run), lammps ×1, lammps ×2, and both again with the exact wall in place of the layer.
    for (entry, want) in e.iter().zip([5, 6]) {
        let c = entry["candidates"].as_array().unwrap();
        assert_eq!(c.len(), want, "{entry}");
        assert_eq!(c.iter().filter(|p| p["chosen"] == true).count(), 1);
    }
}

#[test]
fn bad_plan_input_is_one_line_naming_it() {
    for (args, want) in [
        (
            vec!["plan", "--n", "100", "--target", "sigma:5"],
            "granclust: error: --target = \"sigma:5\": allowed: sigma:REL",
        ),
        (vec!["plan", "--n", "100", "--cores", "0"], "granclust: error: --cores = 0: allowed: 1 or more"),
        (vec!["plan", "--n", "10:5:1"], "granclust: error: --n = \"10:5:1\": range"),
        (
            vec!["plan", "--n", "100", "--set", "collisions.restitution=0.9"],
            "granclust: error: scene key `collisions.restitution` = 0.9: the calibration was measured at collisions.restitution = 0.888",
        ),
    ] {
        let o = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.starts_with(want) && err.lines().count() == 1, "{args:?}: {err}");
    }
}

#[test]
fn a_calibration_is_measured_and_then_predicts_what_it_measured() {
    let dir = tmp("cal");
    let small = ["--set", "run.warmup=50", "--set", "run.series_interval=0.5"];
    let o = bin()
        .args(["plan", "--calibrate", "--n", "150", "--calibrate-time", "40", "--out"])
        .arg(&dir)
        .args(small)
        .output()
        .unwrap();
    let err = ok(&o);
    assert!(err.contains("N = 150: timed run of 40 time units"), "{err}");
    let file = dir.join("calibration.toml");
    let text = std::fs::read_to_string(&file).unwrap();
    let cal = granclust::plan::Calibration::parse(&text, "calibration.toml").unwrap();
    let p = &cal.native[0];
    // The timed run's own counts: collisions over its simulated time.
    let s = json(&dir.join("runs/native-n150/timed/summary.json"));
    let rate = s["collisions"].as_f64().unwrap() / s["simulated_time"].as_f64().unwrap();
    assert_eq!((p.n, p.collisions_per_time_unit), (150, rate));
    let seconds = p.wall_seconds_per_time_unit.unwrap();
    // Planning with it: N = 150 is now read off the calibration itself.
    let o = bin()
        .args(["plan", "--n", "150", "--target", "production:1000", "--cores", "1", "--out"])
        .arg(dir.join("plan"))
        .arg("--calibration")
        .arg(&file)
        .args(small)
        .output()
        .unwrap();
    ok(&o);
    let plan = json(&dir.join("plan/plan.json"));
    let native = &plan["entries"][0]["candidates"][0];
    assert_eq!(native["collisions_per_time_unit"].as_f64(), Some(rate));
    // The planner reads back the number the calibration stored (exactly, whatever the clock
    // measured): no timing is compared.
    assert_eq!(native["wall_seconds_per_time_unit"].as_f64(), Some(seconds));
    let wall = native["wall_clock_seconds"].as_f64().unwrap();
    approx::assert_relative_eq!(wall, seconds * 1050.0, max_relative = 1e-12);
}

#[test]
fn a_lammps_calibration_times_lammps_from_the_native_engines_formed_cluster() {
    if !have_lammps() {
        return;
    }
    let _ranks = crate::lammps_mpi::ranks_lock();
    let dir = tmp("cal-lammps");
    let o = bin()
        .args(["plan", "--calibrate", "--lammps", "--n", "150", "--calibrate-time", "20", "--out"])
        .arg(&dir)
        .args(["--set", "run.warmup=30", "--set", "run.series_interval=0.5"])
        // A soft deck, few steps per time unit: two ranks on a busy machine cost ms per step.
        .args(["--set", "lammps.kn=1e3", "--set", "lammps.steps_per_contact=25"])
        .output()
        .unwrap();
    ok(&o);
    let cal = granclust::plan::Calibration::parse(
        &std::fs::read_to_string(dir.join("calibration.toml")).unwrap(),
        "calibration.toml",
    )
    .unwrap();
    let mpirun = granclust::lammps::runner::on_path("mpirun").is_some();
    assert_eq!(cal.lammps.iter().map(|p| p.ranks).collect::<Vec<_>>(), if mpirun { vec![1, 2] } else { vec![1] });
    let state = dir.join("runs/native-n150/warmup/final_state.bin");
    for p in &cal.lammps {
        let s = json(&dir.join(format!("runs/lammps-n150-np{}/summary.json", p.ranks)));
        // Started where the native warm-up ended, timed over ten time units of the deck.
        let placed = s["scene"]["particles"]["placement"]["file"].as_str().unwrap();
        assert_eq!(std::path::Path::new(placed), state, "{placed}");
        assert_eq!(s["production_time"].as_f64(), Some(granclust::plan::calibrate::LAMMPS_TIME));
        // The stored cost is the run's own, per rank: exactly, whatever the clock measured.
        let core = s["lammps"]["core_ns_per_atom_step"].as_f64().unwrap();
        assert_eq!(p.ns_per_atom_step, core / p.ranks as f64);
        assert_eq!((p.n, p.kn, p.steps_per_contact), (150, 1e3, 25.0));
        assert!(p.source.contains("from the native warm-up's final state"), "{}", p.source);
    }
}

#[test]
fn a_run_records_the_planner_s_prediction() {
    let root = tmp_dir("predicted");
    let set = ["--set", "particles.n=500", "--set", "run.warmup=100", "--set", "run.production=400"];
    ok(&bin().args(["run", "--out"]).arg(root.join("run")).args(set).output().unwrap());
    ok(&bin()
        .args(["plan", "--n", "500", "--target", "production:400", "--cores", "1", "--out"])
        .arg(root.join("plan"))
        .args(set)
        .output()
        .unwrap());
    let s = json(&root.join("run/summary.json"));
    let planned = &json(&root.join("plan/plan.json"))["entries"][0]["candidates"][0]["wall_clock_seconds"];
    assert_eq!(&s["predicted_wall_clock_seconds"], planned);
    assert!(s["predicted_wall_clock_seconds"].as_f64().unwrap() > 0.0);
}

/// `granclust sweep --engine auto --n NS --target TARGET --executor slurm --no-submit --out OUT`.
fn auto_sweep_to_slurm(ns: &str, target: &str, out: &std::path::Path) -> std::process::Output {
    bin()
        .args([
            "sweep",
            "--engine",
            "auto",
            "--n",
            ns,
            "--target",
            target,
            "--executor",
            "slurm",
            "--no-submit",
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn an_auto_sweep_gives_each_n_the_planned_engine() {
    let out = tmp("auto-sweep");
    let err = ok(&auto_sweep_to_slurm("300,30000", "sigma:0.05", &out));
    assert!(err.contains("--engine auto: N = 300: cheapest that meets σ/R to 5.000 %: native"), "{err}");
    assert!(err.contains("--engine auto: N = 30000: no engine meets"), "{err}");
    let plan = json(&out.join("sweep.json"));
    let jobs = plan["jobs"].as_array().unwrap();
    // Each run gets the production the plan says σ to 5 % needs at its N, in whole snapshot
    // intervals (100 time units in the default scene), not the scene's 10⁵.
    let entries = json(&out.join("plan.json"))["entries"].clone();
    let production = |k: usize| {
        let chosen = entries[k]["candidates"].as_array().unwrap().iter().find(|c| c["chosen"] == true).unwrap().clone();
        let p = chosen["production"].as_f64().unwrap();
        format!("run.production={}", (p / 100.0).ceil() * 100.0)
    };
    assert_eq!(
        jobs[0],
        serde_json::json!({"engine": "native", "n": 300, "seed": 1, "dir": "runs/native-n300-s1", "set": [production(0)]})
    );
    assert_ne!(production(0), "run.production=100000", "the plan's production is not the scene's");
    // N = 30 000: nothing meets σ to 5 %; the closest is LAMMPS with the layer (its model
    // error, ~11 %, is known; the TC model's at t_c = 1e-6 is not measured there; the exact
    // wall's ~4 % would leave the statistics a production longer than one deck's 10⁹ steps),
    // on two ranks.
    assert_eq!(
        jobs[1],
        serde_json::json!({"engine": "lammps", "n": 30000, "seed": 1, "dir": "runs/lammps-n30000-s1", "set": [production(1)]})
    );
    assert_eq!(plan["lmp_np"], 2, "the plan's ranks");
    assert!(out.join("plan.json").exists() && out.join("plan.md").exists());
    // One job array per engine and time limit: N = 300 is predicted at seconds, N = 30 000 on
    // LAMMPS at days, so each asks for what it needs (two tasks for the two ranks).
    assert!(!out.join("slurm/sweep.sbatch").exists(), "two arrays, no single script");
    let small = std::fs::read_to_string(out.join("slurm/sweep-1-native.sbatch")).unwrap();
    assert!(small.contains("#SBATCH --array=0\n") && small.contains("#SBATCH --time=00:10:00\n"), "{small}");
    let big = std::fs::read_to_string(out.join("slurm/sweep-2-lammps.sbatch")).unwrap();
    assert!(big.contains("#SBATCH --array=1\n") && big.contains("#SBATCH --ntasks=2\n"), "{big}");
    let hours = |h: &str| {
        let (d, rest) = h.split_once('-').unwrap_or(("0", h));
        d.parse::<f64>().unwrap() * 24.0 + rest[..2].parse::<f64>().unwrap() + rest[3..5].parse::<f64>().unwrap() / 60.0
    };
    let limit = big.lines().find_map(|l| l.strip_prefix("#SBATCH --time=")).unwrap();
    let predicted = json(&out.join("plan.json"))["entries"][1]["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["chosen"] == true)
        .unwrap()["wall_clock_seconds"]
        .as_f64()
        .unwrap()
        / 3600.0;
    assert!(hours(limit) >= 2.0 * predicted && hours(limit) <= 8.0 * predicted, "{limit} for {predicted} h");
    let submit = std::fs::read_to_string(out.join("slurm/submit.sh")).unwrap();
    assert_eq!(submit.lines().filter(|l| l.starts_with("sbatch ")).count(), 2, "{submit}");
    // A production target at N = 15 000 meets with any engine that runs: the plain engine
    // would collapse in 6000 time units, so the calibrated TC model, the cheapest.
    let out = tmp("auto-sweep-tc");
    let err = ok(&auto_sweep_to_slurm("15000", "production:1000", &out));
    assert!(
        err.contains(
            "--engine auto: N = 15000: cheapest that meets 1000 time units of production: native (t_c = 1e-6)"
        ),
        "{err}"
    );
    let plan = json(&out.join("sweep.json"));
    assert_eq!(
        plan["jobs"][0],
        serde_json::json!({"engine": "native", "n": 15000, "seed": 1, "dir": "runs/native-tc-n15000-s1", "set": ["collisions.tc=1e-6", "run.production=1000"]})
    );
    assert!(plan.get("lmp_np").is_none(), "no LAMMPS run, no ranks");
    // --target without --engine auto is refused.
    let o = bin()
        .args(["sweep", "--n", "300", "--target", "sigma:0.05", "--out"])
        .arg(tmp("x").as_os_str())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("they need --engine auto"));
}

#[test]
fn run_engine_auto_runs_the_planned_engine() {
    let root = tmp_dir("run-auto");
    // N = 500: the native engine, in a fraction of a second.
    let o = bin()
        .args([
            "run",
            "--engine",
            "auto",
            "--set",
            "particles.n=500",
            "--set",
            "run.warmup=10",
            "--set",
            "run.production=50",
        ])
        .arg("--out")
        .arg(root.join("small"))
        .output()
        .unwrap();
    let err = ok(&o);
    assert!(
        err.contains("granclust run: --engine auto: cheapest that meets 50 time units of production: native"),
        "{err}"
    );
    assert_eq!(json(&root.join("small/summary.json"))["engine"], "native");
    // N = 30 000: the plain engine's f64 resolution rules it out however short the run (a
    // run this short would outlast no measured collapse), so, where a calibration times the TC
    // model cheaper than LAMMPS there, the TC model runs. (The embedded one times t_c = 1e-6
    // only to N = 20 000, and carried to 30 000 it predicts LAMMPS on two ranks faster.)
    let large = ["--set", "particles.n=30000", "--set", "run.warmup=0", "--set", "run.production=0.04"];
    let short = ["--set", "run.series_interval=0.01", "--set", "run.snapshot_interval=0.02"];
    let cheap_tc = root.join("cheap-tc.toml");
    std::fs::write(
        &cheap_tc,
        "format = \"granclust-calibration\"\n[system]\nradius = 100.0\ndiameter = 1.0\nmass = 1.0\nrestitution = 0.888\nwall_temperature = 1.0\n\
         [[native]]\nn = 30000\ntc = 1e-6\ncollisions_per_time_unit = 1.0e6\nwall_seconds_per_time_unit = 1.0\nelastic_fraction = 0.05\nsource = \"test\"\n",
    )
    .unwrap();
    let o = bin()
        .args(["run", "--engine", "auto", "--no-analyze", "--calibration", cheap_tc.to_str().unwrap()])
        .args(large)
        .args(short)
        .arg("--out")
        .arg(root.join("tc"))
        .output()
        .unwrap();
    let err = ok(&o);
    assert!(err.contains("--engine auto: with --set collisions.tc=1e-6"), "{err}");
    let s = json(&root.join("tc/summary.json"));
    assert_eq!((s["engine"].as_str(), s["scene"]["collisions"]["tc"].as_f64()), (Some("native"), Some(1e-6)), "{s}");
    if !have_lammps() {
        return;
    }
    // A calibration that saw the TC model collapse too leaves LAMMPS, run into the same --out.
    let cal = root.join("cal.toml");
    let mut text = granclust::record::calibration::EMBEDDED_CALIBRATION.to_string();
    for tc in ["1e-6", "1e-4"] {
        text.push_str(&format!("\n[[collapse]]\nn = 12000\ntc = {tc}\ntime = 0.01\nsource = \"test\"\n"));
    }
    std::fs::write(&cal, text).unwrap();
    let o = bin()
        .args(["run", "--engine", "auto", "--calibration", cal.to_str().unwrap()])
        .args(large)
        .args(short)
        .arg("--out")
        .arg(root.join("large"))
        .output()
        .unwrap();
    let err = ok(&o);
    assert!(err.contains("--engine auto: cheapest that meets") && err.contains(": lammps ×"), "{err}");
    let s = json(&root.join("large/summary.json"));
    assert_eq!((s["engine"].as_str(), s["n"].as_u64()), (Some("lammps"), Some(30000)), "{s}");
    assert!(s["predicted_wall_clock_seconds"].as_f64().unwrap() > 0.0, "{s}");
    // --resume keeps the run's own engine.
    let o = bin().args(["run", "--engine", "auto", "--resume", "--out"]).arg(root.join("small")).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("drop --engine auto"));
}

#[test]
fn cross_check_engine_auto_runs_the_native_variant_the_plan_picks() {
    let root = tmp_dir("cross-auto");
    let cal = root.join("cal.toml");
    let mut text = granclust::record::calibration::EMBEDDED_CALIBRATION.to_string();
    for tc in ["1e-6", "1e-4"] {
        text.push_str(&format!("\n[[collapse]]\nn = 12000\ntc = {tc}\ntime = 0.01\nsource = \"test\"\n"));
    }
    std::fs::write(&cal, text).unwrap();
    let large = ["--set", "particles.n=30000", "--set", "run.warmup=0", "--set", "run.production=0.4"];
    let short = ["--set", "run.series_interval=0.01", "--set", "run.snapshot_interval=0.02"];
    // A calibration in which the TC model collapses too leaves no native side: refused before
    // anything runs, naming each native candidate's blocker.
    let o = bin()
        .args(["cross-check", "--engine", "auto", "--calibration", cal.to_str().unwrap()])
        .args(large)
        .arg("--out")
        .arg(root.join("none"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("the native engine cannot run N = 30000: native: the Grossman core's gap is"), "{err}");
    // 0.4 time units against a mean time to collapse of 0.01: 100.0 %.
    assert!(
        err.contains("native (t_c = 1e-6): inelastic collapse at N = 12000 after 0.01 time units from the lattice (t_c = 1e-6): a run of 0.4 collapses with probability 100.0 %"),
        "{err}"
    );
    assert!(!root.join("none").exists());
    // --native names the native side already.
    let o = bin().args(["cross-check", "--engine", "auto", "--native"]).arg(&root).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the finished run is the native side"));
    if !have_lammps() {
        return;
    }
    // N = 30 000 is past the plain engine's f64 resolution: the native side runs the calibrated TC
    // model, LAMMPS the same system without it.
    let out = root.join("tc");
    let o = bin()
        .args(["cross-check", "--engine", "auto"])
        .args(large)
        .args(short)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1), "{err}");
    assert!(err.contains("--engine auto: native side: native (t_c = 1e-6)"), "{err}");
    let native = json(&out.join("native/summary.json"));
    let lammps = json(&out.join("lammps/summary.json"));
    assert_eq!(native["scene"]["collisions"]["tc"].as_f64(), Some(1e-6), "{native}");
    assert!(lammps["scene"]["collisions"].get("tc").is_none_or(|t| t.is_null()), "{lammps}");
    assert_eq!((lammps["engine"].as_str(), lammps["n"].as_u64()), (Some("lammps"), Some(30000)));
    assert_eq!(json(&out.join("crosscheck.json"))["native_tc"].as_f64(), Some(1e-6));
    let md = std::fs::read_to_string(out.join("crosscheck.md")).unwrap();
    assert!(md.contains("The native engine ran with the TC model at t_c = 1e-6"), "{md}");
}
