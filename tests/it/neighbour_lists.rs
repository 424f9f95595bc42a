//! The engine on Verlet neighbour lists (`engine.neighbours = "lists"`): the same checks as
//! on cells (no missed pair by brute force, energy and overlaps, the reference queue, the
//! Henderson equation of state) and the same physics as cells where both run.

use crate::common::{engine, engine_with, scene};
use crate::engine_physics::virial_z;
use granclust::edmd::{Executed, ReferenceQueue, TournamentTree};

const LISTS: &str = "[engine]\nneighbours = \"lists\"\n";

/// At 60 moments of a dense inelastic run with a thermal wall and of a dense periodic one,
/// no pair that will touch on its present free flight does so before both its disks'
/// scheduled events (brute force over all pairs); lists were rebuilt and cells never crossed.
#[test]
fn lists_miss_no_pair_by_brute_force() {
    let side = (500.0 * std::f64::consts::PI / 4.0 / 0.8f64).sqrt();
    let scenes = [
        format!(
            "[container]\nradius = 13.0\n[particles]\nn = 450\n[collisions]\nrestitution = 0.9\n[wall]\nkind = \"thermal\"\n[run]\nseed = 3\nproduction = 1.0\n{LISTS}"
        ),
        format!(
            "[container]\nkind = \"periodic\"\nside = {side}\n[particles]\nn = 500\n[collisions]\nrestitution = 1.0\n[run]\nseed = 4\nproduction = 1.0\n{LISTS}"
        ),
    ];
    for text in &scenes {
        let mut e = engine(&scene(text));
        assert!(e.uses_lists());
        for k in 0..30 {
            e.advance_collisions(3_000 + 17 * k).unwrap();
            let (missed, worst) = e.missed_pairs(1e-9);
            assert_eq!(missed, 0, "{missed} pairs missed (worst by {worst:e}) at t = {}", e.now());
            let r = e.check();
            assert!(r.ok(1e-9), "{r:?}");
        }
        assert!(e.list_rebuilds() > 50 && e.counts().stale_events > 1000, "{:?} {}", e.counts(), e.list_rebuilds());
        assert_eq!(e.counts().cell_crossings, 0);
    }
}

/// Elastic disks in an elastic circle: energy exact to 1e-9 over 10⁶ collisions, no overlap,
/// every disk within δ of its build centre, wall hits happen.
#[test]
fn lists_conserve_energy_and_never_overlap() {
    let s = scene(&format!(
        "[container]\nradius = 20.0\n[particles]\nn = 600\n[collisions]\nrestitution = 1.0\n[wall]\nkind = \"elastic\"\n[run]\nproduction = 1.0\n{LISTS}"
    ));
    let mut e = engine(&s);
    let ke0 = e.kinetic_energy();
    for _ in 0..20 {
        e.advance_collisions(50_000).unwrap();
        let r = e.check();
        assert!(r.ok(1e-9), "{r:?}");
        let rel = (e.kinetic_energy() / ke0 - 1.0).abs();
        assert!(rel < 1e-9, "energy drift {rel:e} after {} collisions", e.counts().pair_collisions);
    }
    assert!(e.counts().wall_hits > 0 && e.list_rebuilds() > 0);
}

/// The tournament tree and the linear-scan reference queue give the identical event sequence
/// in list mode (times bit for bit), every kind of event exercised.
#[test]
fn lists_match_reference_queue_event_for_event() {
    let s = scene(&format!(
        "[container]\nradius = 8.0\n[particles]\nn = 80\n[collisions]\nrestitution = 0.8\n[wall]\nkind = \"thermal\"\n[run]\nseed = 5\nproduction = 1.0\n{LISTS}"
    ));
    let mut fast = engine_with::<TournamentTree>(&s);
    let mut slow = engine_with::<ReferenceQueue>(&s);
    let mut kinds = [0usize; 4];
    for k in 0..100_000 {
        let a = fast.step().unwrap().unwrap();
        assert_eq!(a, slow.step().unwrap().unwrap(), "event {k} differs");
        kinds[match a {
            Executed::Pair { .. } => 0,
            Executed::Wall { .. } => 1,
            Executed::Rebuild { .. } => 2,
            Executed::Stale { .. } => 3,
            Executed::Cross { .. } => panic!("a cell crossing in list mode"),
        }] += 1;
    }
    assert!(kinds.iter().all(|&k| k > 100), "every kind exercised: {kinds:?}");
}

/// Henderson, Mol. Phys. 30, 971 (1975) at φ = 0.5 within 1.5 % (as on cells), and at
/// φ = 0.75, beyond Henderson's range, lists and cells give the same Z within 3 combined
/// standard errors: the same physics.
#[test]
fn lists_pressure_matches_henderson_and_cells() {
    let phi = 0.5;
    let henderson = (1.0 + phi * phi / 8.0) / (1.0f64 - phi).powi(2);
    let (z, err) = virial_z(phi, 2000, 400_000, 2_000_000, LISTS);
    assert!((z / henderson - 1.0).abs() < 0.015, "Z = {z} ± {err} vs Henderson {henderson}");
    let (zl, el) = virial_z(0.75, 2000, 400_000, 2_000_000, LISTS);
    let (zc, ec) = virial_z(0.75, 2000, 400_000, 2_000_000, "");
    let sigma = el.hypot(ec);
    eprintln!("phi = 0.75: Z lists {zl:.4} ± {el:.4}, cells {zc:.4} ± {ec:.4}");
    assert!((zl - zc).abs() < 3.0 * sigma && sigma / zc < 0.01, "lists {zl} ± {el} vs cells {zc} ± {ec}");
}

/// A periodic box too narrow for three list cells is refused with the key, the value and
/// what is allowed.
#[test]
fn lists_refuse_a_box_too_small_and_a_shell_too_wide() {
    let err = granclust::scene::Scene::parse(
        &format!("[container]\nkind = \"periodic\"\nside = 4.0\n[particles]\nn = 4\n[collisions]\nrestitution = 1.0\n[run]\nproduction = 1.0\n{LISTS}"),
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("container.side") && err.contains("4.5"), "{err}");
    let err = granclust::scene::Scene::parse(
        &format!("[container]\nradius = 10.0\n[particles]\nn = 4\n[collisions]\nrestitution = 1.0\n[run]\nproduction = 1.0\n{LISTS}shell = 0.3\n"),
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("engine.shell") && err.contains("0.3") && err.contains("(0, 0.25]"), "{err}");
}
