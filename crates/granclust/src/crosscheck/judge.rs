//! Judging the two sides: the Grossman theory on the profile's bins, the profile compared bin
//! by bin and the scalars one by one under their derived model errors, and the report that
//! says what was compared.

use super::request::RunPlan;
use super::sides::{SCALARS, Scenes, Side};
use super::{BIN_Z_MARGIN, CrossCheckOptions};
use crate::compare::compare;
use crate::error::Result;
use crate::record::crosscheck::{Compared, CrossCheckReport, ProfileComparisonRow};
use crate::record::model_errors::ModelErrors;
use crate::record::verdict::{Measured, Outcome, Verdict};
use crate::theory::constitutive::Grossman;
use crate::theory::hydrostatic;

/// A verdict under a derived relative model error; with none derived the difference cannot be
/// judged, and the verdict is inconclusive (its model error NaN).
fn judged(quantity: &str, a: Measured, b: Measured, z: f64, model: Option<f64>) -> Verdict {
    let mut v = compare(quantity, a, b, z, model.unwrap_or(0.0), 0.0);
    if model.is_none() {
        v.model_error = f64::NAN;
        v.outcome = Outcome::Inconclusive;
    }
    v
}

/// The profiles bin by bin (box frame): one row of `crosscheck.csv` each, and how many bins
/// disagree (at z + [`BIN_Z_MARGIN`]) and how many are inconclusive.
pub(super) fn compare_profiles(
    native: &Side,
    lammps: Option<&Side>,
    mids: &[f64],
    theory: &[f64],
    z: f64,
    model: Option<f64>,
) -> (Vec<ProfileComparisonRow>, usize, usize) {
    let (mut bad, mut unsure) = (0, 0);
    let mut rows = vec![];
    for (k, nat) in native.bins.iter().enumerate() {
        let mut row = ProfileComparisonRow {
            r_mid_over_r: mids[k],
            n_over_nc_native: nat.value,
            n_over_nc_native_error: nat.error,
            n_over_nc_theory_grossman: theory[k],
            agree: "no_lammps".into(),
            ..Default::default()
        };
        if let Some(l) = lammps {
            let lb = l.bins[k];
            let v = judged("bin", *nat, lb, z + BIN_Z_MARGIN, model);
            match v.outcome {
                Outcome::Disagree => bad += 1,
                Outcome::Inconclusive => unsure += 1,
                Outcome::Agree => {}
            }
            row.n_over_nc_lammps = Some(lb.value);
            row.n_over_nc_lammps_error = Some(lb.error);
            row.native_minus_lammps = Some(v.difference);
            row.combined_error = Some(v.combined_error);
            row.model_error = Some(v.model_error);
            row.error_multiplier = Some(v.error_multiplier);
            row.agree = match v.outcome {
                Outcome::Agree => "true",
                Outcome::Disagree => "false",
                Outcome::Inconclusive => "inconclusive",
            }
            .into();
        }
        rows.push(row);
    }
    (rows, bad, unsure)
}

/// The scalar verdicts: n_max, σ, h/k, mean T and the energy input rate.
pub(super) fn scalar_verdicts(native: &Side, lammps: &Side, z: f64, model: &ModelErrors) -> Vec<Verdict> {
    SCALARS.iter().map(|q| judged(q, native.scalars[*q], lammps.scalars[*q], z, model.relative(q))).collect()
}

/// What judging found: the theory on the bin centres, the profile's rows and counts, the
/// scalar verdicts.
pub(super) struct Judgement {
    pub(super) mids: Vec<f64>,
    pub(super) theory: hydrostatic::Profile,
    pub(super) rows: Vec<ProfileComparisonRow>,
    pub(super) bins_disagreeing: usize,
    pub(super) bins_inconclusive: usize,
    pub(super) verdicts: Vec<Verdict>,
}

/// Judges the native side against LAMMPS (when it ran) and puts the theory beside both.
pub(super) fn judge(
    scenes: &Scenes,
    native: &Side,
    lammps: Option<&Side>,
    z: f64,
    model: &ModelErrors,
) -> Result<Judgement> {
    let scene = &scenes.native;
    let f = crate::theory::mean_density_over_close_packing(scene.particles.n, scenes.radius, scene.particles.diameter);
    let g = Grossman::from_system(scenes.radius / scene.particles.diameter, scene.collisions.restitution);
    let mids: Vec<f64> = native.first.profile.iter().map(|b| 0.5 * (b.r_lo + b.r_hi)).collect();
    let theory = hydrostatic::shoot(&g, f, &mids)?;
    let (rows, bins_disagreeing, bins_inconclusive) =
        compare_profiles(native, lammps, &mids, &theory.density, z, model.relative("density"));
    let verdicts = lammps.map_or_else(Vec::new, |l| scalar_verdicts(native, l, z, model));
    Ok(Judgement { mids, theory, rows, bins_disagreeing, bins_inconclusive, verdicts })
}

/// What the LAMMPS side was, for the report: its runs' realised wall temperature and whether it ran.
pub(super) struct LammpsFacts {
    pub(super) ran: bool,
    pub(super) seeds: usize,
    pub(super) wall_per_time: Option<f64>,
    pub(super) realized: Option<(f64, f64)>,
}

/// The report of a judged cross-check (`crosscheck.json`).
pub(super) fn report(
    a: &CrossCheckOptions,
    plan: &RunPlan,
    scenes: &Scenes,
    native: &Side,
    lammps: &LammpsFacts,
    j: Judgement,
    model: ModelErrors,
) -> (CrossCheckReport, Judgement) {
    let scene = &scenes.native;
    let disagree = j.verdicts.iter().any(|v| v.outcome == Outcome::Disagree) || j.bins_disagreeing > 0;
    let inconclusive = j.verdicts.iter().any(|v| v.outcome == Outcome::Inconclusive) || j.bins_inconclusive > 0;
    let production_needed = j
        .verdicts
        .iter()
        .filter(|v| v.outcome == Outcome::Inconclusive)
        .flat_map(|v| [v.a.production_needed, v.b.production_needed])
        .flatten()
        .fold(None, |m: Option<f64>, t| Some(m.map_or(t, |m| m.max(t))));
    let outcome = if disagree {
        Outcome::Disagree
    } else if inconclusive {
        Outcome::Inconclusive
    } else {
        Outcome::Agree
    };
    let compared = lammps.ran.then(|| {
        let l = scenes.lammps_as_run();
        Compared {
            n: scene.particles.n,
            lammps_kn: l.lammps.kn,
            lammps_steps_per_contact: l.lammps.steps_per_contact,
            lammps_wall: l.lammps.wall_name(),
            typical_overlap_over_d: crate::lammps::deck::build(l).map_or(f64::NAN, |d| d.contact.typical_overlap),
            native_production: scene.run.production,
            lammps_production: l.run.production,
            lammps_realized_wall_temperature_over_t0: lammps.realized.map(|r| r.0),
            lammps_realized_wall_temperature_over_t0_error: lammps.realized.map(|r| r.1),
        }
    });
    let several = |d: &Vec<std::path::PathBuf>| if d.len() > 1 { d.clone() } else { vec![] };
    let report = CrossCheckReport {
        lammps: lammps.ran,
        verdicts: j.verdicts.clone(),
        profile_bins_disagreeing: j.bins_disagreeing,
        profile_bins: native.first.profile.len(),
        z: a.z,
        theory_grossman_n_max_over_nc: j.theory.n_max_over_nc,
        native_wall_seconds_per_time_unit: native.wall_per_time,
        lammps_wall_seconds_per_time_unit: lammps.wall_per_time,
        agree: !disagree,
        outcome,
        profile_bins_inconclusive: j.bins_inconclusive,
        seeds: if a.native_dirs.is_empty() { a.seeds } else { a.native_dirs.len() },
        production_needed,
        model_errors: Some(model),
        native_dir: a.native_dirs.first().cloned(),
        native_dirs: several(&a.native_dirs),
        lammps_dir: a.lammps_dirs.first().cloned(),
        lammps_dirs: several(&a.lammps_dirs),
        lammps_seeds: lammps.seeds,
        native_tc: scene.collisions.tc,
        same_start: plan.same_start(),
        compared,
    };
    (report, j)
}
