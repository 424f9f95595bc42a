//! The engine choice (`--engine auto` of `run`, `sweep` and `cross-check`, and the Python
//! module): what the plan's cheapest engine means for the run to make — which engine, on how
//! many ranks, with which t_c of the TC model, for how long. One place, so every caller turns
//! a plan into runs the same way.

use super::{Calibration, PlanEntry, PlanOptions, PlanReport, Prediction, Target, label, plan};
use crate::error::Result;
use crate::record::EngineKind;
use crate::scene::Scene;

/// The run one N of a plan asks for.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineChoice {
    /// N.
    pub n: usize,
    /// The engine the plan picked.
    pub engine: EngineKind,
    /// Its MPI ranks (1 for the native engine).
    pub ranks: u32,
    /// The TC model's t_c to run the native engine with, when the plan picked the TC model for
    /// a scene that has none (a scene's own `collisions.tc` is kept and never replaced).
    pub tc: Option<f64>,
    /// The production the target needs, rounded up to whole snapshot intervals; `None` where
    /// it is the scene's own `run.production`.
    pub production: Option<f64>,
    /// The LAMMPS wall to run with in place of the scene's, when the plan picked the exact
    /// wall for a scene with the layer.
    pub lammps_wall: Option<crate::scene::LammpsWall>,
    /// The predicted wall-clock seconds of the run.
    pub predicted_seconds: Option<f64>,
    /// One line: why this engine.
    pub reason: String,
}

impl EngineChoice {
    /// The run the plan's entry for one N asks for, for `scene` at that N.
    pub fn of(entry: &PlanEntry, scene: &Scene) -> EngineChoice {
        let chosen = entry.candidates.iter().find(|p| p.chosen).expect("a plan entry has one chosen candidate");
        let interval = scene.run.snapshot_interval;
        let production = chosen
            .production
            .filter(|p| p.is_finite() && *p > 0.0)
            .map(|p| if interval > 0.0 { (p / interval).ceil() * interval } else { p })
            .filter(|&p| p != scene.run.production);
        EngineChoice {
            n: entry.n,
            engine: entry.chosen,
            ranks: if entry.chosen == EngineKind::Lammps { entry.chosen_ranks } else { 1 },
            tc: added_tc(chosen, scene),
            production,
            lammps_wall: chosen.lammps_wall,
            predicted_seconds: chosen.wall_clock_seconds,
            reason: entry.reason.clone(),
        }
    }

    /// `scene` as this choice runs it: the t_c added, the LAMMPS wall replaced and the
    /// production the target needs.
    pub fn apply(&self, scene: &Scene) -> Scene {
        let mut s = scene.clone();
        if let Some(w) = self.lammps_wall {
            s.lammps.wall = w;
        }
        if let Some(tc) = self.tc {
            s.collisions.tc = Some(tc);
        }
        if let Some(p) = self.production {
            s.run.production = p;
        }
        s
    }
}

/// The t_c a native candidate adds to a scene without the TC model (none when the candidate is
/// the plain engine, or the scene has its own t_c).
fn added_tc(p: &Prediction, scene: &Scene) -> Option<f64> {
    (p.engine == EngineKind::Native && p.tc > 0.0 && scene.collisions.tc.is_none()).then_some(p.tc)
}

/// The plan of `scene` over `ns` for `target` on `cores`, and the run it asks for at each N.
pub fn choose(
    scene: &Scene,
    ns: &[usize],
    target: Target,
    cores: u32,
    calibration: Calibration,
) -> Result<(PlanReport, Vec<EngineChoice>)> {
    let report = plan(scene, &PlanOptions { ns: ns.to_vec(), target, cores, calibration })?;
    let choices = report
        .entries
        .iter()
        .map(|e| {
            let mut at_n = scene.clone();
            at_n.particles.n = e.n;
            EngineChoice::of(e, &at_n)
        })
        .collect();
    Ok((report, choices))
}

/// The plan of the scene's own N and production on `cores` (what `run --engine auto` runs).
pub fn plan_scene_production(scene: &Scene, cores: u32, calibration: Calibration) -> Result<PlanEntry> {
    let opts = PlanOptions {
        ns: vec![scene.particles.n],
        target: Target::Production(scene.run.production),
        cores,
        calibration,
    };
    Ok(plan(scene, &opts)?.entries.remove(0))
}

/// The engine `run --engine auto` runs the scene with.
pub fn choose_for_scene(scene: &Scene, cores: u32, calibration: Calibration) -> Result<EngineChoice> {
    Ok(EngineChoice::of(&plan_scene_production(scene, cores, calibration)?, scene))
}

/// The native side of a cross-check with `--engine auto`: the native variant the plan picks
/// for the scene's production (the plain engine, or the calibrated TC model where the plain
/// one collapses or runs out of f64 precision).
#[derive(Debug, Clone, PartialEq)]
pub struct NativeChoice {
    /// The t_c to add to the scene (none: the plain engine, or the scene's own t_c).
    pub tc: Option<f64>,
    /// The candidate as the plan names it (`native`, `native (t_c = 1e-4)`).
    pub label: String,
    /// Its predicted wall-clock seconds.
    pub predicted_seconds: Option<f64>,
    /// The plan's reason for its cheapest engine, whichever that is.
    pub plan_reason: String,
}

/// The native variant to run for `scene` (see [`NativeChoice`]); refused, naming why, when no
/// native variant can run its N.
pub fn choose_native(scene: &Scene, cores: u32, calibration: Calibration) -> Result<NativeChoice> {
    let e = plan_scene_production(scene, cores, calibration)?;
    let Some(p) = e.native_candidate() else {
        crate::fail!(
            "{} auto: the native engine cannot run N = {}: {}; run LAMMPS alone (`granclust lammps-run`) and compare it with the theory",
            crate::error::opt("engine"),
            e.n,
            e.native_blockers()
        );
    };
    Ok(NativeChoice {
        tc: added_tc(p, scene),
        label: label(p),
        predicted_seconds: p.wall_clock_seconds,
        plan_reason: e.reason.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(n: usize, production: f64) -> Scene {
        let mut s = Scene::default_scene();
        s.particles.n = n;
        s.run.production = production;
        s
    }

    #[test]
    fn the_plain_engine_where_it_runs_and_the_tc_model_added_where_it_collapses() {
        // N = 2761 runs plain; at N = 12 000 the plain engine collapses (t = 1089 from the
        // lattice, calibration), so the choice adds the calibrated t_c to a scene without one.
        let small = choose_for_scene(&scene(2761, 1000.0), 2, Calibration::embedded()).unwrap();
        assert_eq!((small.engine, small.tc, small.ranks), (EngineKind::Native, None, 1));
        let big = choose_for_scene(&scene(12_000, 2000.0), 1, Calibration::embedded()).unwrap();
        assert_eq!(big.engine, EngineKind::Native);
        // (t_c = 1e-6, the smallest calibrated: no collapse is recorded for it.)
        assert_eq!(big.tc, Some(1e-6), "{big:?}");
        assert_eq!(big.apply(&scene(12_000, 2000.0)).collisions.tc, Some(1e-6));
        // A scene with its own t_c keeps it: nothing is added.
        let mut own = scene(12_000, 2000.0);
        own.collisions.tc = Some(1e-3);
        assert_eq!(choose_for_scene(&own, 1, Calibration::embedded()).unwrap().tc, None);
        // The cross-check's native side: the same TC model.
        assert_eq!(choose_native(&scene(12_000, 2000.0), 1, Calibration::embedded()).unwrap().tc, Some(1e-6));
    }

    #[test]
    fn a_target_production_is_rounded_up_to_whole_snapshot_intervals() {
        let (_, c) = choose(&scene(1100, 1000.0), &[1100], Target::Sigma(0.05), 2, Calibration::embedded()).unwrap();
        let p = c[0].production.expect("σ to 5 % needs more than the scene's 1000");
        assert!(p > 1000.0 && (p / 100.0).fract() == 0.0, "{p}");
    }
}
