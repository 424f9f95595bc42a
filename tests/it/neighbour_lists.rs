//! The engine on Verlet neighbour lists (`engine.neighbours = "lists"`): the same checks as
//! on cells (no missed pair by brute force, energy and overlaps, the reference queue, the
//! Henderson equation of state) and the same physics as cells where both run.

use crate::engine_physics::{audit_calendar, elastic_circle_run, queues_agree, virial_z};

const LISTS: &str = "[engine]\nneighbours = \"lists\"\n";
const LISTS_NARROW: &str = "[engine]\nneighbours = \"lists\"\nshell = 0.1\n";

/// The calendar audit of the cells mode (`engine_physics::audit_calendar`: no pair missed
/// by brute force, the invariants, every disk within δ of its build centre) on lists, at the
/// default shell and at a narrow one (δ = 0.1, where disks leave their shells ~10 times as
/// often, so that many rebuilds are audited); lists were rebuilt and cells never crossed.
#[test]
fn lists_miss_no_pair_by_brute_force() {
    for (lists, rebuilds) in [(LISTS, 1), (LISTS_NARROW, 50)] {
        for e in audit_calendar(lists) {
            assert!(e.uses_lists());
            assert!(
                e.list_rebuilds() >= rebuilds && e.counts().stale_events > 1000,
                "{lists:?}: {:?} {}",
                e.counts(),
                e.list_rebuilds()
            );
            assert_eq!(e.counts().cell_crossings, 0);
        }
    }
}

/// Elastic disks in an elastic circle on lists: energy exact to 1e-9 over 10⁶ collisions, no
/// overlap, every disk within δ of its build centre, wall hits and rebuilds happen.
#[test]
fn lists_conserve_energy_and_never_overlap() {
    let e = elastic_circle_run(LISTS);
    assert!(e.counts().wall_hits > 0 && e.list_rebuilds() > 0);
}

/// The tournament tree and the linear-scan reference queue give the identical event sequence
/// in list mode (times bit for bit), every kind of event exercised, no cell crossing.
#[test]
fn lists_match_reference_queue_event_for_event() {
    let [pair, wall, cross, rebuild, stale] = queues_agree(LISTS);
    assert!(
        [pair, wall, rebuild, stale].iter().all(|&k| k > 100) && cross == 0,
        "every kind exercised: {:?}",
        [pair, wall, cross, rebuild, stale]
    );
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
    // Three cells of d + 2δ = 1.7 d (the default δ = 0.35).
    assert!(err.contains("container.side") && err.contains("5.1"), "{err}");
    let err = granclust::scene::Scene::parse(
        &format!("[container]\nradius = 10.0\n[particles]\nn = 4\n[collisions]\nrestitution = 1.0\n[run]\nproduction = 1.0\n{LISTS}shell = 0.5\n"),
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("engine.shell") && err.contains("0.5") && err.contains("(0, 0.45]"), "{err}");
}
