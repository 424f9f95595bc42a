//! The planner: for each N, what each engine that can run it would cost to reach a target
//! (production time, wall-clock, core-hours, memory), predicted from measured calibration
//! points, and the cheapest engine that meets the target's accuracy (`granclust plan`,
//! `--engine auto`).
//!
//! The model, with its sources:
//! - **production a target needs**: a stationary series of correlation time τ (the centre of
//!   mass's relaxation time h/k) averaged over T has a relative error ∝ √(τ/T) (the variance
//!   of a time average, e.g. Sokal, "Monte Carlo methods in statistical mechanics", 1997,
//!   eq. 2.20), so each measured run gives a coefficient c = e·√(T/τ) (≈ 0.5 for σ, the
//!   Ornstein–Uhlenbeck value for a 2D variance), and the target e* needs T = τ (c/e*)², at
//!   least the multiple of τ the analysis asks before it calls a bar reliable
//!   (docs/coverage.md);
//! - **native cost**: collisions per time unit of the formed cluster, read off the measured N
//!   (beyond the largest, the law rate ∝ (1 − n_max/n_c)^(−1/2) of the Grossman core that
//!   the lattice-started runs at N = 5055–10 000 follow roughly), over the engine's
//!   collisions per second;
//! - **LAMMPS cost**: ns per atom-step (the calibration's runs from formed clusters) × N / dt, with dt from the scene's kn
//!   and n_c (`lammps::params::contact`); its accuracy is bounded by the derived model error
//!   (`compare::model_error`), so it meets a target e* only when the model error is below e*
//!   and the statistical part gets the rest in quadrature;
//! - **feasibility**: the native engine cannot run where a run of its length would collapse
//!   with a chance above [`COLLAPSE_RISK`] (a measured inelastic collapse at or below N taken as
//!   the mean of an exponential waiting time, `rule_on_collapse`), nor where the Grossman
//!   core's gap is below the precision watch's threshold (`run::precision`).

pub mod accuracy;
pub mod calibrate;
pub mod calibration;

pub use calibration::{Calibration, System};

use crate::error::Result;
use crate::observe::analysis::{N_MAX_MIN_T_OVER_TAU, SIGMA_MIN_T_OVER_TAU};
use crate::run::precision::{WARN_GAP_ULPS, predicted_core};
use crate::scene::Scene;
use calibration::{Lookup, loglog};
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// Resident memory of a native run: a fixed part and bytes per disk (measured with
/// `/usr/bin/time -f %M` on short runs of the default scene: 6.5 MB at N = 2761, 12.4 MB at
/// N = 30 000).
const NATIVE_MEMORY_BASE: f64 = 5.9e6;
/// See [`NATIVE_MEMORY_BASE`].
const NATIVE_MEMORY_PER_DISK: f64 = 217.0;
/// Resident memory of a LAMMPS rank (with its python fix) and bytes per atom (measured the
/// same way, one rank, exact wall: 62.8 MB at N = 1716, 77.7 MB at N = 30 000).
const LAMMPS_MEMORY_BASE: f64 = 61.9e6;
/// See [`LAMMPS_MEMORY_BASE`].
const LAMMPS_MEMORY_PER_ATOM: f64 = 527.0;

/// What a run is for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", content = "value", rename_all = "snake_case")]
pub enum Target {
    /// σ/R to this relative error.
    Sigma(f64),
    /// n_max/n_c (centre-of-mass frame) to this relative error.
    NMax(f64),
    /// This production time, whatever the errors.
    Production(f64),
}

impl Target {
    /// Parses `--target`: `sigma:REL`, `nmax:REL` or `production:T`.
    pub fn parse(s: &str) -> Result<Target> {
        let bad = || {
            crate::err!(
                "--target = {s:?}: allowed: sigma:REL, nmax:REL (relative error, 0 < REL < 1) or production:T (time units > 0), e.g. sigma:0.05"
            )
        };
        let (kind, v) = s.split_once(':').ok_or_else(bad)?;
        let v: f64 = v.trim().parse().map_err(|_| bad())?;
        match kind.trim() {
            "sigma" if v > 0.0 && v < 1.0 => Ok(Target::Sigma(v)),
            "nmax" if v > 0.0 && v < 1.0 => Ok(Target::NMax(v)),
            "production" if v.is_finite() && v > 0.0 => Ok(Target::Production(v)),
            _ => Err(bad()),
        }
    }

    /// The cross-check quantity whose error the target bounds.
    fn quantity(&self) -> Option<&'static str> {
        match self {
            Target::Sigma(_) => Some("sigma_over_R"),
            Target::NMax(_) => Some("n_max_over_nc"),
            Target::Production(_) => None,
        }
    }
}

impl std::fmt::Display for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Target::Sigma(e) => write!(f, "σ/R to {:.3} %", 100.0 * e),
            Target::NMax(e) => write!(f, "n_max/n_c to {:.3} %", 100.0 * e),
            Target::Production(t) => write!(f, "{t} time units of production"),
        }
    }
}

/// Which engine a candidate is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Candidate {
    /// The event-driven engine (with the scene's TC setting).
    Native,
    /// LAMMPS soft disks at the scene's kn and n_c.
    Lammps,
}

/// One engine's predicted cost at one N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// N.
    pub n: usize,
    /// `native` or `lammps`.
    pub engine: Candidate,
    /// MPI ranks (LAMMPS) or 1.
    pub ranks: u32,
    /// t_c of the TC model (native; 0: none).
    pub tc: f64,
    /// Whether the engine can run this N at all.
    pub feasible: bool,
    /// Predicted collisions per time unit (native).
    pub collisions_per_time_unit: Option<f64>,
    /// Predicted wall-clock seconds per simulated time unit.
    pub wall_seconds_per_time_unit: Option<f64>,
    /// The wandering's relaxation time h/k the production is scaled by.
    pub relaxation_time: Option<f64>,
    /// Production time the target needs.
    pub production: Option<f64>,
    /// Warm-up time (the scene's).
    pub warmup: f64,
    /// Predicted wall-clock seconds of warm-up and production.
    pub wall_clock_seconds: Option<f64>,
    /// Core-hours (wall-clock × ranks).
    pub core_hours: Option<f64>,
    /// Predicted resident memory, bytes (all ranks).
    pub memory_bytes: Option<f64>,
    /// Predicted statistical relative error of the target quantity at that production.
    pub statistical_error_relative: Option<f64>,
    /// The model's systematic relative error on it (LAMMPS: derived; native: 0).
    pub model_error_relative: Option<f64>,
    /// Whether the target's accuracy is met.
    pub meets_target: bool,
    /// Chosen for this N.
    pub chosen: bool,
    /// Why it cannot run or cannot meet the target, when so.
    pub blocker: Option<String>,
    /// Why infeasible, what was extrapolated, what the choice rests on.
    pub notes: Vec<String>,
}

impl Prediction {
    /// A feasible candidate with nothing predicted yet.
    fn new(
        n: usize,
        engine: Candidate,
        ranks: u32,
        tc: f64,
        warmup: f64,
        memory: f64,
        model: Option<f64>,
    ) -> Prediction {
        Prediction {
            n,
            engine,
            ranks,
            tc,
            feasible: true,
            collisions_per_time_unit: None,
            wall_seconds_per_time_unit: None,
            relaxation_time: None,
            production: None,
            warmup,
            wall_clock_seconds: None,
            core_hours: None,
            memory_bytes: Some(memory),
            statistical_error_relative: None,
            model_error_relative: model,
            meets_target: false,
            chosen: false,
            blocker: None,
            notes: vec![],
        }
    }

    /// Records a note; the first that rules the candidate out is its blocker.
    fn block(&mut self, why: String) {
        if self.blocker.is_none() {
            self.blocker = Some(why.clone());
        }
        self.notes.push(why);
    }

    /// Rules the candidate out for a reason that comes before any recorded one (its blocker
    /// and first note).
    fn block_first(&mut self, why: String) {
        self.feasible = false;
        self.meets_target = false;
        self.blocker = Some(why.clone());
        self.notes.insert(0, why);
    }
}

/// What the planner needs besides the scene.
#[derive(Debug, Clone)]
pub struct PlanOptions {
    /// The N values.
    pub ns: Vec<usize>,
    /// The target.
    pub target: Target,
    /// Cores available (LAMMPS may use up to this many ranks).
    pub cores: u32,
    /// The calibration.
    pub calibration: Calibration,
}

/// The plan of one N: every candidate, one chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanEntry {
    /// N.
    pub n: usize,
    /// The engine picked: the cheapest that meets the target, else the one closest to it.
    pub chosen: Candidate,
    /// Its ranks.
    pub chosen_ranks: u32,
    /// One line: why.
    pub reason: String,
    /// Every candidate.
    pub candidates: Vec<Prediction>,
}

impl PlanEntry {
    /// The native candidate to run when the native engine must run (a cross-check's native
    /// side): the chosen candidate when the plan chose the native engine, else the feasible
    /// native candidate (plain, or with the calibrated TC model) predicted to finish first.
    pub fn native_candidate(&self) -> Option<&Prediction> {
        let native = || self.candidates.iter().filter(|p| p.engine == Candidate::Native && p.feasible);
        native().find(|p| p.chosen).or_else(|| {
            native().min_by(|a, b| {
                let w = |p: &Prediction| p.wall_clock_seconds.unwrap_or(f64::INFINITY);
                w(a).total_cmp(&w(b))
            })
        })
    }

    /// Why the native candidates that cannot run cannot: each one's blocker, joined.
    pub fn native_blockers(&self) -> String {
        let b: Vec<String> = self
            .candidates
            .iter()
            .filter(|p| p.engine == Candidate::Native && !p.feasible)
            .map(|p| format!("{}: {}", label(p), p.blocker.as_deref().unwrap_or("not feasible")))
            .collect();
        b.join("; ")
    }
}

/// A whole plan (`plan.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanReport {
    /// The target.
    pub target: Target,
    /// Cores.
    pub cores: u32,
    /// Per N.
    pub entries: Vec<PlanEntry>,
    /// Sum of the chosen candidates' core-hours (where predicted).
    pub total_core_hours: f64,
    /// Sum of the chosen candidates' wall-clock seconds, run one after another.
    pub total_wall_clock_seconds: f64,
}

/// The statistics side of a prediction: τ and the production and error of the target.
struct Statistics {
    tau: Lookup,
    production: f64,
    error: Option<f64>,
    notes: Vec<String>,
}

fn fmt_lookup(what: &str, l: &Lookup, n: usize) -> Option<String> {
    if l.extrapolated {
        Some(format!("{what} extrapolated from the measurement at N = {} to N = {n}", l.from.0))
    } else {
        None
    }
}

/// Production the target needs at N, with a statistical budget `budget` (relative) when the
/// target is an error; `None` when no relaxation time was measured.
fn statistics(cal: &Calibration, n: usize, target: Target, budget: f64) -> Option<Statistics> {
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
fn at_n(scene: &Scene, n: usize) -> Scene {
    let mut s = scene.clone();
    s.particles.n = n;
    s
}

/// Native collisions per time unit and seconds per time unit at N and t_c.
fn native_cost(cal: &Calibration, scene: &Scene, n: usize, tc: f64, notes: &mut Vec<String>) -> Option<(f64, f64)> {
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

fn native(scene: &Scene, n: usize, o: &PlanOptions) -> Prediction {
    native_with_model_error(scene, n, o, 0.0)
}

/// The native candidate with a systematic relative error on the target's quantity (0 for the
/// exact hard-disk dynamics; the TC model's measured accuracy cost with TC).
fn native_with_model_error(scene: &Scene, n: usize, o: &PlanOptions, model: f64) -> Prediction {
    let tc = scene.collisions.tc.unwrap_or(0.0);
    let memory = NATIVE_MEMORY_BASE + NATIVE_MEMORY_PER_DISK * n as f64;
    let mut p = Prediction::new(n, Candidate::Native, 1, tc, scene.run.warmup, memory, Some(model));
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
fn rule_on_collapse(p: &mut Prediction, cal: &Calibration) {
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
fn native_with_tc(scene: &Scene, n: usize, o: &PlanOptions) -> Option<Prediction> {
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
    // The measured accuracy cost at this t_c and quantity, taken from the smallest measured N
    // at or above N: the core gets denser and the share of elastic collisions grows with N
    // (6.7 % at N = 8000, 9.4 % at 10 000, docs/close_packed.md), so a cost measured at a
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

fn lammps(scene: &Scene, n: usize, ranks: u32, o: &PlanOptions, model: Option<f64>) -> Prediction {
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
    let mut p = Prediction::new(n, Candidate::Lammps, ranks, 0.0, scene.run.warmup, memory, model);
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
            "model error on {q}: {:.2} % (derived from docs/tradeoff.csv at kn = {:e})",
            100.0 * m,
            l.kn
        ));
    }
    finish(&mut p, cal, o.target, model.unwrap_or(0.0));
    p
}

/// Fills the statistics and totals of a prediction whose cost per time unit is known.
fn finish(p: &mut Prediction, cal: &Calibration, target: Target, model: f64) {
    let goal = match target {
        Target::Sigma(e) | Target::NMax(e) => Some(e),
        Target::Production(_) => None,
    };
    if let Some(e) = goal
        && model >= e
    {
        p.block(format!("the model error {:.2} % alone exceeds the target {:.2} %", 100.0 * model, 100.0 * e));
    }
    // The statistical budget: what the model error leaves of the target, in quadrature.
    let budget = goal.map_or(1.0, |e| if model < e { (e * e - model * model).sqrt() } else { e });
    let Some(st) = statistics(cal, p.n, target, budget) else {
        p.block("no relaxation time measured: run `granclust plan --calibrate` with this scene".into());
        p.meets_target = false;
        return;
    };
    p.notes.extend(st.notes);
    p.relaxation_time = Some(st.tau.value);
    p.production = Some(st.production);
    p.statistical_error_relative = st.error;
    if let Some(s) = p.wall_seconds_per_time_unit {
        let w = s * (p.warmup + st.production);
        p.wall_clock_seconds = Some(w);
        p.core_hours = Some(w * p.ranks as f64 / 3600.0);
    }
    p.meets_target = p.feasible && p.wall_clock_seconds.is_some() && goal.is_none_or(|e| model < e);
}

/// The plan: every candidate at every N, one chosen per N.
pub fn plan(scene: &Scene, o: &PlanOptions) -> Result<PlanReport> {
    let Some(sys) = System::of(scene) else {
        crate::fail!(
            "the planner models a circle with a thermal wall (the study's system); this scene has {:?} and wall {:?}",
            scene.container,
            scene.wall
        );
    };
    if let Some((key, a, b)) = o.calibration.system.first_difference(&sys) {
        crate::fail!(
            "scene key `{key}` = {b}: the calibration was measured at {key} = {a}; measure this system with `granclust plan --calibrate` and pass it as --calibration FILE"
        );
    }
    if o.ns.is_empty() {
        crate::fail!("--n: no N given");
    }
    let cores = o.cores.max(1);
    let model = match o.target.quantity() {
        Some(q) => crate::compare::model_error::for_scene(scene, None, None).ok().and_then(|m| m.relative(q)),
        None => None,
    };
    let mut ranks: Vec<u32> = vec![1];
    if cores >= 2 {
        ranks.push(2);
    }
    if cores > 2 {
        ranks.push(cores);
    }
    let mut entries = vec![];
    for &n in &o.ns {
        let mut cands = vec![native(scene, n, o)];
        if let Some(p) = native_with_tc(scene, n, o) {
            cands.push(p);
        }
        for &r in &ranks {
            cands.push(lammps(scene, n, r, o, model));
        }
        let cost = |p: &Prediction| p.wall_clock_seconds.unwrap_or(f64::INFINITY);
        let best_meeting =
            cands.iter().enumerate().filter(|(_, p)| p.meets_target).min_by(|a, b| cost(a.1).total_cmp(&cost(b.1)));
        let (i, reason) = match best_meeting {
            Some((i, p)) => {
                let others: Vec<String> = cands
                    .iter()
                    .filter(|q| q.meets_target && !std::ptr::eq(*q, p))
                    .map(|q| format!("{} {}", label(q), hms(cost(q))))
                    .collect();
                (
                    i,
                    format!(
                        "cheapest that meets {}: {} in {}{}",
                        o.target,
                        label(p),
                        hms(cost(p)),
                        if others.is_empty() { String::new() } else { format!(" (against {})", others.join(", ")) }
                    ),
                )
            }
            None => {
                // Nothing meets it: the feasible candidate with the smallest total error, then
                // cost. A model error not measured is not taken as none: such a candidate comes
                // after every one whose error is known.
                let total = |p: &Prediction| match p.model_error_relative {
                    Some(m) if p.feasible && p.wall_clock_seconds.is_some() => {
                        m.hypot(p.statistical_error_relative.unwrap_or(0.0))
                    }
                    _ => f64::INFINITY,
                };
                let i = (0..cands.len())
                    .min_by(|&a, &b| {
                        total(&cands[a]).total_cmp(&total(&cands[b])).then(cost(&cands[a]).total_cmp(&cost(&cands[b])))
                    })
                    .expect("candidates");
                let why: Vec<String> =
                    cands.iter().filter_map(|q| q.blocker.as_ref().map(|b| format!("{}: {b}", label(q)))).collect();
                (i, format!("no engine meets {}; closest: {} ({})", o.target, label(&cands[i]), why.join("; ")))
            }
        };
        cands[i].chosen = true;
        entries.push(PlanEntry { n, chosen: cands[i].engine, chosen_ranks: cands[i].ranks, reason, candidates: cands });
    }
    let chosen = || entries.iter().flat_map(|e| e.candidates.iter().filter(|p| p.chosen));
    let total_core_hours = chosen().filter_map(|p| p.core_hours).sum();
    let total_wall_clock_seconds = chosen().filter_map(|p| p.wall_clock_seconds).sum();
    Ok(PlanReport { target: o.target, cores, entries, total_core_hours, total_wall_clock_seconds })
}

/// `native`, `native (t_c = …)` or `lammps ×K`.
pub fn label(p: &Prediction) -> String {
    match p.engine {
        Candidate::Native if p.tc > 0.0 => format!("native (t_c = {:e})", p.tc),
        Candidate::Native => "native".into(),
        Candidate::Lammps => format!("lammps ×{}", p.ranks),
    }
}

/// Seconds as `12 s`, `3.4 min`, `5.6 h` or `7.8 d`.
pub fn hms(s: f64) -> String {
    if !s.is_finite() {
        "–".into()
    } else if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 3.0 * 86400.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} d", s / 86400.0)
    }
}

/// The plan as a Markdown table and one reason line per N.
pub fn markdown(r: &PlanReport) -> String {
    let mut s = format!("## Plan: {} on {} core(s)\n\n", r.target, r.cores);
    s.push_str("| N | engine | feasible | production | s per time unit | wall-clock | core-hours | memory | stat. error | model error | meets | chosen |\n");
    s.push_str("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    let pct = |v: Option<f64>| v.map_or("–".into(), |v| format!("{:.2} %", 100.0 * v));
    for e in &r.entries {
        for p in &e.candidates {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                p.n,
                label(p),
                if p.feasible { "yes" } else { "no" },
                p.production.map_or("–".into(), |t| format!("{t:.3e}")),
                p.wall_seconds_per_time_unit.map_or("–".into(), |v| format!("{v:.3e}")),
                hms(p.wall_clock_seconds.unwrap_or(f64::NAN)),
                p.core_hours.map_or("–".into(), |v| format!("{v:.3}")),
                p.memory_bytes.map_or("–".into(), |v| format!("{:.0} MB", v / 1e6)),
                pct(p.statistical_error_relative),
                pct(p.model_error_relative),
                if p.meets_target { "yes" } else { "no" },
                if p.chosen { "**yes**" } else { "" },
            );
        }
    }
    s.push('\n');
    for e in &r.entries {
        let _ = writeln!(s, "- N = {}: {}", e.n, e.reason);
        for p in &e.candidates {
            for note in &p.notes {
                let _ = writeln!(s, "  - {}: {note}", label(p));
            }
        }
    }
    let _ = writeln!(
        s,
        "\nTotal of the chosen runs: {:.3} core-hours, {} run one after another.",
        r.total_core_hours,
        hms(r.total_wall_clock_seconds)
    );
    s
}

/// The wall-clock seconds the embedded calibration predicts for a run of `scene` (its warm-up
/// and production) on `engine` with `ranks` ranks; `None` where the planner has no model.
pub fn predict_run_seconds(scene: &Scene, engine: Candidate, ranks: u32) -> Option<f64> {
    let calibration = Calibration::embedded();
    if calibration.system.first_difference(&System::of(scene)?).is_some() {
        return None;
    }
    let o = PlanOptions {
        ns: vec![scene.particles.n],
        target: Target::Production(scene.run.production),
        cores: ranks.max(1),
        calibration,
    };
    let p = match engine {
        Candidate::Native => native(scene, scene.particles.n, &o),
        Candidate::Lammps => lammps(scene, scene.particles.n, ranks.max(1), &o, None),
    };
    p.wall_clock_seconds
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(ns: &[usize], target: Target, cores: u32) -> PlanOptions {
        PlanOptions { ns: ns.to_vec(), target, cores, calibration: Calibration::embedded() }
    }

    fn candidate(r: &PlanReport, n: usize, engine: Candidate, ranks: u32) -> Prediction {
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
        let p = candidate(&r, 2761, Candidate::Native, 1);
        assert_eq!(p.collisions_per_time_unit, Some(1150.1));
        approx::assert_relative_eq!(
            p.wall_clock_seconds.unwrap(),
            1.2992e-3 * (1e4 + s.run.warmup),
            max_relative = 1e-12
        );
        assert!(p.feasible && p.meets_target && p.chosen, "{p:?}");
    }

    #[test]
    fn lammps_seconds_per_time_unit_match_the_measured_table() {
        // ns per atom-step × N / dt, with dt from the contact model: at n_c = 25 the timed
        // run's own s per time unit comes back (src/plan/calibration.toml, N = 6000, kn = 1e5,
        // one rank: 6.80 s of run loops over 10 time units).
        let mut s = Scene::default_scene();
        assert_eq!((s.lammps.kn, s.lammps.steps_per_contact), (1e5, 50.0));
        s.lammps.steps_per_contact = 25.0;
        let r = plan(&s, &options(&[6000], Target::Production(1e3), 2)).unwrap();
        approx::assert_relative_eq!(
            candidate(&r, 6000, Candidate::Lammps, 1).wall_seconds_per_time_unit.unwrap(),
            6.80 / 10.0,
            max_relative = 2e-3
        );
        // The default deck (n_c = 50) too, each rank count from its own point.
        let s = Scene::default_scene();
        let r = plan(&s, &options(&[6000], Target::Production(1e3), 2)).unwrap();
        let cal = Calibration::embedded();
        for ranks in [1, 2] {
            let pt = cal
                .lammps
                .iter()
                .find(|p| p.n == 6000 && p.steps_per_contact == 50.0 && p.kn == 1e5 && p.ranks == ranks);
            let pt = pt.unwrap();
            assert!(pt.source.contains("formed cluster"), "{pt:?}");
            let dt = crate::lammps::params::contact(1e5, 0.888, 1.0, 1.0, 1.0, 50.0).dt;
            approx::assert_relative_eq!(
                candidate(&r, 6000, Candidate::Lammps, ranks).wall_seconds_per_time_unit.unwrap(),
                pt.ns_per_atom_step * 1e-9 * 6000.0 / dt,
                max_relative = 1e-6
            );
        }
    }

    #[test]
    fn ranks_beyond_the_measured_keep_the_measured_efficiency() {
        let s = Scene::default_scene();
        let r = plan(&s, &options(&[6000], Target::Production(1e3), 8)).unwrap();
        let two = candidate(&r, 6000, Candidate::Lammps, 2).wall_seconds_per_time_unit.unwrap();
        let eight = candidate(&r, 6000, Candidate::Lammps, 8);
        // Predictions from the stored calibration, no clock: eight ranks keep two's core-ns.
        approx::assert_relative_eq!(eight.wall_seconds_per_time_unit.unwrap(), two / 4.0, max_relative = 1e-12);
        assert!(eight.notes.iter().any(|n| n.contains("8 ranks not measured")), "{:?}", eight.notes);
    }

    #[test]
    fn the_error_law_inverts_a_measured_run() {
        // N = 300 reported σ/R to 2.302 % over 40 000 time units: asking for that error must ask
        // for that production (above the reliability floor 80 h/k = 6708 there).
        let r = plan(&Scene::default_scene(), &options(&[300], Target::Sigma(0.02302), 1)).unwrap();
        let p = candidate(&r, 300, Candidate::Native, 1);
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
        // The embedded calibration saw the plain engine collapse at N = 8000 after 17 355 time
        // units from the lattice, at 10 000 after 4732 and at 12 000 after 1088.6.
        let risk_in = |p: &Prediction| {
            let why = p.notes.iter().find(|n| n.starts_with("inelastic collapse")).unwrap();
            let pct = why.split("with probability ").nth(1).unwrap().split(' ').next().unwrap();
            pct.parse::<f64>().unwrap() / 100.0
        };
        let r = plan(&Scene::default_scene(), &options(&[6000, 8000, 12000, 30000], Target::Sigma(0.05), 2)).unwrap();
        // No collapse measured at or below N = 6000: feasible however long the run.
        let at6 = candidate(&r, 6000, Candidate::Native, 1);
        assert!(at6.feasible && at6.production.unwrap() > 1e4, "{at6:?}");
        assert!(!at6.notes.iter().any(|n| n.contains("inelastic collapse")), "{at6:?}");
        // σ to 5 % at N = 8000 needs ~10⁵ time units: collapse is all but certain.
        let at8 = candidate(&r, 8000, Candidate::Native, 1);
        let length = at8.warmup + at8.production.unwrap();
        assert!(!at8.feasible && !at8.meets_target, "{at8:?}");
        assert!(at8.blocker.as_ref().unwrap().starts_with("inelastic collapse at N = 8000 after 17355 time units"));
        approx::assert_relative_eq!(risk_in(&at8), 1.0 - (-length / 17355.0).exp(), epsilon = 1e-3);
        // At N = 12 000 the earliest collapse at or below it (its own, t = 1088.6) is the bound.
        let at12 = candidate(&r, 12000, Candidate::Native, 1);
        assert!(
            !at12.feasible
                && at12.blocker.as_ref().unwrap().starts_with("inelastic collapse at N = 12000 after 1088.6"),
            "{at12:?}"
        );
        let at30 = candidate(&r, 30000, Candidate::Native, 1);
        assert!(!at30.feasible, "{at30:?}");
        assert!(at30.notes.iter().any(|n| n.contains("ulps of f64 positions")), "{:?}", at30.notes);
        // A short run at N = 8000 collapses with a chance below the accepted 10 %: it runs, and
        // says its risk. 1000 + 500 time units against a mean of 17 355: 8.3 %.
        let mut short = Scene::default_scene();
        short.run.warmup = 1000.0;
        let r = plan(&short, &options(&[8000, 10000], Target::Production(500.0), 1)).unwrap();
        let at8 = candidate(&r, 8000, Candidate::Native, 1);
        assert!(at8.feasible && at8.blocker.is_none(), "{at8:?}");
        approx::assert_relative_eq!(risk_in(&at8), 1.0 - (-1500.0f64 / 17355.0).exp(), epsilon = 1e-3);
        assert!(risk_in(&at8) < COLLAPSE_RISK);
        // The same run at N = 10 000 (mean 4732): 27 %, ruled out.
        let at10 = candidate(&r, 10000, Candidate::Native, 1);
        assert!(!at10.feasible, "{at10:?}");
        approx::assert_relative_eq!(risk_in(&at10), 1.0 - (-1500.0f64 / 4732.43).exp(), epsilon = 1e-3);
    }

    #[test]
    fn the_choice_is_the_cheapest_that_meets_the_target() {
        let s = Scene::default_scene();
        // σ to 5 %: the native engine at N = 2761 (no TC candidate where it runs). At N = 15 000
        // nothing meets it: LAMMPS's model error on σ (a 2σ bound, ~11 %) and the TC model's,
        // at least its bound at N = 8000 (|−9.4 %| + 2 × 10.0 %), both exceed 5 %. The closest
        // is the smaller bound, LAMMPS, on two ranks (the same error, sooner).
        let r = plan(&s, &options(&[2761, 15000], Target::Sigma(0.05), 2)).unwrap();
        assert_eq!(r.entries[0].chosen, Candidate::Native);
        assert_eq!(r.entries[0].candidates.len(), 3, "native, lammps ×1, lammps ×2");
        assert!(r.entries[0].reason.starts_with("cheapest that meets"), "{}", r.entries[0].reason);
        let e = &r.entries[1];
        assert!(e.reason.starts_with("no engine meets σ/R to 5.000 %; closest: lammps ×2"), "{}", e.reason);
        let tc = e.candidates.iter().find(|p| p.tc > 0.0).unwrap();
        approx::assert_relative_eq!(tc.model_error_relative.unwrap(), 0.094 + 2.0 * 0.100, max_relative = 1e-12);
        assert!(
            e.reason.contains("is measured only up to N = 8000: at least its bound there, 29.40 %"),
            "{}",
            e.reason
        );
        // A model error not measured at all is not taken as none: the TC candidate is still
        // ranked after LAMMPS, though it would be cheaper.
        let mut o = options(&[15000], Target::Sigma(0.05), 2);
        o.calibration.tc_accuracy.retain(|a| a.quantity != "sigma_over_R");
        let r = plan(&s, &o).unwrap();
        let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
        assert!(tc.model_error_relative.is_none() && !tc.chosen, "{tc:?}");
        assert_eq!(r.entries[0].chosen, Candidate::Lammps, "{}", r.entries[0].reason);
        let lammps_seconds = candidate(&r, 15000, Candidate::Lammps, 2).wall_clock_seconds.unwrap();
        assert!(tc.wall_clock_seconds.unwrap() < lammps_seconds, "{tc:?}");
        // A target looser than the model error: LAMMPS meets it, and two ranks are cheaper.
        let me = crate::compare::model_error::for_scene(&s, None, None).unwrap().relative("sigma_over_R").unwrap();
        let r = plan(&s, &options(&[15000], Target::Sigma(2.0 * me), 2)).unwrap();
        let e = &r.entries[0];
        assert_eq!((e.chosen, e.chosen_ranks), (Candidate::Lammps, 2), "{}", e.reason);
        let p = candidate(&r, 15000, Candidate::Lammps, 2);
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
        let r = plan(&s, &options(&[2761, 15000], Target::Sigma(2.0 * me), 2)).unwrap();
        let p = r.entries[0].native_candidate().unwrap();
        assert_eq!((p.engine, p.tc, p.feasible), (Candidate::Native, 0.0, true));
        assert_eq!(r.entries[1].chosen, Candidate::Lammps, "{}", r.entries[1].reason);
        let p = r.entries[1].native_candidate().unwrap();
        assert_eq!((p.engine, p.tc, p.chosen), (Candidate::Native, 1e-4, false));
        // At N = 30 000 the plain engine is ruled out (collapse, f64 precision), and only its
        // blocker is listed; the TC model is the native candidate.
        let r = plan(&s, &options(&[30000], Target::Production(10.0), 2)).unwrap();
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
        let mut o = options(&[10000, 15000], Target::Production(100.0), 1);
        // A smaller t_c measured at N = 10 000 that collapsed at N = 12 000.
        o.calibration.native.push(calibration::NativePoint {
            n: 10000,
            tc: 1e-5,
            collisions_per_time_unit: 2.0e5,
            wall_seconds_per_time_unit: Some(0.3),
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
        let mut o = options(&[25000], Target::Production(100.0), 1);
        o.calibration.native.retain(|p| p.tc != 1e-4);
        let point = |n, rate| calibration::NativePoint {
            n,
            tc: 1e-4,
            collisions_per_time_unit: rate,
            wall_seconds_per_time_unit: Some(rate / 1e6),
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
        let r = plan(&s, &options(&[10000, 12000], Target::NMax(0.12), 1)).unwrap();
        let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
        approx::assert_relative_eq!(tc.model_error_relative.unwrap(), 0.03726 + 2.0 * 0.02863, max_relative = 1e-12);
        assert!(tc.meets_target && tc.chosen, "{tc:?}");
        let stat = tc.statistical_error_relative.unwrap();
        assert!(stat <= (0.12f64.powi(2) - 0.09452f64.powi(2)).sqrt() * (1.0 + 1e-9), "{stat}");
        assert!(tc.notes.iter().any(|n| n.contains("accuracy cost on n_max_over_nc: 9.45 %")), "{:?}", tc.notes);
        // Below it (9.452 % ≥ 9 %) the cost alone rules it out; beyond N = 10 000 it is not
        // measured, so it is not carried there.
        let r = plan(&s, &options(&[10000], Target::NMax(0.09), 1)).unwrap();
        let tc = r.entries[0].candidates.iter().find(|p| p.tc > 0.0).unwrap();
        assert!(!tc.meets_target, "{tc:?}");
        assert!(tc.blocker.as_deref().unwrap().contains("the model error 9.45 % alone exceeds the target 9.00 %"));
        let r = plan(&s, &options(&[12000], Target::NMax(0.12), 1)).unwrap();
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
        let planned = candidate(&r, 1000, Candidate::Native, 1).wall_clock_seconds;
        assert_eq!(predict_run_seconds(&s, Candidate::Native, 1), planned);
        assert!(planned.unwrap() > 0.0);
        s.collisions.restitution = 0.9;
        assert_eq!(predict_run_seconds(&s, Candidate::Native, 1), None);
    }
}
