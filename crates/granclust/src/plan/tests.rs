//! The planner's unit tests: its model against the calibration's measurements and the
//! published laws it rests on.

use super::*;
use crate::record::calibration;

fn options(ns: &[usize], target: Target, cores: u32) -> PlanOptions {
    PlanOptions { ns: ns.to_vec(), target, cores, calibration: Calibration::embedded() }
}

/// The embedded calibration as it was before t_c = 1e-6 and the bias law: the TC model at
/// t_c = 1e-4 only, its accuracy from the measured pairs (`tc_accuracy`), for the tests of
/// that path.
fn options_tc4(ns: &[usize], target: Target, cores: u32) -> PlanOptions {
    let mut o = options(ns, target, cores);
    o.calibration.native.retain(|p| p.tc == 0.0 || p.tc == 1e-4);
    o.calibration.tc_bias.clear();
    o
}

fn candidate(r: &PlanReport, n: usize, engine: EngineKind, ranks: u32) -> Prediction {
    let e = r.entries.iter().find(|e| e.n == n).unwrap();
    e.candidates.iter().find(|p| p.engine == engine && p.ranks == ranks).unwrap().clone()
}

#[test]
fn targets_parse_and_bad_ones_say_what_is_allowed() {
    assert_eq!(Target::parse("sigma:0.05").unwrap(), Target::Sigma(0.05));
    assert_eq!(Target::parse("nmax:0.01").unwrap(), Target::NMax(0.01));
    assert_eq!(Target::parse("production:1e5").unwrap(), Target::Production(1e5));
    for bad in ["sigma", "sigma:2", "nmax:-0.1", "production:0", "speed:1", "sigma:x"] {
        let e = Target::parse(bad).unwrap_err().to_string();
        assert!(e.starts_with(&format!("--target = {bad:?}: allowed: sigma:REL")), "{e}");
    }
}

#[test]
fn a_measured_point_is_predicted_as_measured() {
    // The calibration's N = 2761 point: 1150.1 collisions and 1.2992e-3 s per time unit.
    let s = Scene::default_scene();
    let r = plan(&s, &options(&[2761], Target::Production(1e4), 1)).unwrap();
    let p = candidate(&r, 2761, EngineKind::Native, 1);
    assert_eq!(p.collisions_per_time_unit, Some(1150.1));
    approx::assert_relative_eq!(p.wall_clock_seconds.unwrap(), 1.2992e-3 * (1e4 + s.run.warmup), max_relative = 1e-12);
    assert!(p.feasible && p.meets_target && p.chosen, "{p:?}");
}

#[test]
fn lammps_seconds_per_time_unit_match_the_measured_table() {
    // ns per atom-step × N / dt, with dt from the contact model: at n_c = 25 the timed
    // run's own s per time unit comes back (data/calibration.toml, N = 6000, kn = 1e5,
    // one rank: 6.80 s of run loops over 10 time units).
    let mut s = Scene::default_scene();
    assert_eq!((s.lammps.kn, s.lammps.steps_per_contact), (1e5, 50.0));
    s.lammps.steps_per_contact = 25.0;
    let r = plan(&s, &options(&[6000], Target::Production(1e3), 2)).unwrap();
    approx::assert_relative_eq!(
        candidate(&r, 6000, EngineKind::Lammps, 1).wall_seconds_per_time_unit.unwrap(),
        6.80 / 10.0,
        max_relative = 2e-3
    );
    // The default deck (n_c = 50) too, each rank count from its own point.
    let s = Scene::default_scene();
    let r = plan(&s, &options(&[6000], Target::Production(1e3), 2)).unwrap();
    let cal = Calibration::embedded();
    for ranks in [1, 2] {
        let pt =
            cal.lammps.iter().find(|p| p.n == 6000 && p.steps_per_contact == 50.0 && p.kn == 1e5 && p.ranks == ranks);
        let pt = pt.unwrap();
        assert!(pt.source.contains("formed cluster"), "{pt:?}");
        let dt = crate::lammps::params::contact(1e5, 0.888, 1.0, 1.0, 1.0, 50.0).dt;
        approx::assert_relative_eq!(
            candidate(&r, 6000, EngineKind::Lammps, ranks).wall_seconds_per_time_unit.unwrap(),
            pt.ns_per_atom_step * 1e-9 * 6000.0 / dt,
            max_relative = 1e-6
        );
    }
}

#[test]
fn ranks_beyond_the_measured_keep_the_measured_efficiency() {
    let s = Scene::default_scene();
    let r = plan(&s, &options(&[6000], Target::Production(1e3), 8)).unwrap();
    let two = candidate(&r, 6000, EngineKind::Lammps, 2).wall_seconds_per_time_unit.unwrap();
    let eight = candidate(&r, 6000, EngineKind::Lammps, 8);
    // Predictions from the stored calibration, no clock: eight ranks keep two's core-ns.
    approx::assert_relative_eq!(eight.wall_seconds_per_time_unit.unwrap(), two / 4.0, max_relative = 1e-12);
    assert!(eight.notes.iter().any(|n| n.contains("8 ranks not measured")), "{:?}", eight.notes);
}

#[test]
fn the_error_law_inverts_a_measured_run() {
    // N = 300 reported σ/R to 2.302 % over 40 000 time units: asking for that error must ask
    // for that production (above the reliability floor 80 h/k = 6708 there).
    let r = plan(&Scene::default_scene(), &options(&[300], Target::Sigma(0.02302), 1)).unwrap();
    let p = candidate(&r, 300, EngineKind::Native, 1);
    approx::assert_relative_eq!(p.production.unwrap(), 40_000.0, max_relative = 1e-3);
    approx::assert_relative_eq!(p.statistical_error_relative.unwrap(), 0.02302, max_relative = 1e-9);
}

#[test]
fn measured_sigma_errors_follow_the_ornstein_uhlenbeck_law() {
    // For a 2D Ornstein–Uhlenbeck process of e-folding time τ, the variance per component
    // averaged over T has relative error √(τ/T), so σ has ½√(τ/T): c = e √(T/τ) = 0.5. The
    // measured bars (2 seeds each, themselves uncertain by ~25 %) must agree within 50 %.
    for p in &Calibration::embedded().relaxation {
        let c = p.sigma_relative_error * (p.production / p.relaxation_time).sqrt();
        assert!((0.5 / 1.5..=0.5 * 1.5).contains(&c), "N = {}: c = {c}", p.n);
    }
}

#[test]
fn the_native_engine_is_ruled_out_by_collapse_and_by_f64_resolution() {
    // The embedded calibration saw the plain engine collapse at N = 6000 after 22 346 time
    // units from the lattice, at 8000 after 17 355, at 10 000 after 4732 and at 12 000 after
    // 1088.6.
    let risk_in = |p: &Prediction| {
        let why = p.notes.iter().find(|n| n.starts_with("inelastic collapse")).unwrap();
        let pct = why.split("with probability ").nth(1).unwrap().split(' ').next().unwrap();
        pct.parse::<f64>().unwrap() / 100.0
    };
    let r = plan(&Scene::default_scene(), &options(&[5055, 6000, 8000, 12000, 30000], Target::Sigma(0.05), 2)).unwrap();
    // No collapse measured at or below N = 5055: feasible however long the run.
    let at5 = candidate(&r, 5055, EngineKind::Native, 1);
    assert!(at5.feasible && at5.production.unwrap() > 1e4, "{at5:?}");
    assert!(!at5.notes.iter().any(|n| n.contains("inelastic collapse")), "{at5:?}");
    // At N = 6000 its own collapse bounds the mean: ~10⁵ time units would collapse.
    let at6 = candidate(&r, 6000, EngineKind::Native, 1);
    assert!(
        !at6.feasible && at6.blocker.as_ref().unwrap().starts_with("inelastic collapse at N = 6000 after 22345.84")
    );
    approx::assert_relative_eq!(
        risk_in(&at6),
        1.0 - (-(at6.warmup + at6.production.unwrap()) / 22345.84).exp(),
        epsilon = 1e-3
    );
    // σ to 5 % at N = 8000 needs ~10⁵ time units: collapse is all but certain.
    let at8 = candidate(&r, 8000, EngineKind::Native, 1);
    let length = at8.warmup + at8.production.unwrap();
    assert!(!at8.feasible && !at8.meets_target, "{at8:?}");
    assert!(at8.blocker.as_ref().unwrap().starts_with("inelastic collapse at N = 8000 after 17355 time units"));
    approx::assert_relative_eq!(risk_in(&at8), 1.0 - (-length / 17355.0).exp(), epsilon = 1e-3);
    // At N = 12 000 the earliest collapse at or below it (its own, t = 1088.6) is the bound.
    let at12 = candidate(&r, 12000, EngineKind::Native, 1);
    assert!(
        !at12.feasible && at12.blocker.as_ref().unwrap().starts_with("inelastic collapse at N = 12000 after 1088.6"),
        "{at12:?}"
    );
    let at30 = candidate(&r, 30000, EngineKind::Native, 1);
    assert!(!at30.feasible, "{at30:?}");
    assert!(at30.notes.iter().any(|n| n.contains("ulps of f64 positions")), "{:?}", at30.notes);
    // A short run at N = 8000 collapses with a chance below the accepted 10 %: it runs, and
    // says its risk. 1000 + 500 time units against a mean of 17 355: 8.3 %.
    let mut short = Scene::default_scene();
    short.run.warmup = 1000.0;
    let r = plan(&short, &options(&[8000, 10000], Target::Production(500.0), 1)).unwrap();
    let at8 = candidate(&r, 8000, EngineKind::Native, 1);
    assert!(at8.feasible && at8.blocker.is_none(), "{at8:?}");
    approx::assert_relative_eq!(risk_in(&at8), 1.0 - (-1500.0f64 / 17355.0).exp(), epsilon = 1e-3);
    assert!(risk_in(&at8) < COLLAPSE_RISK);
    // The same run at N = 10 000 (mean 4732): 27 %, ruled out.
    let at10 = candidate(&r, 10000, EngineKind::Native, 1);
    assert!(!at10.feasible, "{at10:?}");
    approx::assert_relative_eq!(risk_in(&at10), 1.0 - (-1500.0f64 / 4732.43).exp(), epsilon = 1e-3);
}

#[test]
fn the_choice_is_the_cheapest_that_meets_the_target() {
    let s = Scene::default_scene();
    // σ to 5 %: the native engine at N = 2761 (no TC candidate where it runs). At N = 15 000
    // nothing meets it: the layer's model error on σ (a 2σ bound, ~11 %) and the TC model's,
    // at least its bound at N = 8000 (|−9.4 %| + 2 × 10.0 %), exceed 5 %, and LAMMPS with the
    // exact wall (~4.2 %) would leave the statistics a run longer than one deck's 10⁹ steps.
    // The closest is the layer on two ranks (the same error, sooner).
    let r = plan(&s, &options_tc4(&[2761, 15000], Target::Sigma(0.05), 2)).unwrap();
    assert_eq!(r.entries[0].chosen, EngineKind::Native);
    let labels: Vec<String> = r.entries[0].candidates.iter().map(report::label).collect();
    assert_eq!(labels, ["native", "lammps ×1", "lammps ×2", "lammps exact wall ×1", "lammps exact wall ×2"]);
    assert!(r.entries[0].reason.starts_with("cheapest that meets"), "{}", r.entries[0].reason);
    let e = &r.entries[1];
    assert!(e.reason.starts_with("no engine meets σ/R to 5.000 %; closest: lammps ×2"), "{}", e.reason);
    let tc = e.candidates.iter().find(|p| p.tc > 0.0).unwrap();
    approx::assert_relative_eq!(tc.model_error_relative.unwrap(), 0.094 + 2.0 * 0.100, max_relative = 1e-12);
    assert!(e.reason.contains("is measured only up to N = 8000: at least its bound there, 29.40 %"), "{}", e.reason);
    assert!(e.reason.contains("lammps exact wall ×2: warm-up and production need"), "{}", e.reason);
    // A model error not measured at all is not taken as none: the TC candidate is still
    // ranked after LAMMPS, though it would be cheaper.
    let mut o = options_tc4(&[15000], Target::Sigma(0.05), 2);
    o.calibration.tc_accuracy.retain(|a| a.quantity != "sigma_over_R");
    let r = plan(&s, &o).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    assert!(tc.model_error_relative.is_none() && !tc.chosen, "{tc:?}");
    assert_eq!(r.entries[0].chosen, EngineKind::Lammps, "{}", r.entries[0].reason);
    let lammps_seconds = candidate(&r, 15000, EngineKind::Lammps, 2).wall_clock_seconds.unwrap();
    assert!(tc.wall_clock_seconds.unwrap() < lammps_seconds, "{tc:?}");
    // A target looser than the model error: LAMMPS meets it, and two ranks are cheaper.
    let me = crate::compare::model_error::for_scene(&s, None, None).unwrap().relative("sigma_over_R").unwrap();
    let r = plan(&s, &options_tc4(&[15000], Target::Sigma(2.0 * me), 2)).unwrap();
    let e = &r.entries[0];
    assert_eq!((e.chosen, e.chosen_ranks), (EngineKind::Lammps, 2), "{}", e.reason);
    let p = candidate(&r, 15000, EngineKind::Lammps, 2);
    // The statistics get at most what the model error leaves, in quadrature (less when the
    // reliability floor of 80 h/k sets the production).
    let stat = p.statistical_error_relative.unwrap();
    assert!(stat <= ((2.0 * me).powi(2) - me * me).sqrt() * (1.0 + 1e-12), "{stat} against {me}");
    assert!(stat.hypot(me) <= 2.0 * me, "{p:?}");
    approx::assert_relative_eq!(r.total_core_hours, p.core_hours.unwrap(), max_relative = 1e-12);
}

#[test]
fn the_native_candidate_is_the_chosen_native_or_the_fastest_feasible_one() {
    let s = Scene::default_scene();
    // σ to 0.1 % at N = 2761: nothing meets it, the plain engine is the native candidate;
    // at N = 15 000 the plain engine collapses, so the calibrated TC model is, whatever
    // engine the plan chose (with a loose target: LAMMPS).
    let me = crate::compare::model_error::for_scene(&s, None, None).unwrap().relative("sigma_over_R").unwrap();
    let r = plan(&s, &options_tc4(&[2761, 15000], Target::Sigma(2.0 * me), 2)).unwrap();
    let p = r.entries[0].native_candidate().unwrap();
    assert_eq!((p.engine, p.tc, p.feasible), (EngineKind::Native, 0.0, true));
    assert_eq!(r.entries[1].chosen, EngineKind::Lammps, "{}", r.entries[1].reason);
    let p = r.entries[1].native_candidate().unwrap();
    assert_eq!((p.engine, p.tc, p.chosen), (EngineKind::Native, 1e-4, false));
    // At N = 30 000 the plain engine is ruled out (collapse, f64 precision), and only its
    // blocker is listed; the TC model is the native candidate.
    let r = plan(&s, &options_tc4(&[30000], Target::Production(10.0), 2)).unwrap();
    let e = &r.entries[0];
    let p = e.native_candidate().unwrap();
    assert_eq!(p.tc, 1e-4, "{}", e.native_blockers());
    // A run of 5000 + 10 time units against a mean time to collapse of 1088.6: 99.0 %.
    assert_eq!(
        e.native_blockers(),
        "native: inelastic collapse at N = 12000 after 1088.6 time units from the lattice (no TC model): a run of 5010 collapses with probability 99.0 % (allowed: 10 %): enable collisions.tc"
    );
}

#[test]
fn the_tc_candidate_is_the_smallest_calibrated_t_c_that_runs_at_n() {
    let s = Scene::default_scene();
    let mut o = options_tc4(&[10000, 15000], Target::Production(100.0), 1);
    // A smaller t_c measured at N = 10 000 that collapsed at N = 12 000.
    o.calibration.native.push(calibration::NativePoint {
        n: 10000,
        tc: 1e-5,
        collisions_per_time_unit: 2.0e5,
        wall_seconds_per_time_unit: Some(0.3),
        elastic_fraction: None,
        source: "test".into(),
    });
    let collapse = |n, tc, time| calibration::CollapsePoint { n, tc, time, source: "test".into() };
    o.calibration.collapse.push(collapse(12000, 1e-5, 500.0));
    let r = plan(&s, &o).unwrap();
    let tc_of = |k: usize| r.entries[k].candidates.iter().find(|p| p.tc > 0.0).unwrap().clone();
    let (at10, at15) = (tc_of(0), tc_of(1));
    assert_eq!((at10.tc, at10.feasible), (1e-5, true), "{at10:?}");
    approx::assert_relative_eq!(at10.collisions_per_time_unit.unwrap(), 2.0e5, max_relative = 1e-12);
    assert_eq!((at15.tc, at15.feasible), (1e-4, true), "{at15:?}");
    // Where every calibrated t_c collapses, the smallest is listed with its blocker.
    o.calibration.collapse.push(collapse(14000, 1e-4, 9.0));
    let r = plan(&s, &o).unwrap();
    let at15 = r.entries[1].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    assert_eq!((at15.tc, at15.feasible), (1e-5, false));
    assert!(at15.blocker.as_deref().unwrap().starts_with("inelastic collapse at N = 12000"), "{at15:?}");
}

#[test]
fn the_tc_rate_beyond_the_measured_follows_the_power_law_of_the_last_two() {
    let s = Scene::default_scene();
    let mut o = options_tc4(&[25000], Target::Production(100.0), 1);
    o.calibration.native.retain(|p| p.tc != 1e-4);
    let point = |n, rate| calibration::NativePoint {
        n,
        tc: 1e-4,
        collisions_per_time_unit: rate,
        wall_seconds_per_time_unit: Some(rate / 1e6),
        elastic_fraction: None,
        source: "test".into(),
    };
    // 1e5 at N = 10 000, 8e5 at 20 000: p = 3, so 8e5 × 1.25³ at 25 000.
    o.calibration.native.extend([point(20000, 8e5), point(10000, 1e5)]);
    let r = plan(&s, &o).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    approx::assert_relative_eq!(tc.collisions_per_time_unit.unwrap(), 8e5 * 1.25f64.powi(3), max_relative = 1e-12);
    assert!(tc.notes.iter().any(|n| n.contains("from N = 10000 and 20000 by their power law ∝ N^3.00")), "{tc:?}");
    // The seconds: the rate over the collisions per second of the largest timed point (1e6;
    // the test's own calibration numbers, no clock).
    let secs = tc.collisions_per_time_unit.unwrap() / 1e6;
    approx::assert_relative_eq!(tc.wall_seconds_per_time_unit.unwrap(), secs, max_relative = 1e-12);
    // A rate that fell is carried flat, not extrapolated downwards.
    o.calibration.native.retain(|p| p.tc != 1e-4);
    o.calibration.native.extend([point(20000, 8e5), point(10000, 9e5)]);
    let r = plan(&s, &o).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    approx::assert_relative_eq!(tc.collisions_per_time_unit.unwrap(), 8e5, max_relative = 1e-12);
}

#[test]
fn the_tc_models_measured_accuracy_cost_is_its_model_error() {
    let s = Scene::default_scene();
    // n_max to 12 % at N = 10 000: the measured cost there, |+3.726 %| + 2 × 2.863 % =
    // 9.452 %, leaves √(12² − 9.452²) % to the statistics, and the TC model meets it.
    let r = plan(&s, &options_tc4(&[10000, 12000], Target::NMax(0.12), 1)).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    approx::assert_relative_eq!(tc.model_error_relative.unwrap(), 0.03726 + 2.0 * 0.02863, max_relative = 1e-12);
    assert!(tc.meets_target && tc.chosen, "{tc:?}");
    let stat = tc.statistical_error_relative.unwrap();
    assert!(stat <= (0.12f64.powi(2) - 0.09452f64.powi(2)).sqrt() * (1.0 + 1e-9), "{stat}");
    assert!(tc.notes.iter().any(|n| n.contains("accuracy cost on n_max_over_nc: 9.45 %")), "{:?}", tc.notes);
    // Below it (9.452 % ≥ 9 %) the cost alone rules it out; beyond N = 10 000 it is not
    // measured, so it is not carried there.
    let r = plan(&s, &options_tc4(&[10000], Target::NMax(0.09), 1)).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    assert!(!tc.meets_target, "{tc:?}");
    assert!(tc.blocker.as_deref().unwrap().contains("the model error 9.45 % alone exceeds the target 9.00 %"));
    let r = plan(&s, &options_tc4(&[12000], Target::NMax(0.12), 1)).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    assert!(!tc.meets_target);
    assert!(
        tc.blocker.as_deref().unwrap().contains(
            "on n_max_over_nc at t_c = 1e-4 is measured only up to N = 10000: at least its bound there, 9.45 %"
        ),
        "{tc:?}"
    );
    approx::assert_relative_eq!(tc.model_error_relative.unwrap(), 0.03726 + 2.0 * 0.02863, max_relative = 1e-12);
}

#[test]
fn another_system_is_refused_naming_the_key() {
    let mut s = Scene::default_scene();
    s.container = crate::scene::Container::Circle { radius: 50.0 };
    let e = plan(&s, &options(&[100], Target::Production(1.0), 1)).unwrap_err().to_string();
    assert!(
        e.starts_with("scene key `container.radius` = 50: the calibration was measured at container.radius = 100"),
        "{e}"
    );
}

#[test]
fn runs_record_the_prediction_the_plan_makes() {
    let mut s = Scene::default_scene();
    s.particles.n = 1000;
    s.run.production = 3000.0;
    let r = plan(&s, &options(&[1000], Target::Production(3000.0), 1)).unwrap();
    let planned = candidate(&r, 1000, EngineKind::Native, 1).wall_clock_seconds;
    assert_eq!(predict_run_seconds(&s, EngineKind::Native, 1), planned);
    assert!(planned.unwrap() > 0.0);
    s.collisions.restitution = 0.9;
    assert_eq!(predict_run_seconds(&s, EngineKind::Native, 1), None);
}

#[test]
fn the_tc_bias_law_bounds_the_model_error_by_the_elastic_fraction() {
    let s = Scene::default_scene();
    // σ to 5 % at N = 8000: the plain engine collapses in the long run σ needs; t_c = 1e-6,
    // with 0.209 % of its collisions elastic there, carries (|β| + 2σ_β)·x of the law.
    let o = options(&[8000], Target::Sigma(0.05), 2);
    let law = o.calibration.tc_bias.iter().find(|l| l.quantity == "sigma_over_R").unwrap().clone();
    let x = o.calibration.native.iter().find(|p| p.n == 8000 && p.tc == 1e-6).unwrap().elastic_fraction.unwrap();
    let r = plan(&s, &o).unwrap();
    let e = &r.entries[0];
    let tc = e.candidates.iter().find(|p| p.tc > 0.0).unwrap();
    assert_eq!(tc.tc, 1e-6);
    approx::assert_relative_eq!(
        tc.model_error_relative.unwrap(),
        (law.slope_per_elastic_fraction.abs() + 2.0 * law.slope_error) * x,
        max_relative = 1e-12
    );
    assert!(tc.model_error_relative.unwrap() < 0.025, "{tc:?}");
    assert!(tc.meets_target && tc.chosen, "{}", e.reason);
    assert!(tc.notes.iter().any(|n| n.contains("the TC model's bias on sigma_over_R")), "{:?}", tc.notes);
    // An elastic fraction beyond the law's measured range is not carried: the pair
    // measurements bound it instead (t_c = 1e-4 at N = 30 000: 30.7 % elastic).
    let mut o = options_tc4(&[30000], Target::Sigma(0.05), 2);
    o.calibration.tc_bias = vec![law.clone()];
    let r = plan(&s, &o).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    assert!(!tc.notes.iter().any(|n| n.contains("bias on sigma_over_R")), "{:?}", tc.notes);
    // Within it, t_c = 1e-4 at N = 10 000 (9.7 %): 0.559 × 9.7 % > 5 %, so it does not meet σ to 5 %.
    let mut o = options_tc4(&[10000], Target::Sigma(0.05), 2);
    o.calibration.tc_bias = vec![law.clone()];
    let r = plan(&s, &o).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
    approx::assert_relative_eq!(tc.model_error_relative.unwrap(), law.bound(0.097), max_relative = 1e-12);
    assert!(!tc.meets_target, "{tc:?}");
}

#[test]
fn a_tc_measured_to_a_smaller_n_follows_the_longer_tc_curves_shape() {
    // t_c = 1e-6 is measured to a smaller N than t_c = 1e-4 (to 30 000): at 30 000 the 1e-6
    // rate is its own at its largest measured N times the 1e-4 curve's growth from there.
    let s = Scene::default_scene();
    let mut o = options(&[30000], Target::Production(100.0), 1);
    // t_c = 1e-6 as far as the t_c = 1e-4 curve has a point at its largest N.
    o.calibration.native.retain(|p| !(p.tc == 1e-6 && p.n > 20000));
    let rate = |n: usize, tc: f64| {
        o.calibration.native.iter().find(|p| p.n == n && p.tc == tc).unwrap().collisions_per_time_unit
    };
    let last = o.calibration.native.iter().filter(|p| p.tc == 1e-6).map(|p| p.n).max().unwrap();
    assert!(last < 30000 && o.calibration.native.iter().any(|p| p.n == last && p.tc == 1e-4));
    let want = rate(last, 1e-6) * rate(30000, 1e-4) / rate(last, 1e-4);
    let r = plan(&s, &o).unwrap();
    let tc = r.entries[0].candidates.iter().find(|p| p.tc == 1e-6).unwrap();
    approx::assert_relative_eq!(tc.collisions_per_time_unit.unwrap(), want, max_relative = 1e-9);
    assert!(tc.notes.iter().any(|n| n.contains("along the measured t_c = 1e-4 curve")), "{:?}", tc.notes);
}

#[test]
fn a_wall_clock_tie_goes_to_the_fewest_core_hours() {
    // Scale one LAMMPS candidate's cost so that two ranks predict a little faster than the TC
    // engine on one core: within WALL_CLOCK_TIE the single core wins; beyond it, LAMMPS.
    let s = Scene::default_scene();
    let pick = |lammps_speedup: f64| {
        let mut o = options(&[30000], Target::Production(100.0), 2);
        let r = plan(&s, &o).unwrap();
        let tc = r.entries[0].candidates.iter().find(|p| p.tc == 1e-6).unwrap().wall_clock_seconds.unwrap();
        let two = candidate(&r, 30000, EngineKind::Lammps, 2).wall_clock_seconds.unwrap();
        // LAMMPS's seconds scale with its per-atom-step cost; aim two ranks at tc / speedup.
        let k = tc / two / lammps_speedup;
        for p in &mut o.calibration.lammps {
            p.ns_per_atom_step *= k;
        }
        let r = plan(&s, &o).unwrap();
        let e = &r.entries[0];
        let two = candidate(&r, 30000, EngineKind::Lammps, 2).wall_clock_seconds.unwrap();
        approx::assert_relative_eq!(tc / two, lammps_speedup, max_relative = 1e-3);
        (e.chosen, e.chosen_ranks)
    };
    assert_eq!(pick(1.0 + WALL_CLOCK_TIE / 2.0), (EngineKind::Native, 1));
    assert_eq!(pick(1.0 + 2.0 * WALL_CLOCK_TIE), (EngineKind::Lammps, 2));
}

#[test]
fn the_exact_wall_is_priced_beside_the_layer_with_its_own_model_error_and_runs_so_when_chosen() {
    let s = Scene::default_scene();
    assert_eq!(s.lammps.wall, LammpsWall::Layer);
    let mut exact = s.clone();
    exact.lammps.wall = LammpsWall::Exact;
    let m =
        |sc: &Scene| crate::compare::model_error::for_scene(sc, None, None).unwrap().relative("n_max_over_nc").unwrap();
    let (m_layer, m_exact) = (m(&s), m(&exact));
    // N = 30 000: the TC model's elastic fraction is measured to 25 000 only, so its model
    // error is not known there.
    let r = plan(&s, &options(&[30000], Target::NMax(0.05), 2)).unwrap();
    let e = &r.entries[0];
    for ranks in [1, 2] {
        let of = |wall: Option<LammpsWall>| {
            e.candidates
                .iter()
                .find(|p| p.engine == EngineKind::Lammps && p.ranks == ranks && p.lammps_wall == wall)
                .unwrap()
        };
        let (layer, ex) = (of(None), of(Some(LammpsWall::Exact)));
        assert_eq!((layer.model_error_relative, ex.model_error_relative), (Some(m_layer), Some(m_exact)));
        // The same deck's cost: the walls differ in what they measure, not in a step's price.
        assert_eq!(layer.wall_seconds_per_time_unit, ex.wall_seconds_per_time_unit);
        assert!(!layer.meets_target && ex.meets_target, "layer {m_layer}, exact {m_exact}");
        assert_eq!(report::label(ex), format!("lammps exact wall ×{ranks}"));
    }
    // Where it is the one that meets the target, it is chosen, and its run has the exact wall.
    let chosen = e.candidates.iter().find(|p| p.chosen).unwrap();
    assert_eq!((chosen.engine, chosen.lammps_wall), (EngineKind::Lammps, Some(LammpsWall::Exact)), "{}", e.reason);
    let c = EngineChoice::of(e, &s);
    assert_eq!(c.lammps_wall, Some(LammpsWall::Exact));
    assert_eq!(c.apply(&s).lammps.wall, LammpsWall::Exact);
    let (per_n, _) = crate::sweep::exec::engine_per_n(&[c]);
    assert_eq!(per_n[0].lammps_wall, Some(LammpsWall::Exact));
    // A scene with the exact wall already gets no second set of LAMMPS candidates.
    let r = plan(&exact, &options(&[30000], Target::NMax(0.05), 2)).unwrap();
    assert_eq!(r.entries[0].candidates.iter().filter(|p| p.engine == EngineKind::Lammps).count(), 2);
    assert!(r.entries[0].candidates.iter().all(|p| p.lammps_wall.is_none()));
}

#[test]
fn a_lammps_run_longer_than_one_deck_allows_is_not_planned() {
    // σ to 5 % at N = 30 000 with the exact wall (model error ~4 %) leaves the statistics
    // ~2.7 %: a production of ~4·10⁵ time units, ~2.9·10⁹ steps of dt = 1.4·10⁻⁴ at kn = 10⁵,
    // beyond the 10⁹ one deck runs.
    let s = Scene::default_scene();
    let r = plan(&s, &options(&[30000], Target::Sigma(0.05), 2)).unwrap();
    let dt = crate::lammps::params::contact(1e5, 0.888, 1.0, 1.0, 1.0, 50.0).dt;
    for p in r.entries[0].candidates.iter().filter(|p| p.lammps_wall == Some(LammpsWall::Exact)) {
        let steps = (p.warmup + p.production.unwrap()) / dt;
        assert!(steps > crate::lammps::deck::MAX_STEPS as f64, "{steps}");
        assert!(!p.feasible && !p.meets_target && !p.chosen, "{p:?}");
        assert!(p.blocker.as_deref().unwrap().contains("more than the 1000000000 one LAMMPS deck allows"), "{p:?}");
    }
    // The layer's run, shorter (its model error leaves the statistics the whole 5 %), is built.
    let layer = candidate(&r, 30000, EngineKind::Lammps, 2);
    assert!(layer.feasible && (layer.warmup + layer.production.unwrap()) / dt < 1e9, "{layer:?}");
}
