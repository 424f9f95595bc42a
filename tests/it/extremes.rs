//! The numerical extremes: restitution from elastic to collapsing, N from 1 to the densest
//! placement, tiny boxes, LAMMPS stiffness and time step at and beyond their limits.

use crate::common::{bin, engine, scene, tmp};
use granclust::edmd::placement::max_disks;
use granclust::error::EngineError;
use granclust::scene::{Container, Scene};

fn circle(n: usize, r: f64, eps: f64, extra: &str) -> Scene {
    scene(&format!(
        "[container]\nradius = {r}\n[particles]\nn = {n}\n[collisions]\nrestitution = {eps}\n{extra}\n[wall]\nkind = \"thermal\"\n[run]\nproduction = 1.0\n"
    ))
}

/// Budget residual relative to the largest energy involved.
fn residual(e: &granclust::edmd::Engine, ke0: f64) -> f64 {
    let scale = ke0.max(e.energy_injected()).max(e.energy_dissipated());
    ((e.kinetic_energy() - ke0) - (e.energy_injected() - e.energy_dissipated())).abs() / scale
}

/// ε from 1 − 10⁻⁶ down to 0.3 in a driven cluster (N = 300 in R = 15, f ≈ 0.37): every run
/// either reaches its end with no overlap, no NaN and a closed budget, or stops with the
/// collapse error that names the TC model; with TC every one of them runs.
#[test]
fn restitution_from_almost_elastic_to_collapse() {
    let mut collapsed = vec![];
    for eps in [1.0 - 1e-6, 0.888, 0.5, 0.3] {
        for tc in ["", "tc = 1e-4"] {
            let s = circle(300, 15.0, eps, tc);
            let mut e = engine(&s);
            let ke0 = e.kinetic_energy();
            match e.advance_collisions(3_000_000) {
                Ok(()) => {
                    let r = e.check();
                    assert!(r.ok(1e-9), "eps {eps} {tc}: {r:?}");
                    assert!(residual(&e, ke0) < 1e-9, "eps {eps} {tc}: budget {}", residual(&e, ke0));
                    assert!(e.kinetic_energy().is_finite() && e.kinetic_energy() > 0.0);
                }
                Err(err @ EngineError::Collapse { .. }) => {
                    assert!(tc.is_empty(), "eps {eps}: collapsed despite the TC model: {err}");
                    assert!(err.to_string().contains("collisions.tc"), "{err}");
                    collapsed.push(eps);
                }
                Err(err) => panic!("eps {eps} {tc}: {err}"),
            }
        }
    }
    // Near-elastic disks do not collapse.
    assert!(!collapsed.contains(&(1.0 - 1e-6)) && !collapsed.contains(&0.888), "{collapsed:?}");
}

/// The densest placement the lattice allows, in a circle with the thermal wall and inelastic
/// collisions (TC on, as such a packing needs): placed without overlap and run clean.
#[test]
fn densest_placeable_packing_runs() {
    let container = Container::Circle { radius: 12.0 };
    let n = max_disks(&container, 1.0);
    let s = circle(n, 12.0, 0.888, "tc = 1e-4");
    let mut e = engine(&s);
    assert_eq!(e.len(), n);
    assert!(e.check().ok(0.0), "the lattice placement overlaps");
    e.advance_collisions(500_000).unwrap();
    let r = e.check();
    assert!(r.ok(1e-9), "{r:?}");
    // One more disk does not fit, and says so with the number that does.
    let err = Scene::parse(
        &format!("[container]\nradius = 12.0\n[particles]\nn = {}\n[collisions]\nrestitution = 0.9\n[run]\nproduction = 1.0\n", n + 1),
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains(&format!("at most {n} disks")), "{err}");
}

/// Boxes of a few diameters, filled to what the lattice places: R = d (the smallest the scene
/// allows) leaves a circle of radius d/2 for one centre; R = 2 d and 3 d hold a few disks
/// jammed against the wall. All run, hit the wall, and keep the invariants.
#[test]
fn boxes_of_a_few_diameters() {
    for r in [1.0, 2.0, 3.0] {
        let n = max_disks(&Container::Circle { radius: r }, 1.0);
        let s = circle(n, r, 0.9, "tc = 1e-4");
        let mut e = engine(&s);
        let ke0 = e.kinetic_energy();
        e.advance_to(2000.0).unwrap();
        let c = e.check();
        assert!(c.ok(1e-9), "n {n} R {r}: {c:?}");
        assert!(e.counts().wall_hits > 100, "n {n} R {r}");
        assert!(residual(&e, ke0) < 1e-9);
    }
}

/// LAMMPS stiffness at its bounds: kn = 1e2 and 1e8 are accepted (with a warning for the soft
/// end), 99 and 1.01e8 refused by the scene; a deck that would take more than 1e9 steps is
/// refused before anything is written; n_c = 10 is accepted with a warning, 9.9 refused.
#[test]
fn lammps_stiffness_and_step_limits() {
    let small = [
        "--set",
        "particles.n=50",
        "--set",
        "container.radius=10",
        "--set",
        "run.warmup=0",
        "--set",
        "run.production=1",
    ];
    let dir = tmp("deck-limits");
    for (kn, nc, ok, want) in [
        ("1e2", "50", true, "typical overlaps of 13.3 % of d"),
        ("1e8", "50", true, ""),
        ("1e5", "10", true, "a coarse contact"),
        ("99", "50", false, "scene key `lammps.kn` = 99: must be in [1e2, 1e8]"),
        ("1.01e8", "50", false, "must be in [1e2, 1e8]"),
        ("1e5", "9.9", false, "scene key `lammps.steps_per_contact` = 9.9: must be >= 10"),
    ] {
        let _ = std::fs::remove_dir_all(&dir);
        let o = bin()
            .arg("lammps-deck")
            .args(small)
            .args(["--set", &format!("lammps.kn={kn}"), "--set", &format!("lammps.steps_per_contact={nc}"), "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.success(), ok, "kn {kn} nc {nc}: {e}");
        assert!(e.contains(want), "kn {kn} nc {nc}: {e}");
        assert_eq!(dir.join("in.granclust").exists(), ok);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let o = bin().args(["lammps-deck", "--set", "lammps.kn=1e8", "--out"]).arg(&dir).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("more than the 1000000000 allowed; lower lammps.kn or shorten the run"), "{e}");
    assert!(!dir.exists(), "nothing is written for a refused deck");
}

/// The restitution LAMMPS achieves at both ends of the stiffness range stays within 0.5 % of
/// the target for every n_c the scene accepts (≥ 10), and at kn = 1e2 converges steadily as
/// the step shrinks. (At kn = 1e8 the error, below 0.1 %, is set by where contact begins
/// within a step, not by the step size, so it is not monotone there.)
#[test]
fn lammps_restitution_converges_with_the_time_step() {
    let Ok(lmp) = granclust::lammps::runner::find(None) else {
        assert!(std::env::var_os("GRANCLUST_REQUIRE_LAMMPS").is_none(), "lmp not found");
        return;
    };
    for kn in [1e2, 1e8] {
        let mut errs = vec![];
        for nc in [10.0, 25.0, 100.0] {
            let dir = tmp(&format!("conv-{kn}-{nc}"));
            let got = granclust::lammps::checks::two_disk_restitution(&lmp, &dir, kn, 0.888, nc).unwrap();
            errs.push((got / 0.888 - 1.0).abs());
            let _ = std::fs::remove_dir_all(&dir);
        }
        eprintln!("kn {kn}: relative restitution errors at n_c = 10, 25, 100: {errs:?}");
        assert!(errs.iter().all(|&e| e < 5e-3), "kn {kn}: {errs:?}");
        if kn == 1e2 {
            assert!(errs[0] > errs[1] && errs[1] > errs[2], "kn {kn}: not converging: {errs:?}");
        }
    }
}

/// N = 30 000 in the seed box (83 % of close packing) from the lattice start: before the first
/// event the run warns that the theory's steady core (1 − n_max/n_c ≈ 4·10⁻¹⁵) is finer than
/// f64 positions resolve, with the gap in ulps and the remedy; `summary.json` records the
/// prediction and the gaps measured. The default N = 2761 gets no such warning.
#[test]
fn close_packed_core_below_f64_resolution_is_warned_of() {
    for (n, warned) in [(30_000, true), (2761, false)] {
        let out = tmp("precision");
        let o = bin()
            .args(["run", "--out"])
            .arg(&out)
            .args(["--set", &format!("particles.n={n}"), "--set", "run.warmup=0", "--set", "run.production=2"])
            .args(["--set", "run.snapshots=false"])
            .output()
            .expect("granclust runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let err = String::from_utf8_lossy(&o.stderr);
        let line = err.lines().find(|l| l.contains("predicts a steady core"));
        assert_eq!(line.is_some(), warned, "N = {n}: {err}");
        if let Some(l) = line {
            assert!(l.contains("ulps") && l.contains("collisions.tc") && l.contains("granclust lammps-run"), "{l}");
        }
        let s = granclust::record::Summary::read(&out).expect("summary");
        let p = s.precision.expect("native runs record their precision");
        assert!(p.checks >= 1, "the row at t = 0 is always scanned: {p:?}");
        let predicted = p.predicted_core_gap_ulps.expect("the theory has a core");
        assert_eq!(predicted < p.warn_below_ulps, warned, "{p:?}");
        // From the lattice, the gaps are still wide: no run-time warning yet.
        assert!(p.warning_time.is_none() && p.smallest_first_percentile_gap_ulps > 1e6, "{p:?}");
    }
}
