//! `plan --calibrate`: short runs that measure the planner's inputs for a scene at each N —
//! the native engine's collisions and seconds per time unit of the formed cluster (a warm-up
//! run, then a timed run from its final state), the wandering's relaxation time and error
//! bars when the timed run is long enough for them to be reliable, and optionally LAMMPS's
//! ns per atom-step at the scene's kn and n_c, timed over [`LAMMPS_TIME`] from the same formed
//! cluster (docs/validation/dem-cost.md, "Against production runs": a step from the lattice costs 0.7
//! times one from a formed cluster, and probes of a few time units scatter by 1.5 times).

use crate::error::{EngineError, Error, Result};
use crate::lammps::run::{LammpsRunOptions, run_lammps};
use crate::record::calibration::{
    Calibration, CollapsePoint, FORMAT, LammpsPoint, NativePoint, RelaxationPoint, System,
};
use crate::run::{RunOptions, run_scene};
use crate::scene::{Placement, Scene};
use std::path::PathBuf;

/// Simulated time LAMMPS is timed over per N and rank count, from the native warm-up's final
/// state (the ten time units of the embedded calibration's LAMMPS points).
pub const LAMMPS_TIME: f64 = 10.0;

/// What a calibration measures.
#[derive(Debug, Clone)]
pub struct CalibrateOptions {
    /// The N values.
    pub ns: Vec<usize>,
    /// Timed production per N (after the scene's warm-up).
    pub production: f64,
    /// Where the runs go.
    pub runs: PathBuf,
    /// LAMMPS binary, to time LAMMPS too.
    pub lmp: Option<PathBuf>,
    /// Rank counts for LAMMPS.
    pub ranks: Vec<u32>,
    /// Progress lines on stderr.
    pub progress: bool,
    /// How the job is priced before it starts (the command line's is a limit of
    /// [`crate::cost::DEFAULT_MAX_HOURS`]).
    pub pricing: crate::cost::Pricing,
}

/// The price of a calibration: per N the warm-up and the timed run, and the LAMMPS probes.
fn price(scene: &Scene, o: &CalibrateOptions) -> crate::cost::Price {
    let mut total = Some(0.0);
    for &n in &o.ns {
        let mut s = scene.clone();
        s.particles.n = n;
        s.run.production = o.production;
        let native = super::predict_native_seconds(&s);
        let lammps = o.lmp.as_ref().map_or(Some(0.0), |_| {
            let mut p = s.clone();
            p.run.warmup = 0.0;
            p.run.production = LAMMPS_TIME;
            o.ranks.iter().map(|&np| super::predict_lammps_seconds(&p, Some(np))).sum()
        });
        total = total.zip(native).zip(lammps).map(|((t, a), b)| t + a + b);
    }
    crate::cost::Price {
        job: "plan --calibrate".into(),
        what: format!("N = {:?}, {} time units of warm-up and {} timed each", o.ns, scene.run.warmup, o.production),
        seconds: total,
        cheaper: "fewer N, a shorter calibrate_time, or a shorter run.warmup".into(),
    }
}

/// Measures a calibration of `scene`'s system (see the module docs).
pub fn calibrate(scene: &Scene, o: &CalibrateOptions) -> Result<Calibration> {
    let Some(system) = System::of(scene) else {
        crate::fail!("the planner models a circle with a thermal wall; this scene has none to calibrate");
    };
    if !(o.production.is_finite() && o.production > 0.0) {
        crate::fail!("{} = {}: allowed: a positive time", crate::error::opt("calibrate_time"), o.production);
    }
    price(scene, o).apply(o.pricing)?;
    let tc = scene.collisions.tc.unwrap_or(0.0);
    let mut cal = Calibration {
        format: FORMAT.into(),
        system,
        native: vec![],
        collapse: vec![],
        relaxation: vec![],
        lammps: vec![],
        tc_accuracy: vec![],
        tc_bias: vec![],
    };
    let say = |s: String| {
        if o.progress {
            eprintln!("granclust plan --calibrate: {s}");
        }
    };
    // The native warm-up's final state per N (none where it collapsed): LAMMPS starts there.
    let mut formed = std::collections::HashMap::new();
    for &n in &o.ns {
        if let Some(state) = native_points(scene, n, tc, o, &mut cal, &say)? {
            formed.insert(n, state);
        }
    }
    if let Some(lmp) = &o.lmp {
        for &n in &o.ns {
            for &np in &o.ranks {
                cal.lammps.push(lammps_point(scene, n, np, formed.get(&n), lmp, o, &say)?);
            }
        }
    }
    Ok(cal)
}

/// N's native points: a warm-up run from the scene's start (its collapse is a point too), then
/// a timed run from its final state, giving the cost and, when reliable, the relaxation time
/// and error bars. Returns the formed cluster's state file (none after a collapse).
fn native_points(
    scene: &Scene,
    n: usize,
    tc: f64,
    o: &CalibrateOptions,
    cal: &mut Calibration,
    say: &dyn Fn(String),
) -> Result<Option<PathBuf>> {
    let base = o.runs.join(format!("native-n{n}"));
    let warm_dir = base.join("warmup");
    let mut warm = scene.clone();
    warm.particles.n = n;
    warm.run.production = scene.run.warmup.max(scene.run.series_interval);
    warm.run.warmup = 0.0;
    warm.run.snapshots = false;
    let warm = warm.validated()?;
    say(format!("N = {n}: warm-up of {} time units", warm.run.production));
    let warm_opts = RunOptions { analyze: false, ..RunOptions::quiet(warm_dir.clone(), None, None) }
        .with_predicted_seconds(super::predict_native_seconds(&warm));
    match run_scene(&warm, &warm_opts) {
        Ok(_) => {}
        Err(e) if matches!(e.root(), Error::Engine(EngineError::Collapse { .. })) => {
            say(format!("N = {n}: {e}"));
            let Error::Engine(EngineError::Collapse { time, .. }) = e.root() else { unreachable!() };
            cal.collapse.push(CollapsePoint {
                n,
                tc,
                time: *time,
                source: format!("plan --calibrate, warm-up from the scene's start: {}", e.root()),
            });
            return Ok(None);
        }
        Err(e) => return Err(e),
    }
    let state = warm_dir.join("final_state.bin");
    let mut timed = warm.clone();
    timed.particles.placement = Placement::File(state.clone());
    timed.run.warmup = 0.0;
    timed.run.production = o.production;
    timed.run.snapshots = true;
    // The scene's own snapshot and series intervals: the timed run costs what a run of the
    // scene costs (snapshots every 1.5 time units made the N = 500 run 5 times dearer).
    let timed = timed.validated()?;
    say(format!("N = {n}: timed run of {} time units", o.production));
    let timed_opts = RunOptions { analyze: true, ..RunOptions::quiet(base.join("timed"), None, None) }
        .with_predicted_seconds(super::predict_native_seconds(&timed));
    let r = run_scene(&timed, &timed_opts)?;
    let s = &r.summary;
    let collisions = s.collisions.unwrap_or(0) as f64;
    let rate = collisions / s.simulated_time;
    let seconds = r.wall_seconds / s.simulated_time;
    say(format!("N = {n}: {rate:.4e} collisions per time unit, {seconds:.4e} s per time unit"));
    cal.native.push(NativePoint {
        n,
        tc,
        collisions_per_time_unit: rate,
        wall_seconds_per_time_unit: Some(seconds),
        elastic_fraction: (tc > 0.0 && collisions > 0.0)
            .then(|| s.tc_elastic_collisions.unwrap_or(0) as f64 / collisions),
        source: format!("plan --calibrate: {} time units after a warm-up of {}", o.production, warm.run.production),
    });
    if let Some(an) = &r.analysis {
        let get = |k: &str| an.estimates.get(k).filter(|e| e.reliable).map(|e| (e.value, e.error));
        match (get("relaxation_time"), get("sigma_over_R"), get("n_max_over_nc_com")) {
            (Some((tau, _)), Some((sg, sge)), Some((nm, nme))) => cal.relaxation.push(RelaxationPoint {
                n,
                relaxation_time: tau,
                production: s.production_time,
                sigma_relative_error: sge / sg,
                n_max_relative_error: nme / nm,
                source: format!("plan --calibrate: one run of {} time units", s.production_time),
            }),
            _ => say(format!(
                "N = {n}: h/k, σ or n_max not reliable after {} time units; no relaxation point (the planner uses the calibration's others)",
                s.production_time
            )),
        }
    }
    Ok(Some(state))
}

/// LAMMPS's cost at N on `np` ranks: a run of [`LAMMPS_TIME`] from the native warm-up's formed
/// cluster (or the scene's start when there is none).
fn lammps_point(
    scene: &Scene,
    n: usize,
    np: u32,
    formed: Option<&PathBuf>,
    lmp: &std::path::Path,
    o: &CalibrateOptions,
    say: &dyn Fn(String),
) -> Result<LammpsPoint> {
    let mut probe = scene.clone();
    probe.particles.n = n;
    if let Some(state) = formed {
        probe.particles.placement = Placement::File(state.clone());
    }
    probe.run.warmup = 0.0;
    probe.run.production = LAMMPS_TIME;
    probe.run.series_interval = LAMMPS_TIME / 10.0;
    probe.run.snapshot_interval = LAMMPS_TIME;
    probe.run.snapshots = false;
    let probe = probe.validated()?;
    let from = if formed.is_some() { "the native warm-up's final state" } else { "the scene's start" };
    say(format!("LAMMPS N = {n}, {np} rank(s): timed run of {LAMMPS_TIME} time units from {from}"));
    let mut lo = LammpsRunOptions::quiet(o.runs.join(format!("lammps-n{n}-np{np}")), lmp.to_path_buf());
    lo.np = Some(np);
    lo.checkpoint_interval = Some(0.0);
    lo.predicted_wall_clock_seconds = super::predict_lammps_seconds(&probe, lo.np);
    let out = run_lammps(&probe, &lo)?;
    let Some(core) = out.summary.lammps.as_ref().and_then(|l| l.core_ns_per_atom_step) else {
        return Err(crate::failed!("LAMMPS N = {n}, {np} rank(s): no loop time in log.lammps"));
    };
    let ns_per = core / np as f64;
    say(format!("LAMMPS N = {n}, {np} rank(s): {ns_per:.0} ns per atom-step"));
    Ok(LammpsPoint {
        n,
        kn: scene.lammps.kn,
        steps_per_contact: scene.lammps.steps_per_contact,
        ranks: np,
        ns_per_atom_step: ns_per,
        source: format!("plan --calibrate: {LAMMPS_TIME} time units from {from}"),
    })
}

/// Measures a calibration into `out` (under its lock): the runs in `out/runs`,
/// `out/calibration.toml` and the directory's README; returns the file's path.
pub fn calibrate_into(scene: &Scene, out: &std::path::Path, o: &CalibrateOptions) -> Result<PathBuf> {
    let _lock = crate::io::lock::DirLock::acquire(out, "plan --calibrate", false)?;
    let cal = calibrate(scene, o)?;
    let file = out.join("calibration.toml");
    crate::io::atomic::write(&file, cal.to_toml().as_bytes())?;
    crate::record::readme::write_dir_readme(out, crate::record::readme::DirKind::Calibration)?;
    Ok(file)
}
