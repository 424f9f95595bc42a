//! What each engine that can run an N would cost: the native engine (plain, and with the
//! smallest calibrated t_c of the TC model where the plain one cannot run) and LAMMPS on a
//! number of ranks, each with its feasibility, production, wall-clock time and model error.

use super::{
    Calibration, LAMMPS_MEMORY_BASE, LAMMPS_MEMORY_PER_ATOM, Lookup, NATIVE_MEMORY_BASE, NATIVE_MEMORY_PER_DISK,
    PlanOptions, Prediction, Target, finish, loglog,
};
use crate::observe::analysis::{N_MAX_MIN_T_OVER_TAU, SIGMA_MIN_T_OVER_TAU};
use crate::record::EngineKind;
use crate::record::calibration;
use crate::run::precision::{WARN_GAP_ULPS, predicted_core};
use crate::scene::Scene;

/// The statistics side of a prediction: τ and the production and error of the target.
pub(super) struct Statistics {
    pub(super) tau: Lookup,
    pub(super) production: f64,
    pub(super) error: Option<f64>,
    pub(super) notes: Vec<String>,
}

pub(super) fn fmt_lookup(what: &str, l: &Lookup, n: usize) -> Option<String> {
    if l.extrapolated {
        Some(format!("{what} extrapolated from the measurement at N = {} to N = {n}", l.from.0))
    } else {
        None
    }
}

/// Production the target needs at N, with a statistical budget `budget` (relative) when the
/// target is an error; `None` when no relaxation time was measured.
pub(super) fn statistics(cal: &Calibration, n: usize, target: Target, budget: f64) -> Option<Statistics> {
    let tau_pts: Vec<(usize, f64)> = cal.relaxation.iter().map(|p| (p.n, p.relaxation_time)).collect();
    let tau = loglog(&tau_pts, n)?;
    let mut notes: Vec<String> = fmt_lookup("h/k", &tau, n).into_iter().collect();
    // Error coefficient c = e √(T/τ) of each measured run (see the module docs).
    let coefficient = |e: fn(&calibration::RelaxationPoint) -> f64| {
        let pts: Vec<(usize, f64)> =
            cal.relaxation.iter().map(|p| (p.n, e(p) * (p.production / p.relaxation_time).sqrt())).collect();
        loglog(&pts, n)
    };
    let (production, error) = match target {
        Target::Production(t) => (t, None),
        Target::Sigma(_) | Target::NMax(_) => {
            let (c, min_over_tau, what) = match target {
                Target::Sigma(_) => (coefficient(|p| p.sigma_relative_error)?, SIGMA_MIN_T_OVER_TAU, "σ's error law"),
                _ => (coefficient(|p| p.n_max_relative_error)?, N_MAX_MIN_T_OVER_TAU, "n_max's error law"),
            };
            notes.extend(fmt_lookup(what, &c, n));
            let by_error = tau.value * (c.value / budget).powi(2);
            let floor = min_over_tau * tau.value;
            if floor > by_error {
                notes.push(format!(
                    "production set by the reliability rule T ≥ {min_over_tau} h/k (the error law alone asks {by_error:.0})"
                ));
            }
            let t = by_error.max(floor);
            (t, Some(c.value * (tau.value / t).sqrt()))
        }
    };
    Some(Statistics { tau, production, error, notes })
}

/// The scene at another N.
pub(super) fn at_n(scene: &Scene, n: usize) -> Scene {
    let mut s = scene.clone();
    s.particles.n = n;
    s
}

/// Native collisions per time unit and seconds per time unit at N and t_c.
pub(super) fn native_cost(
    cal: &Calibration,
    scene: &Scene,
    n: usize,
    tc: f64,
    notes: &mut Vec<String>,
) -> Option<(f64, f64)> {
    let pts: Vec<&calibration::NativePoint> = cal.native.iter().filter(|p| p.tc == tc).collect();
    let rate_pts: Vec<(usize, f64)> = pts.iter().map(|p| (p.n, p.collisions_per_time_unit)).collect();
    let mut rate = loglog(&rate_pts, n)?;
    let largest = rate_pts.iter().map(|p| p.0).max()?;
    if n > largest && tc == 0.0 {
        // The close-packed core's rate law (module docs): scale by (u0(N)/u0(N_last))^(-1/2).
        if let (Some(a), Some(b)) = (predicted_core(&at_n(scene, largest)), predicted_core(&at_n(scene, n))) {
            rate.value *= (b.one_minus_n_max_over_nc / a.one_minus_n_max_over_nc).powf(-0.5);
            notes.push(format!(
                "collisions per time unit extrapolated from N = {largest} by the core law ∝ (1 − n_max/n_c)^(−1/2)"
            ));
        } else {
            notes.extend(fmt_lookup("collisions per time unit", &rate, n));
        }
    } else if let Some((other, shape)) = (n > largest).then(|| longer_tc_curve(cal, tc, largest, n)).flatten() {
        // Another t_c measured out to N: this t_c's last rate carried along that curve's shape,
        // rate(N) = rate(N_last) · rate′(N)/rate′(N_last) (the collision rate's growth towards
        // close packing is the core's; t_c changes its level).
        rate.value *= shape;
        notes.push(format!(
            "collisions per time unit extrapolated from N = {largest} along the measured t_c = {other:e} curve (× {shape:.3})"
        ));
    } else if n > largest && rate_pts.len() >= 2 {
        // With the TC model there is no core law to follow (the core stays below close
        // packing): the local power law N^p of the two largest measurements, where p > 0 (the
        // rate grew like N^2.9 from 15 000 to 20 000); a falling rate is carried flat.
        let mut by_n = rate_pts.clone();
        by_n.sort_unstable_by_key(|p| p.0);
        let ((n0, r0), (n1, r1)) = (by_n[by_n.len() - 2], by_n[by_n.len() - 1]);
        let p = (r1 / r0).ln() / (n1 as f64 / n0 as f64).ln();
        if p.is_finite() && p > 0.0 {
            rate.value = r1 * (n as f64 / n1 as f64).powf(p);
            notes.push(format!(
                "collisions per time unit extrapolated from N = {n0} and {n1} by their power law ∝ N^{p:.2}"
            ));
        } else {
            notes.extend(fmt_lookup("collisions per time unit", &rate, n));
        }
    } else {
        notes.extend(fmt_lookup("collisions per time unit", &rate, n));
    }
    let timed: Vec<(usize, f64)> = pts.iter().filter_map(|p| p.wall_seconds_per_time_unit.map(|s| (p.n, s))).collect();
    let direct = loglog(&timed, n)?;
    let seconds = if !direct.extrapolated {
        direct.value
    } else {
        // Beyond the timed N: the collisions per second of the nearest timed point.
        let cps: Vec<(usize, f64)> = pts
            .iter()
            .filter_map(|p| p.wall_seconds_per_time_unit.map(|s| (p.n, p.collisions_per_time_unit / s)))
            .collect();
        let c = loglog(&cps, n)?;
        notes.push(format!(
            "seconds per time unit from the collisions per second measured at N = {} ({:.3e})",
            c.from.0, c.value
        ));
        rate.value / c.value
    };
    Some((rate.value, seconds))
}

/// For a TC t_c measured only up to `largest` < N: the TC curve measured furthest (to at least
/// N) at another t_c, and its rate ratio rate′(N)/rate′(largest), both interpolated in log-log.
fn longer_tc_curve(cal: &Calibration, tc: f64, largest: usize, n: usize) -> Option<(f64, f64)> {
    if tc <= 0.0 {
        return None;
    }
    let mut others: Vec<f64> = cal.native.iter().map(|p| p.tc).filter(|&t| t > 0.0 && t != tc).collect();
    others.sort_by(f64::total_cmp);
    others.dedup();
    others
        .into_iter()
        .filter_map(|t| {
            let pts: Vec<(usize, f64)> =
                cal.native.iter().filter(|p| p.tc == t).map(|p| (p.n, p.collisions_per_time_unit)).collect();
            let top = pts.iter().map(|p| p.0).max()?;
            let lo = pts.iter().map(|p| p.0).min()?;
            if top < n || lo > largest {
                return None;
            }
            let (a, b) = (loglog(&pts, largest)?, loglog(&pts, n)?);
            Some((top, t, b.value / a.value))
        })
        .max_by_key(|c| c.0)
        .map(|(_, t, shape)| (t, shape))
}

pub(super) fn native(scene: &Scene, n: usize, o: &PlanOptions) -> Prediction {
    native_with_model_error(scene, n, o, 0.0)
}

/// The native candidate with a systematic relative error on the target's quantity (0 for the
/// exact hard-disk dynamics; the TC model's measured accuracy cost with TC).
pub(super) fn native_with_model_error(scene: &Scene, n: usize, o: &PlanOptions, model: f64) -> Prediction {
    let tc = scene.collisions.tc.unwrap_or(0.0);
    let memory = NATIVE_MEMORY_BASE + NATIVE_MEMORY_PER_DISK * n as f64;
    let mut p = Prediction::new(n, EngineKind::Native, 1, tc, scene.run.warmup, memory, Some(model));
    let cal = &o.calibration;
    if let Some(core) = predicted_core(&at_n(scene, n)).filter(|c| c.gap_ulps < WARN_GAP_ULPS) {
        p.feasible = false;
        p.block(format!(
            "the Grossman core's gap is {:.3e} d, {:.3} ulps of f64 positions (< {WARN_GAP_ULPS:.0}): enable collisions.tc",
            core.gap_over_d, core.gap_ulps
        ));
    }
    match native_cost(cal, scene, n, tc, &mut p.notes) {
        Some((rate, s)) => {
            p.collisions_per_time_unit = Some(rate);
            p.wall_seconds_per_time_unit = Some(s);
        }
        None => {
            p.feasible = false;
            p.block(format!("no native cost measured at t_c = {tc}: run `granclust plan --calibrate` with this scene"));
        }
    }
    finish(&mut p, cal, o.target, model);
    rule_on_collapse(&mut p, cal);
    p
}

/// The chance of an inelastic collapse the planner accepts in one native run.
pub const COLLAPSE_RISK: f64 = 0.1;

/// Rules the native candidate out where a run of its length is likely to collapse.
///
/// A measured collapse at N′ ≤ N (same t_c) after time t from the lattice bounds the mean
/// time to collapse at N from above (the core is denser at larger N: 17 355 time units at
/// N = 8000, 4732 at 10 000, 1089 at 12 000), so the earliest such t is taken as that mean.
/// With collapse a Poisson event of that mean (one observed waiting time is the maximum-
/// likelihood estimate of an exponential's mean), a run of length L = warm-up + production
/// collapses with probability 1 − exp(−L/t); above [`COLLAPSE_RISK`] the candidate cannot
/// run. A run whose production is unknown is ruled out by any collapse at or below N.
pub(super) fn rule_on_collapse(p: &mut Prediction, cal: &Calibration) {
    let earliest = cal.collapse.iter().filter(|c| c.tc == p.tc && c.n <= p.n).min_by(|a, b| a.time.total_cmp(&b.time));
    let Some(c) = earliest else { return };
    let length = p.production.map(|t| p.warmup + t);
    let risk = length.map_or(1.0, |l| -(-l / c.time).exp_m1());
    let model = if p.tc == 0.0 { "no TC model".to_string() } else { format!("t_c = {:e}", p.tc) };
    let what = match length {
        Some(l) => format!(
            "inelastic collapse at N = {} after {} time units from the lattice ({model}): a run of {} collapses with probability {:.1} %",
            c.n,
            c.time,
            if l >= 10.0 { format!("{l:.0}") } else { format!("{}", (l * 1e3).round() / 1e3) },
            100.0 * risk
        ),
        None => format!("inelastic collapse at N = {} after {} time units from the lattice ({model})", c.n, c.time),
    };
    if risk <= COLLAPSE_RISK {
        p.notes.push(format!("{what} (allowed: {:.0} %)", 100.0 * COLLAPSE_RISK));
        return;
    }
    let remedy = if p.tc == 0.0 { "enable collisions.tc" } else { "raise collisions.tc" };
    // The collapse is the first reason: it rules the run out whatever else is missing.
    p.block_first(format!("{what} (allowed: {:.0} %): {remedy}", 100.0 * COLLAPSE_RISK));
}

/// For a scene without the TC model: the native engine with the smallest t_c the calibration
/// measured that runs at N (the TC model of Luding & McNamara, Granular Matter 1, 113 (1998), caps the
/// collision rate of the close-packed core). Its cost is predicted like the plain engine's.
/// Its accuracy cost (the share of elastic collisions changes the core) is the calibration's
/// measured difference from the plain engine, bounded as |d| + 2σ_d and treated as a model
/// error; where it is not measured, the candidate never counts as meeting an accuracy target
/// and is chosen only when nothing else meets it.
pub(super) fn native_with_tc(scene: &Scene, n: usize, o: &PlanOptions) -> Option<Prediction> {
    if scene.collisions.tc.is_some() {
        return None;
    }
    // Only where the plain engine cannot run: below that, TC only changes the physics.
    if native(scene, n, o).feasible {
        return None;
    }
    // The smallest calibrated t_c that runs at N: the least elastic, so the least changed,
    // physics (a smaller t_c that collapsed at or below N is passed over); when none runs, the
    // smallest, with its blocker.
    let mut tcs: Vec<f64> = o.calibration.native.iter().map(|p| p.tc).filter(|&t| t > 0.0).collect();
    tcs.sort_by(f64::total_cmp);
    tcs.dedup();
    let at = |tc: f64| {
        let mut with = scene.clone();
        with.collisions.tc = Some(tc);
        native(&with, n, o)
    };
    let mut p = tcs.iter().map(|&tc| at(tc)).find(|p| p.feasible).or_else(|| tcs.first().map(|&tc| at(tc)))?;
    let tc = p.tc;
    p.model_error_relative = None;
    let Some(q) = o.target.quantity() else { return Some(p) };
    // The bias law in the elastic fraction, where the calibration counted the fraction at
    // this t_c at N or above (the fraction grows with N: the cautious value) and it lies in
    // the law's measured range.
    let law = o.calibration.tc_bias.iter().find(|l| l.quantity == q);
    let fraction = o
        .calibration
        .native
        .iter()
        .filter(|pt| pt.tc == tc && pt.n >= n)
        .filter_map(|pt| pt.elastic_fraction.map(|x| (pt.n, x)))
        .min_by_key(|&(m, _)| m);
    if let (Some(l), Some((at, x))) = (law, fraction)
        && x <= l.elastic_fraction_max
    {
        let bound = l.bound(x);
        let mut with = scene.clone();
        with.collisions.tc = Some(tc);
        p = native_with_model_error(&with, n, o, bound);
        p.notes.push(format!(
                "the TC model's bias on {q}: {:.2} % ((|{:+.3}| + 2 × {:.3}) × {:.2} % elastic collisions at N = {at}; the law measured at N = {} up to {:.1} % elastic)",
                100.0 * bound,
                l.slope_per_elastic_fraction,
                l.slope_error,
                100.0 * x,
                l.n,
                100.0 * l.elastic_fraction_max
            ));
        return Some(p);
    }
    // The measured accuracy cost at this t_c and quantity, taken from the smallest measured N
    // at or above N: the core gets denser and the share of elastic collisions grows with N
    // (6.7 % at N = 8000, 9.4 % at 10 000, docs/validation/close-packed.md), so a cost measured at a
    // larger N is the cautious bound, and none is carried to an N beyond the measured ones.
    let pts: Vec<&calibration::TcAccuracyPoint> =
        o.calibration.tc_accuracy.iter().filter(|a| a.tc == tc && a.quantity == q).collect();
    match pts.iter().filter(|a| a.n >= n).min_by_key(|a| a.n) {
        None => {
            p.meets_target = false;
            match pts.iter().max_by_key(|a| a.n) {
                // Beyond the measured N the cost is at least the largest N's bound: it is the
                // model error the candidate is ranked by when nothing meets the target.
                Some(a) => {
                    let bound = a.bound();
                    p.model_error_relative = Some(bound);
                    p.block(format!(
                        "the TC model's accuracy cost on {q} at t_c = {tc:e} is measured only up to N = {}: at least its bound there, {:.2} %",
                        a.n,
                        100.0 * bound
                    ));
                }
                None => p.block(format!("the TC model's accuracy cost on {q} at t_c = {tc:e} is not measured")),
            }
        }
        Some(a) => {
            let bound = a.bound();
            let mut with = scene.clone();
            with.collisions.tc = Some(tc);
            p = native_with_model_error(&with, n, o, bound);
            p.notes.push(format!(
                "the TC model's accuracy cost on {q}: {:.2} % (|{:+.2} %| + 2 × {:.2} %, measured at N = {}{})",
                100.0 * bound,
                100.0 * a.relative_difference,
                100.0 * a.relative_error,
                a.n,
                if a.n == n { String::new() } else { format!(", the bound for N = {n}") }
            ));
        }
    }
    Some(p)
}

pub(super) fn lammps(scene: &Scene, n: usize, ranks: u32, o: &PlanOptions, model: Option<f64>) -> Prediction {
    let l = &scene.lammps;
    let pt = &scene.particles;
    let temperature = match scene.wall {
        Some(crate::scene::Wall::Thermal { temperature }) => temperature,
        _ => 1.0,
    };
    let dt = crate::lammps::params::contact(
        l.kn,
        scene.collisions.restitution,
        pt.mass,
        pt.diameter,
        temperature,
        l.steps_per_contact,
    )
    .dt;
    let memory = ranks as f64 * LAMMPS_MEMORY_BASE + LAMMPS_MEMORY_PER_ATOM * n as f64;
    let mut p = Prediction::new(n, EngineKind::Lammps, ranks, 0.0, scene.run.warmup, memory, model);
    let cal = &o.calibration;
    let measured_ranks = cal.lammps.iter().map(|q| q.ranks).filter(|&r| r <= ranks).max();
    let Some(r) = measured_ranks else {
        p.feasible = false;
        p.block("no LAMMPS cost measured: run `granclust plan --calibrate --lammps`".into());
        finish(&mut p, cal, o.target, 0.0);
        return p;
    };
    let same_deck: Vec<(usize, f64)> = cal
        .lammps
        .iter()
        .filter(|q| q.ranks == r && q.kn == l.kn && q.steps_per_contact == l.steps_per_contact)
        .map(|q| (q.n, q.ns_per_atom_step))
        .collect();
    let pts = if same_deck.is_empty() {
        p.notes.push(format!(
            "no LAMMPS cost measured at kn = {:e}, n_c = {}: ns per atom-step of the other decks (it depends little on kn)",
            l.kn, l.steps_per_contact
        ));
        cal.lammps.iter().filter(|q| q.ranks == r).map(|q| (q.n, q.ns_per_atom_step)).collect()
    } else {
        same_deck
    };
    let ns = loglog(&pts, n).expect("points of a measured rank count");
    p.notes.extend(fmt_lookup("ns per atom-step", &ns, n));
    // Ranks beyond the measured: the core-ns per atom-step of the largest measured count.
    let ns_wall = ns.value * r as f64 / ranks as f64;
    if r < ranks {
        p.notes.push(format!("{ranks} ranks not measured: assumes the parallel efficiency measured at {r}"));
    }
    p.wall_seconds_per_time_unit = Some(ns_wall * 1e-9 * n as f64 / dt);
    if let (Some(m), Some(q)) = (model, o.target.quantity()) {
        p.notes.push(format!(
            "model error on {q}: {:.2} % (derived from data/tradeoff.csv at kn = {:e})",
            100.0 * m,
            l.kn
        ));
    }
    finish(&mut p, cal, o.target, model.unwrap_or(0.0));
    // One deck runs at most `MAX_STEPS` steps (its builder refuses more): a longer run cannot
    // be built, however well it would meet the target. Counted as the deck counts them.
    let max = crate::lammps::deck::MAX_STEPS;
    let run = p.production.map(|production| crate::scene::RunControl { production, ..scene.run.clone() });
    if let Some((run_dt, warmup, production)) = run.map(|rc| crate::lammps::deck::run_steps(&rc, dt))
        && warmup.saturating_add(production) > max
    {
        p.block_first(format!(
            "warm-up and production need {:.3e} steps of dt = {run_dt:.3e}, more than the {max} one LAMMPS deck allows (lower lammps.kn or run it in parts)",
            warmup.saturating_add(production) as f64
        ));
    }
    p
}
