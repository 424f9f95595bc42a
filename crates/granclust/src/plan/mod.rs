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
//!   (docs/validation/coverage.md);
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
mod candidates;
pub mod choice;
mod lookup;
mod report;
#[cfg(test)]
mod tests;

pub use crate::record::calibration::{Calibration, System};
pub use candidates::COLLAPSE_RISK;
pub use choice::{EngineChoice, NativeChoice, choose, choose_for_scene, choose_native, plan_scene_production};
pub use lookup::{Lookup, loglog};
pub use report::{hms, label, markdown};

use candidates::{lammps, native, native_with_tc, statistics};

use crate::error::Result;
use crate::record::EngineKind;
use crate::scene::{LammpsWall, Scene};
use serde::{Deserialize, Serialize};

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
                "{} = {s:?}: allowed: sigma:REL, nmax:REL (relative error, 0 < REL < 1) or production:T (time units > 0), e.g. sigma:0.05",
                crate::error::opt("target")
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

/// One engine's predicted cost at one N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// N.
    pub n: usize,
    /// `native` or `lammps`.
    pub engine: EngineKind,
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
    /// The LAMMPS wall this candidate runs with in place of the scene's `lammps.wall` (the
    /// exact thermal wall priced beside the scene's layer); absent: the scene's own.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps_wall: Option<crate::scene::LammpsWall>,
}

impl Prediction {
    /// A feasible candidate with nothing predicted yet.
    fn new(
        n: usize,
        engine: EngineKind,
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
            lammps_wall: None,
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
    pub chosen: EngineKind,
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
        let native = || self.candidates.iter().filter(|p| p.engine == EngineKind::Native && p.feasible);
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
            .filter(|p| p.engine == EngineKind::Native && !p.feasible)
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
            "scene key `{key}` = {b}: the calibration was measured at {key} = {a}; measure this system with `granclust plan --calibrate` and pass it as {} FILE",
            crate::error::opt("calibration")
        );
    }
    if o.ns.is_empty() {
        crate::fail!("{}: no N given", crate::error::opt("n"));
    }
    let cores = o.cores.max(1);
    let model = match o.target.quantity() {
        Some(q) => crate::compare::model_error::for_scene(scene, None, None).ok().and_then(|m| m.relative(q)),
        None => None,
    };
    let exact_wall = (scene.lammps.wall != LammpsWall::Exact).then(|| {
        let mut s = scene.clone();
        s.lammps.wall = LammpsWall::Exact;
        let m = o
            .target
            .quantity()
            .and_then(|q| crate::compare::model_error::for_scene(&s, None, None).ok().and_then(|m| m.relative(q)));
        (s, m)
    });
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
        // The exact thermal wall beside a scene's layer: its model errors are measured apart
        // (docs/validation/lammps-walls.md, section 8) and its steps cost no more at these N
        // (docs/validation/dem-cost.md), so it is priced as the same deck with its own error.
        if let Some((exact, model_exact)) = &exact_wall {
            for &r in &ranks {
                let mut p = lammps(exact, n, r, o, *model_exact);
                p.lammps_wall = Some(LammpsWall::Exact);
                p.notes.push(
                    "the exact thermal wall (`lammps.wall = \"exact\"`, needs LAMMPS's Python module) in place of the scene's layer"
                        .into(),
                );
                cands.push(p);
            }
        }
        let cost = |p: &Prediction| p.wall_clock_seconds.unwrap_or(f64::INFINITY);
        let best_meeting = cheapest_meeting(&cands);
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

/// The wall-clock seconds the embedded calibration predicts for a run of `scene` (its warm-up
/// and production) on `engine` with `ranks` ranks; `None` where the planner has no model.
/// Writes `plan.json`, `plan.md` and the directory's README into `out` (under its lock).
pub fn write(out: &std::path::Path, r: &PlanReport) -> Result<()> {
    let _lock = crate::io::lock::DirLock::acquire(out, "plan", false)?;
    crate::io::atomic::write(&out.join("plan.json"), serde_json::to_string_pretty(r)?.as_bytes())?;
    crate::io::atomic::write(&out.join("plan.md"), markdown(r).as_bytes())?;
    crate::record::readme::write_dir_readme(out, crate::record::readme::DirKind::Plan)
}

/// Predicted wall-clock times this close to the fastest are a tie (the cost laws are good to
/// about this much: docs/validation/planner.md): the tie goes to the fewest core-hours.
pub const WALL_CLOCK_TIE: f64 = 0.05;

/// The candidate that meets the target soonest, ties within [`WALL_CLOCK_TIE`] going to the
/// one that uses the fewest core-hours.
fn cheapest_meeting(cands: &[Prediction]) -> Option<(usize, &Prediction)> {
    let cost = |p: &Prediction| p.wall_clock_seconds.unwrap_or(f64::INFINITY);
    let meeting = || cands.iter().enumerate().filter(|(_, p)| p.meets_target);
    let fastest = meeting().map(|(_, p)| cost(p)).min_by(f64::total_cmp)?;
    meeting().filter(|(_, p)| cost(p) <= fastest * (1.0 + WALL_CLOCK_TIE)).min_by(|a, b| {
        let hours = |p: &Prediction| p.core_hours.unwrap_or(f64::INFINITY);
        hours(a.1).total_cmp(&hours(b.1)).then(cost(a.1).total_cmp(&cost(b.1)))
    })
}

/// The predicted wall-clock seconds of a native run of `scene` (what `summary.json` records
/// as `predicted_wall_clock_seconds`).
pub fn predict_native_seconds(scene: &Scene) -> Option<f64> {
    predict_run_seconds(scene, EngineKind::Native, 1)
}

/// The predicted wall-clock seconds of a LAMMPS run of `scene` on `ranks` ranks.
pub fn predict_lammps_seconds(scene: &Scene, ranks: Option<u32>) -> Option<f64> {
    predict_run_seconds(scene, EngineKind::Lammps, ranks.unwrap_or(1))
}

/// The predicted wall-clock seconds of a run of `scene` on `engine` with `ranks` ranks, from
/// the embedded calibration (`None` for a scene of another system than the calibration's).
pub fn predict_run_seconds(scene: &Scene, engine: EngineKind, ranks: u32) -> Option<f64> {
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
        EngineKind::Native => native(scene, scene.particles.n, &o),
        EngineKind::Lammps => lammps(scene, scene.particles.n, ranks.max(1), &o, None),
    };
    p.wall_clock_seconds
}
