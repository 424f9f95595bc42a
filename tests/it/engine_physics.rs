//! Engine physics against analytic results, reference equations of state and an independent
//! reference queue (issue 2's test list).

use crate::common::{batch_mean, engine, engine_with, ks_normal, sample, scene};
use approx::assert_relative_eq;
use granclust::edmd::{Calendar, Engine, Executed, QuadTree, ReferenceQueue, TournamentTree};
use granclust::error::EngineError;

/// Elastic disks and an elastic circular wall: kinetic energy is an exact invariant. Over 10⁶
/// collisions it must hold to 1e-9 relative, with no overlap beyond 1e-9 d at any check.
/// `extra` is appended to the scene; the engine is returned for mode-specific checks.
pub fn elastic_circle_run(extra: &str) -> Engine {
    let s = scene(&format!(
        "[container]\nradius = 20.0\n[particles]\nn = 600\n[collisions]\nrestitution = 1.0\n\
         [wall]\nkind = \"elastic\"\n[run]\nproduction = 1.0\n{extra}"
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
    assert!(e.counts().pair_collisions >= 1_000_000);
    e
}

#[test]
fn elastic_circle_conserves_energy_and_never_overlaps() {
    let e = elastic_circle_run("");
    assert!(e.counts().wall_hits > 0 && e.counts().cell_crossings > 0);
}

/// The same in a dense periodic box (φ = 0.7), where minimum images and wrapped cells matter.
#[test]
fn elastic_periodic_dense_conserves_energy_and_momentum() {
    let side = (2000.0 * std::f64::consts::PI / 4.0 / 0.7f64).sqrt();
    let s = scene(&format!(
        "[container]\nkind = \"periodic\"\nside = {side}\n[particles]\nn = 2000\n[collisions]\nrestitution = 1.0\n[run]\nproduction = 1.0\n"
    ));
    let mut e = engine(&s);
    let ke0 = e.kinetic_energy();
    for _ in 0..10 {
        e.advance_collisions(100_000).unwrap();
        let r = e.check();
        assert!(r.ok(1e-9), "{r:?}");
    }
    assert_relative_eq!(e.kinetic_energy(), ke0, max_relative = 1e-9);
    let (_, v) = e.state();
    let p: [f64; 2] = v.iter().fold([0.0, 0.0], |a, u| [a[0] + u[0], a[1] + u[1]]);
    // Initial momentum is removed exactly up to round-off of N Maxwellian draws.
    assert!(p[0].abs() < 1e-9 && p[1].abs() < 1e-9, "{p:?}");
}

/// The engine's calendar (the bucket calendar), the four-way and binary tournament trees and the slow
/// linear-scan reference queue give the identical event sequence (times bit for bit, kinds and particles) on a small inelastic thermal-wall system
/// (`extra` appended to the scene). Returns the events by kind: pair, wall, cell crossing,
/// list rebuild, stale.
pub fn queues_agree(extra: &str) -> [usize; 5] {
    let s = scene(&format!(
        "[container]\nradius = 8.0\n[particles]\nn = 80\n[collisions]\nrestitution = 0.8\n[wall]\nkind = \"thermal\"\n[run]\nseed = 5\nproduction = 1.0\n{extra}"
    ));
    let mut fast = engine_with::<Calendar>(&s);
    let mut binary = engine_with::<TournamentTree>(&s);
    let mut quad = engine_with::<QuadTree>(&s);
    let mut slow = engine_with::<ReferenceQueue>(&s);
    let mut kinds = [0usize; 5];
    for k in 0..100_000 {
        let a = fast.step().unwrap().unwrap();
        let b = slow.step().unwrap().unwrap();
        assert_eq!(a, b, "event {k} differs");
        assert_eq!(binary.step().unwrap().unwrap(), b, "event {k} differs on the binary tree");
        assert_eq!(quad.step().unwrap().unwrap(), b, "event {k} differs on the four-way tree");
        kinds[match a {
            Executed::Pair { .. } => 0,
            Executed::Wall { .. } => 1,
            Executed::Cross { .. } => 2,
            Executed::Rebuild { .. } => 3,
            Executed::Stale { .. } => 4,
        }] += 1;
    }
    kinds
}

#[test]
fn fast_queue_matches_reference_queue_event_for_event() {
    let [pair, wall, cross, rebuild, stale] = queues_agree("");
    assert!(
        [pair, wall, cross, stale].iter().all(|&k| k > 100) && rebuild == 0,
        "every kind exercised: {:?}",
        [pair, wall, cross, rebuild, stale]
    );
}

/// The calendar never misses a collision: at 60 moments of a dense inelastic run with a
/// thermal wall (φ ≈ 0.7, the regime of stale events and cell crossings) and of a dense
/// periodic one, every pair that will touch on its present free flight does so no earlier
/// than one of its two disks' scheduled events (brute force over all pairs, independent of
/// the cells, the partial scans after a crossing and the two-pass pair test), and the
/// invariants hold. `extra` is appended to both scenes; their engines are returned.
pub fn audit_calendar(extra: &str) -> Vec<Engine> {
    let side = (500.0 * std::f64::consts::PI / 4.0 / 0.8f64).sqrt();
    let scenes = [
        format!(
            "[container]\nradius = 13.0\n[particles]\nn = 450\n[collisions]\nrestitution = 0.9\n[wall]\nkind = \"thermal\"\n[run]\nseed = 3\nproduction = 1.0\n{extra}"
        ),
        format!(
            "[container]\nkind = \"periodic\"\nside = {side}\n[particles]\nn = 500\n[collisions]\nrestitution = 1.0\n[run]\nseed = 4\nproduction = 1.0\n{extra}"
        ),
    ];
    let mut engines = vec![];
    for text in &scenes {
        let mut e = engine(&scene(text));
        for k in 0..30 {
            e.advance_collisions(3_000 + 17 * k).unwrap();
            let (missed, worst) = e.missed_pairs(1e-9);
            assert_eq!(missed, 0, "{missed} pairs missed (worst by {worst:e}) at t = {}", e.now());
            let r = e.check();
            assert!(r.ok(1e-9), "{r:?}");
        }
        engines.push(e);
    }
    engines
}

/// Cell mode (both scenes are dense enough for `auto` to take lists; tests/it/neighbour_lists.rs
/// audits those).
#[test]
fn calendar_misses_no_pair_by_brute_force() {
    for e in audit_calendar("[engine]\nneighbours = \"cells\"\n") {
        let c = e.counts();
        assert!(c.stale_events > 1000 && c.cell_crossings > 1000, "{c:?}");
    }
}

/// Compressibility factor Z = pA/(NT) from the collision virial, pA = KE + Σ r_ij·Δp_i /(2τ)
/// (2D virial theorem), T = KE/(N−1) with the total momentum fixed at zero.
/// `extra` is appended to the scene (e.g. an `[engine]` table).
pub fn virial_z(phi: f64, n: usize, warm: u64, measure: u64, extra: &str) -> (f64, f64) {
    let side = (n as f64 * std::f64::consts::PI / 4.0 / phi).sqrt();
    let s = scene(&format!(
        "[container]\nkind = \"periodic\"\nside = {side}\n[particles]\nn = {n}\n[collisions]\nrestitution = 1.0\n[run]\nproduction = 1.0\n{extra}"
    ));
    let mut e = engine(&s);
    e.advance_collisions(warm).unwrap();
    // Ten consecutive blocks give the estimate and its standard error.
    let mut zs = vec![];
    for _ in 0..10 {
        let (w0, t0) = (e.virial_sum(), e.now());
        e.advance_collisions(measure / 10).unwrap();
        let ke = e.kinetic_energy();
        let w = (e.virial_sum() - w0) / (2.0 * (e.now() - t0));
        zs.push((ke + w) / (ke * n as f64 / (n as f64 - 1.0)));
    }
    batch_mean(&zs, 10)
}

/// Henderson, Mol. Phys. 30, 971 (1975): Z = (1 + φ²/8)/(1 − φ)² for hard disks, accurate to
/// a few tenths of a percent in the fluid up to φ ≈ 0.6; required within 1.5 %.
#[test]
fn periodic_pressure_matches_henderson_equation_of_state() {
    for &(phi, n) in &[(0.2, 1000usize), (0.5, 2000)] {
        let henderson = (1.0 + phi * phi / 8.0) / (1.0f64 - phi).powi(2);
        let (z, err) = virial_z(phi, n, 200 * n as u64, 1000 * n as u64, "");
        let rel = z / henderson - 1.0;
        eprintln!("phi = {phi}: Z = {z:.4} ± {err:.4}, Henderson {henderson:.4}, rel {rel:+.4}");
        assert!(rel.abs() < 0.015, "phi = {phi}: Z = {z} vs Henderson {henderson}");
        assert!(err / z < 0.005, "statistical error too large to test 1.5 %");
    }
}

/// ε = 1 with a thermal wall is an equilibrium system at T0: Maxwellian velocities at T0,
/// uniform density (dilute, so wall layering is below the statistical error).
#[test]
fn elastic_disks_with_thermal_wall_equilibrate_at_t0() {
    let (r, n) = (40.0, 100usize);
    let s = scene(&format!(
        "[container]\nradius = {r}\n[particles]\nn = {n}\ntemperature = 0.3\n[collisions]\nrestitution = 1.0\n\
         [wall]\nkind = \"thermal\"\ntemperature = 1.0\n[run]\nseed = 11\nproduction = 1.0\n"
    ));
    let mut e = engine(&s);
    e.advance_to(2000.0).unwrap();
    let rw = r - 0.5;
    let bins = 8;
    let mut temps = vec![];
    let mut counts: Vec<Vec<f64>> = vec![vec![]; bins];
    let mut vx = vec![];
    sample(&mut e, 40.0, 2000, |x, v| {
        temps.push(v.iter().map(|u| 0.5 * (u[0] * u[0] + u[1] * u[1])).sum::<f64>() / n as f64);
        let mut c = vec![0.0; bins];
        for p in x {
            // Equal-area annuli of the disk open to centres.
            let k = (((p[0] * p[0] + p[1] * p[1]) / (rw * rw)) * bins as f64) as usize;
            c[k.min(bins - 1)] += 1.0;
        }
        for k in 0..bins {
            counts[k].push(c[k]);
        }
        vx.extend(v.iter().map(|u| u[0]));
    });
    let (t, terr) = batch_mean(&temps, 20);
    assert!(approx::abs_diff_eq!(t, 1.0, epsilon = 0.02), "T = {t} ± {terr}");
    let mut chi2 = 0.0;
    for c in &counts {
        let (m, err) = batch_mean(c, 20);
        chi2 += ((m - n as f64 / bins as f64) / err).powi(2);
    }
    // χ² with 8 degrees of freedom: P(χ² > 26.1) = 0.001.
    assert!(chi2 < 26.1, "density not uniform: chi2 = {chi2}");
    // KS on one velocity component, 2×10⁵ samples 40 time units apart (several collision and
    // wall times, so nearly independent). 1.95/√n is the 0.1 % critical value.
    let crit = 1.95 / (vx.len() as f64).sqrt();
    let d = ks_normal(&mut vx.clone(), 1.0);
    assert!(d < crit, "KS D = {d} >= {crit}");
    // The same test rejects a 5 % wrong temperature: it has the power to fail.
    assert!(ks_normal(&mut vx, 1.05f64.sqrt()) > crit);
}

/// The seed system (ε = 0.888, thermal wall) at small N reaches a steady state with a denser,
/// colder centre. Here Λ ≈ 900 and f ≈ 0.09 (docs/physics.md §3), a weak cluster: the centre must
/// be at least 1.5 times denser than the outer quarter and under 0.6 of its temperature, and
/// the kinetic energy of the two halves of the sampling window must agree (stationarity).
#[test]
fn seed_scene_forms_a_dense_cold_centre() {
    let (r, n) = (30.0, 300usize);
    let s = scene(&format!(
        "[container]\nradius = {r}\n[particles]\nn = {n}\n[collisions]\nrestitution = 0.888\n[wall]\nkind = \"thermal\"\n[run]\nproduction = 1.0\n"
    ));
    let mut e = engine(&s);
    e.advance_to(1000.0).unwrap();
    let (mut inner, mut outer, mut t_in, mut n_in, mut t_out, mut n_out) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut kes = vec![];
    sample(&mut e, 5.0, 400, |x, v| {
        kes.push(v.iter().map(|u| 0.5 * (u[0] * u[0] + u[1] * u[1])).sum::<f64>());
        for (p, u) in x.iter().zip(v) {
            let rr = p[0].hypot(p[1]) / r;
            let ke = 0.5 * (u[0] * u[0] + u[1] * u[1]);
            if rr < 0.25 {
                inner += 1.0;
                t_in += ke;
                n_in += 1.0;
            } else if rr > 0.75 {
                outer += 1.0;
                t_out += ke;
                n_out += 1.0;
            }
        }
    });
    // Densities per unit area: inner disk area 0.0625 πR², outer annulus (1 − 0.5625) πR².
    let ratio = (inner / 0.0625) / (outer / 0.4375);
    let (ti, to) = (t_in / n_in, t_out / n_out);
    eprintln!("density ratio centre/edge = {ratio:.1}, T centre = {ti:.3}, T edge = {to:.3}");
    assert!(ratio > 1.5, "centre/edge density ratio {ratio}");
    assert!(ti < 0.6 * to, "T centre {ti} vs edge {to}");
    let (a, ea) = batch_mean(&kes[..200], 10);
    let (b, eb) = batch_mean(&kes[200..], 10);
    assert!((a - b).abs() < 4.0 * (ea * ea + eb * eb).sqrt(), "KE drifts: {a} ± {ea} then {b} ± {eb}");
    let r = e.check();
    assert!(r.ok(1e-9), "{r:?}");
}

/// Energy budget closes to round-off: KE(t) − KE(0) = injected by the wall − dissipated.
#[test]
fn energy_budget_closes_with_thermal_wall_and_dissipation() {
    let s = scene(
        "[container]\nradius = 25.0\n[particles]\nn = 400\n[collisions]\nrestitution = 0.7\n[wall]\nkind = \"thermal\"\n[run]\nproduction = 1.0\n",
    );
    let mut e = engine(&s);
    let ke0 = e.kinetic_energy();
    e.advance_to(3000.0).unwrap();
    let lhs = e.kinetic_energy() - ke0;
    let rhs = e.energy_injected() - e.energy_dissipated();
    let scale = e.energy_injected().max(ke0);
    assert!(
        e.energy_dissipated() > 10.0 * ke0,
        "the test must exercise dissipation: {} vs KE {ke0}",
        e.energy_dissipated()
    );
    assert!(((lhs - rhs) / scale).abs() < 1e-11, "budget residual {:e}", (lhs - rhs) / scale);
}

/// Inelastic collapse in a freely cooling dense gas at ε = 0.3 is detected and reported with the
/// remedy; with the TC model on the same run goes through.
#[test]
fn inelastic_collapse_is_detected_and_tc_model_cures_it() {
    let text = |tc: &str| {
        format!(
            "[container]\nkind = \"periodic\"\nside = 30.0\n[particles]\nn = 400\n[collisions]\nrestitution = 0.3\n{tc}\n[run]\nproduction = 1.0\n"
        )
    };
    let mut e = engine(&scene(&text("")));
    let err = e.advance_collisions(20_000_000).unwrap_err();
    assert!(matches!(err, EngineError::Collapse { .. }), "{err}");
    assert!(err.to_string().contains("collisions.tc"));
    let mut e = engine(&scene(&text("tc = 1e-3")));
    e.advance_collisions(2_000_000).unwrap();
    assert!(e.tc_elastic_collisions() > 0);
    let r = e.check();
    assert!(r.ok(1e-9), "{r:?}");
}

/// Dense start: 0.85 of the triangular-lattice capacity, in the circle and in the periodic box,
/// places without overlap and runs without overlap (elastic, so nothing collapses).
#[test]
fn dense_placement_at_085_of_close_packing_runs_clean() {
    use granclust::edmd::placement::max_disks;
    use granclust::scene::Container;
    for (container, key) in [
        (Container::Circle { radius: 15.0 }, "radius = 15.0"),
        (Container::Periodic { side: 30.0 }, "kind = \"periodic\"\nside = 30.0"),
    ] {
        let n = (0.85 * max_disks(&container, 1.0) as f64) as usize;
        let wall = if key.contains("periodic") { "" } else { "[wall]\nkind = \"elastic\"\n" };
        let s = scene(&format!(
            "[container]\n{key}\n[particles]\nn = {n}\n[collisions]\nrestitution = 1.0\n{wall}[run]\nproduction = 1.0\n"
        ));
        let mut e = engine(&s);
        assert!(e.check().ok(0.0));
        e.advance_collisions(200_000).unwrap();
        let r = e.check();
        assert!(r.ok(1e-9), "{container:?}: {r:?}");
    }
}

/// The extremes of size: N = 1 and N = 2 in a small circle, N = 20 in a circle of radius 10⁴
/// (cell grid capped, cells then wider than d), ε = 1 − 10⁻⁶: no hang, no NaN, budget closes.
#[test]
fn tiny_and_huge_systems_run() {
    for (n, r, eps) in [(1usize, 3.0, 0.9), (2, 3.0, 0.9), (20, 1e4, 1.0 - 1e-6)] {
        let s = scene(&format!(
            "[container]\nradius = {r}\n[particles]\nn = {n}\n[collisions]\nrestitution = {eps}\n[wall]\nkind = \"thermal\"\n[run]\nproduction = 1.0\n"
        ));
        let mut e = engine(&s);
        let ke0 = e.kinetic_energy();
        e.advance_to(if r > 100.0 { 2e5 } else { 1e4 }).unwrap();
        let r = e.check();
        assert!(r.ok(1e-9), "n = {n}: {r:?}");
        assert!(e.counts().wall_hits > 0, "n = {n}: the wall was never reached");
        let residual = (e.kinetic_energy() - ke0) - (e.energy_injected() - e.energy_dissipated());
        assert!(residual.abs() < 1e-9 * e.energy_injected().max(1.0), "n = {n}: residual {residual}");
    }
}
