//! Model errors of the soft-disk LAMMPS stand-in, derived from the trade-off study's stored
//! measurements (`tradeoff.csv`): a stiffness term fitted against the contacts' typical overlap
//! and a thermal-wall term, each a 2σ upper bound on the systematic difference it measures.
//!
//! For every quantity q the trade-off study stores, per LAMMPS run i, the relative difference
//! y_i = q_i/q_ref − 1 from a native reference 20 times longer (`REFERENCE_LENGTH`), with its
//! error σ_i. Two sources are separated:
//! - **stiffness** (the grid over kn and n_c, one wall): a weighted straight line
//!   y = a + c·δ through the runs' typical overlaps δ = 1.33 √(T0/kn)/d (docs/physics.md §5). A
//!   soft contact packs disks closer by about δ, so the difference vanishes with δ; the term at
//!   the scene's own δ is (|c| + 2σ_c)·δ, which shrinks as kn grows;
//! - **wall**: for the grid's own wall, the line's intercept a (the wall at infinite stiffness,
//!   measured by every grid run): |a| + 2σ_a; for another wall, the wall study's run with the
//!   scene's wall (one run per wall at the grid's kn), its stiffness part c·δ taken out:
//!   |y_w − c δ_w| + 2σ. The reference's own error enters both in quadrature.
//!
//! A wall measured also by long native-against-LAMMPS comparisons (`data/wall_runs.csv`,
//! `compare::wall_runs`) has its offset pooled from the trade-off study's and theirs, each
//! with its own run's c·δ removed: one short N = 150 run and several of many relaxation times.
//!
//! The model error allowed is their sum (each already a 2σ bound, so the sum is conservative).
//! Error bars are scaled by the Birge ratio √(χ²/dof) when the line fits worse than its bars.

use super::{stiffness, wall_runs};
use crate::error::Result;
use crate::record::model_errors::{ModelError, ModelErrors, QUANTITIES};
use crate::record::tradeoff::{self, TradeoffRow as Row};
use crate::record::wall_runs::WallRun;
use crate::scene::Scene;
use std::fmt::Write;
use std::path::Path;

/// A weighted straight line y = a + c x: (a, c, σ_a, σ_c, χ²/dof), errors Birge-scaled.
pub fn fit_line(points: &[(f64, f64, f64)]) -> Option<(f64, f64, f64, f64, f64)> {
    if points.len() < 3 {
        return None;
    }
    let (mut s, mut sx, mut sxx, mut sy, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, e) in points {
        let w = 1.0 / (e * e);
        s += w;
        sx += w * x;
        sxx += w * x * x;
        sy += w * y;
        sxy += w * x * y;
    }
    let det = s * sxx - sx * sx;
    if det.is_nan() || det <= 0.0 {
        return None;
    }
    let c = (s * sxy - sx * sy) / det;
    let a = (sxx * sy - sx * sxy) / det;
    let chi2: f64 = points.iter().map(|&(x, y, e)| ((y - a - c * x) / e).powi(2)).sum();
    let per_dof = chi2 / (points.len() - 2) as f64;
    let scale = per_dof.max(1.0);
    Some((a, c, (scale * sxx / det).sqrt(), (scale * s / det).sqrt(), per_dof))
}

/// The relative difference of `row` from the reference for one quantity: (y, σ_y).
fn relative(row: &Row, reference: &Row, value: &str, error: &str) -> Option<(f64, f64)> {
    if value == "profile_mean_relative_shift" {
        return Some((row.value(value)?, row.value(error)?)).filter(|p| p.1 > 0.0);
    }
    let (q, e, r) = (row.value(value)?, row.value(error)?, reference.value(value)?);
    (r != 0.0 && e > 0.0).then(|| (q / r - 1.0, e / r.abs()))
}

/// The reference's own relative error for one quantity (0 for the profile shift, whose rows
/// carry both sides' errors).
fn reference_error(reference: &Row, value: &str, error: &str) -> f64 {
    if value == "profile_mean_relative_shift" {
        return 0.0;
    }
    match (reference.value(value), reference.value(error)) {
        (Some(r), Some(e)) if r != 0.0 => e / r.abs(),
        _ => 0.0,
    }
}

/// The trade-off table's rows the derivation reads: the native reference, the LAMMPS grid over
/// kn and n_c (one wall), and the wall study's rows. Where the table holds a `stiffness` study
/// (long runs over kn with one wall and their own long reference; `compare::stiffness`) of the
/// scene's wall, that study is the grid.
struct Measurements<'a> {
    reference: &'a Row,
    grid: Vec<&'a Row>,
    walls: Vec<&'a Row>,
    /// The grid's one wall.
    grid_wall: String,
    /// The grid's study: `lammps` or `stiffness`.
    grid_study: &'static str,
}

impl<'a> Measurements<'a> {
    /// The rows of `rows` for a scene with wall `want_wall`, refused (naming `table`) without a
    /// reference, with fewer than three grid rows or a grid of several walls.
    fn of(rows: &'a [Row], table: &str) -> Result<Measurements<'a>> {
        let walls: Vec<&Row> = rows.iter().filter(|r| r.study == "wall").collect();
        let regenerate = "regenerate it with `granclust tradeoff --only lammps,wall`";
        let reference = rows.iter().find(|r| r.study == "reference").ok_or_else(|| {
            crate::err!(
                "{table}: no `reference` row (the native run the LAMMPS rows are measured against); {regenerate}"
            )
        })?;
        let grid: Vec<&Row> = rows.iter().filter(|r| r.study == "lammps").collect();
        if grid.len() < 3 {
            crate::fail!(
                "{table}: {} rows of the `lammps` study, at least 3 needed to fit the stiffness term; {regenerate}",
                grid.len()
            );
        }
        let grid_walls: std::collections::BTreeSet<&str> =
            grid.iter().filter_map(|r| r.lammps_wall.as_deref()).collect();
        if grid_walls.len() != 1 {
            crate::fail!(
                "{table}: the `lammps` rows must share one `lammps_wall` (found {:?}); {regenerate}",
                grid_walls
            );
        }
        let grid_wall = grid_walls.iter().next().copied().unwrap_or_default().to_string();
        Ok(Measurements { reference, grid, walls, grid_wall, grid_study: "lammps" })
    }

    /// The `stiffness` study of wall `want_wall`, when the table holds at least 3 of its runs
    /// and its reference.
    fn stiffness_study(rows: &'a [Row], want_wall: &str) -> Option<Measurements<'a>> {
        let grid: Vec<&Row> = rows
            .iter()
            .filter(|r| r.study == stiffness::STUDY && r.lammps_wall.as_deref() == Some(want_wall))
            .collect();
        let reference = rows.iter().find(|r| r.study == stiffness::REFERENCE)?;
        let walls = rows.iter().filter(|r| r.study == "wall").collect();
        (grid.len() >= 3).then(|| Measurements {
            reference,
            grid,
            walls,
            grid_wall: want_wall.to_string(),
            grid_study: stiffness::STUDY,
        })
    }

    /// Where the scene lies outside what was measured.
    fn notes(&self, scene: &Scene, overlap: f64, want_wall: &str) -> Vec<String> {
        let mut notes = vec![];
        let kns: Vec<f64> = self.grid.iter().filter_map(|r| r.value("kn")).collect();
        let (lo, hi) = kns.iter().fold((f64::INFINITY, 0.0f64), |(l, h), &k| (l.min(k), h.max(k)));
        if scene.lammps.kn < lo || scene.lammps.kn > hi {
            notes.push(format!(
                "lammps.kn = {:e} lies outside the measured {lo:e} to {hi:e}: the stiffness term is the fitted line extrapolated to δ/d = {overlap:.4}",
                scene.lammps.kn
            ));
        }
        let ncs: Vec<f64> = self.grid.iter().filter_map(|r| r.value("steps_per_contact")).collect();
        let nc_lo = ncs.iter().copied().fold(f64::INFINITY, f64::min);
        if scene.lammps.steps_per_contact < nc_lo {
            notes.push(format!(
                "lammps.steps_per_contact = {} is below the smallest measured ({nc_lo}): time-step errors there are not in the model error",
                scene.lammps.steps_per_contact
            ));
        }
        if self.wall_row(want_wall).is_none() && self.grid_wall != want_wall {
            notes.push(format!(
                "no wall-study row for `{want_wall}`: the wall term is the largest over the measured walls of its kind"
            ));
        }
        notes
    }

    /// The wall study's row of `wall`, if it measured it.
    fn wall_row(&self, wall: &str) -> Option<&'a Row> {
        self.walls.iter().copied().find(|r| r.lammps_wall.as_deref() == Some(wall))
    }
}

/// Derives every quantity's model error for `scene` from the trade-off rows and the long
/// comparisons of walls (`runs`; none leaves the trade-off study's own wall offsets).
pub fn derive(rows: &[Row], runs: &[WallRun], scene: &Scene, table: &str) -> Result<ModelErrors> {
    let want_wall = scene.lammps.wall_name();
    let m = Measurements::of(rows, table)?;
    let long = Measurements::stiffness_study(rows, &want_wall);
    let deck = crate::lammps::deck::build(scene).map_err(|e| crate::err!("{e}"))?;
    let overlap = deck.contact.typical_overlap;
    let notes = long.as_ref().unwrap_or(&m).notes(scene, overlap, &want_wall);
    // Each quantity from the long stiffness study where it measured it, else the grid.
    let quantities = QUANTITIES
        .iter()
        .filter_map(|&(name, value, error)| {
            let q = (name, value, error);
            long.as_ref()
                .and_then(|l| quantity(l, runs, q, overlap, &want_wall))
                .or_else(|| quantity(&m, runs, q, overlap, &want_wall))
        })
        .collect();
    Ok(ModelErrors { table: table.into(), quantities, notes })
}

/// One quantity's model error: the stiffness line through the grid, the wall's offset (the
/// line's intercept for the grid's own wall, else the wall study's row with its stiffness part
/// removed), pooled with the long comparisons of that wall; `None` where the table cannot
/// constrain it.
fn quantity(
    m: &Measurements,
    runs: &[WallRun],
    (name, value, error): (&str, &str, &str),
    overlap: f64,
    want_wall: &str,
) -> Option<ModelError> {
    let reference = m.reference;
    let points: Vec<(f64, f64, f64)> = m
        .grid
        .iter()
        .filter_map(|r| {
            let (y, e) = relative(r, reference, value, error)?;
            Some((r.value("typical_overlap_over_d")?, y, e))
        })
        .collect();
    let (a, c, sa, sc, chi2) = fit_line(&points)?;
    let ref_err = reference_error(reference, value, error);
    let wall_bound = |r: &Row| -> Option<(f64, f64, f64)> {
        // An exact-wall row that recorded its stream's realised temperature has it divided
        // out, as the long runs do (compare::wall_runs).
        let realized = (
            r.value("lammps_realized_wall_temperature_over_T0").unwrap_or(f64::NAN),
            r.value("lammps_realized_wall_temperature_over_T0_error").unwrap_or(f64::NAN),
        );
        let (y, e) = wall_runs::divide_out(name, relative(r, reference, value, error)?, realized);
        let x = r.value("typical_overlap_over_d").unwrap_or(0.0);
        let off = y - c * x;
        let err = (e * e + (x * sc).powi(2) + ref_err * ref_err).sqrt();
        Some((off, err, off.abs() + 2.0 * err))
    };
    // The grid's own wall is measured by every run of the grid: the line's intercept (the
    // grid's wall at infinite stiffness) is its offset. Another wall is one run of the wall
    // study, its stiffness part c·δ removed.
    let (row_label, wall) = if want_wall == m.grid_wall {
        let err = (sa * sa + ref_err * ref_err).sqrt();
        let what = if m.grid_study == "lammps" { "grid" } else { m.grid_study };
        (format!("{want_wall}: intercept of the {} {what} runs", points.len()), Some((a, err, a.abs() + 2.0 * err)))
    } else {
        match m.wall_row(want_wall) {
            Some(r) => (r.label.clone(), wall_bound(r)),
            None => {
                let kind = if want_wall == "exact" { "exact" } else { "layer" };
                m.walls
                    .iter()
                    .filter(|r| r.lammps_wall.as_deref().is_some_and(|w| w.starts_with(kind)))
                    .filter_map(|r| Some((r.label.clone(), wall_bound(r)?)))
                    .max_by(|p, q| p.1.2.total_cmp(&q.1.2))
                    .map_or((String::new(), None), |(l, b)| (l, Some(b)))
            }
        }
    };
    let (offset, offset_error, wall_term) = wall?;
    let long: Vec<&WallRun> = runs.iter().filter(|r| r.lammps_wall == want_wall && r.quantity == name).collect();
    let (offset, offset_error, wall_term, row_label) = if long.is_empty() {
        (offset, offset_error, wall_term, row_label)
    } else {
        pooled_with_long_runs(&long, (offset, offset_error), (c, sc), &row_label)?
    };
    let stiffness_term = (c.abs() + 2.0 * sc) * overlap;
    Some(ModelError {
        quantity: name.into(),
        model_error_relative: stiffness_term + wall_term,
        stiffness_term,
        stiffness_slope_per_overlap: c,
        stiffness_slope_error: sc,
        stiffness_intercept: a,
        stiffness_fit_chi2_per_dof: chi2,
        stiffness_runs: points.len(),
        typical_overlap_over_d: overlap,
        wall_term,
        wall_row: row_label.clone(),
        wall_offset: offset,
        wall_offset_error: offset_error,
        wall_runs: long.len(),
        source: format!(
            "stiffness: line through {} `{}` rows, c = {c:+.3} ± {sc:.3} per unit δ/d (χ²/dof {chi2:.2}), (|c| + 2σ)·{overlap:.4} = {:.2} %; wall: row `{row_label}`, {:+.2} % ± {:.2} % after c·δ, |·| + 2σ = {:.2} %",
            points.len(),
            m.grid_study,
            100.0 * stiffness_term,
            100.0 * offset,
            100.0 * offset_error,
            100.0 * wall_term
        ),
    })
}

/// The wall's offset pooled with the long comparisons of that wall (each an offset once its
/// own c·δ is removed; compare::wall_runs): (offset, error, |offset| + 2σ, the row's label).
fn pooled_with_long_runs(
    long: &[&WallRun],
    (offset, offset_error): (f64, f64),
    (c, sc): (f64, f64),
    row_label: &str,
) -> Option<(f64, f64, f64, String)> {
    let mut points = vec![(offset, offset_error)];
    points.extend(long.iter().map(|r| {
        let x = r.typical_overlap_over_d;
        let (y, e) = r.stream_corrected();
        (y - c * x, e.hypot(x * sc))
    }));
    let (mean, e, chi2) = wall_runs::pool(&points)?;
    let mut ns: Vec<usize> = long.iter().map(|r| r.n).collect();
    ns.sort_unstable();
    ns.dedup();
    let ns: Vec<String> = ns.iter().map(|n| n.to_string()).collect();
    let label = format!(
        "{row_label} pooled with {} long run{} at N = {} (χ²/dof {chi2:.2})",
        long.len(),
        if long.len() == 1 { "" } else { "s" },
        ns.join(", ")
    );
    Some((mean, e, mean.abs() + 2.0 * e, label))
}

/// The model-error table: each allowed difference and the stored measurements it comes from.
pub fn markdown(me: &ModelErrors) -> String {
    let mut m = format!(
        "\n## Model errors\n\nThe systematic difference allowed between the soft-disk LAMMPS model and the hard-disk engine, a column of its own beside the statistical error. Each is derived from stored measurements, `{}`: the trade-off study's (the report is docs/validation/tradeoff.md; regenerate its table with `granclust tradeoff --only lammps,wall` and pass it as `--model-errors FILE`) and long cross-checks of the thermal wall (`--wall-runs FILE`): a stiffness term, a straight line fitted to the LAMMPS grid's relative differences against the contacts' typical overlap δ/d (so it shrinks as kn grows), evaluated at this scene's δ/d as (|c| + 2σ_c)·δ; plus a wall term, |offset| + 2σ, where the offset is the line's intercept when the scene has the grid's wall (every grid run measures it), else the wall-study run with this scene's wall, its stiffness part c·δ removed; where long native-against-LAMMPS comparisons of the scene's wall are stored (`wall_runs.csv`, written by `granclust model-errors --collect`), their offsets, each with its own run's c·δ removed, are pooled with it by inverse-variance weights (the error Birge-scaled). Both are 2σ upper bounds; the trade-off scene (N = 150) is small, so where its runs cannot resolve a difference the bound is their statistical reach, and longer trade-off runs tighten it.\n\n\
         | quantity | model error | stiffness term | slope c per δ/d | wall term (row) | wall offset |\n| --- | --- | --- | --- | --- | --- |\n",
        me.table
    );
    for q in &me.quantities {
        let _ = writeln!(
            m,
            "| {} | {:.2} % | {:.2} % at δ/d = {:.4} | {:+.3} ± {:.3} ({} runs, χ²/dof {:.2}) | {:.2} % (`{}`) | {:+.2} % ± {:.2} % |",
            if q.quantity == "density" { "density per bin" } else { q.quantity.as_str() },
            100.0 * q.model_error_relative,
            100.0 * q.stiffness_term,
            q.typical_overlap_over_d,
            q.stiffness_slope_per_overlap,
            q.stiffness_slope_error,
            q.stiffness_runs,
            q.stiffness_fit_chi2_per_dof,
            100.0 * q.wall_term,
            q.wall_row,
            100.0 * q.wall_offset,
            100.0 * q.wall_offset_error
        );
    }
    let missing: Vec<&str> = QUANTITIES.iter().map(|q| q.0).filter(|s| me.relative(s).is_none()).collect();
    if !missing.is_empty() {
        let _ = writeln!(m, "\nNot derivable from the table (verdict inconclusive): {}.", missing.join(", "));
    }
    for n in &me.notes {
        let _ = writeln!(m, "\nNote: {n}.");
    }
    m
}

/// The model errors for `scene` from `table` (a tradeoff.csv) and `wall_runs` (a
/// wall_runs.csv), each the embedded one when not given.
pub fn for_scene(scene: &Scene, table: Option<&Path>, wall_runs: Option<&Path>) -> Result<ModelErrors> {
    let (rows, t) = match table {
        Some(p) => (tradeoff::read(p)?, p.display().to_string()),
        None => (tradeoff::embedded()?, tradeoff::EMBEDDED_SOURCE.to_string()),
    };
    let (runs, w) = match wall_runs {
        Some(p) => (crate::record::wall_runs::read(p)?, p.display().to_string()),
        None => {
            (crate::record::wall_runs::embedded()?, crate::record::wall_runs::EMBEDDED_WALL_RUNS_SOURCE.to_string())
        }
    };
    // Errors name the trade-off table they are about; the report names both sources.
    let mut me = derive(&rows, &runs, scene, &t)?;
    me.table = format!("{t} and {w}");
    Ok(me)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row with the given columns (the rest empty), read as the table's reader reads it.
    fn row(pairs: &[(&str, String)]) -> Row {
        let head: Vec<&str> = pairs.iter().map(|p| p.0).collect();
        let cells: Vec<&str> = pairs.iter().map(|p| p.1.as_str()).collect();
        tradeoff::parse(&format!("{}\n{}\n", head.join(","), cells.join(",")), "test").unwrap().remove(0)
    }

    /// A synthetic table: LAMMPS T = T_ref (1 + a + c δ) exactly, errors `e`.
    fn synthetic(a: f64, c: f64, wall_offset: f64) -> Vec<Row> {
        let t_ref = 0.74;
        let mut rows = vec![row(&[
            ("study", "reference".into()),
            ("label", "native engine (reference)".into()),
            ("mean_temperature_over_T0", format!("{t_ref}")),
            ("mean_temperature_over_T0_error", "0".into()),
        ])];
        for kn in [1e3f64, 1e4, 1e5, 1e6] {
            let d = 1.33 * (1.0 / kn).sqrt();
            rows.push(row(&[
                ("study", "lammps".into()),
                ("label", format!("kn{kn}")),
                ("kn", format!("{kn}")),
                ("steps_per_contact", "50".into()),
                ("typical_overlap_over_d", format!("{d}")),
                ("lammps_wall", "layer w=2 damping=1".into()),
                ("mean_temperature_over_T0", format!("{}", t_ref * (1.0 + a + c * d))),
                ("mean_temperature_over_T0_error", format!("{}", t_ref * 1e-3)),
            ]));
        }
        let d5 = 1.33 * (1.0 / 1e5f64).sqrt();
        rows.push(row(&[
            ("study", "wall".into()),
            ("label", "exact".into()),
            ("typical_overlap_over_d", format!("{d5}")),
            ("lammps_wall", "exact".into()),
            ("mean_temperature_over_T0", format!("{}", t_ref * (1.0 + wall_offset + c * d5))),
            ("mean_temperature_over_T0_error", format!("{}", t_ref * 1e-3)),
        ]));
        rows
    }

    fn scene(kn: f64, exact: bool) -> Scene {
        let mut s = crate::scene::Scene::tradeoff_scene();
        s.lammps.kn = kn;
        if exact {
            s.lammps.wall = crate::scene::LammpsWall::Exact;
        }
        s
    }

    /// A long exact-wall stiffness study beside the synthetic grid: T_long (1 + a_l + c_l δ).
    fn with_stiffness_study(mut rows: Vec<Row>, a_l: f64, c_l: f64) -> Vec<Row> {
        let t_ref = 0.75;
        rows.push(row(&[
            ("study", stiffness::REFERENCE.into()),
            ("label", "native engine (stiffness reference)".into()),
            ("mean_temperature_over_T0", format!("{t_ref}")),
            ("mean_temperature_over_T0_error", "0".into()),
        ]));
        for kn in [1e3f64, 1e4, 1e5] {
            let d = 1.33 * (1.0 / kn).sqrt();
            rows.push(row(&[
                ("study", stiffness::STUDY.into()),
                ("label", format!("long kn{kn}")),
                ("kn", format!("{kn}")),
                ("typical_overlap_over_d", format!("{d}")),
                ("lammps_wall", "exact".into()),
                ("mean_temperature_over_T0", format!("{}", t_ref * (1.0 + a_l + c_l * d))),
                ("mean_temperature_over_T0_error", format!("{}", t_ref * 1e-3)),
            ]));
        }
        rows
    }

    #[test]
    fn a_stiffness_study_of_the_scenes_wall_replaces_the_grid_for_what_it_measured() {
        let rows = with_stiffness_study(synthetic(-0.004, 0.5, 0.002), 0.001, -0.2);
        let t = |m: &ModelErrors, q: &str| m.quantities.iter().find(|x| x.quantity == q).cloned();
        // Exact wall: the study's line and intercept, its own reference.
        let exact = derive(&rows, &[], &scene(1e5, true), "synthetic").unwrap();
        let te = t(&exact, "mean_temperature_over_T0").unwrap();
        approx::assert_relative_eq!(te.stiffness_slope_per_overlap, -0.2, max_relative = 1e-9);
        approx::assert_relative_eq!(te.stiffness_intercept, 0.001, max_relative = 1e-9);
        approx::assert_relative_eq!(te.wall_offset, 0.001, max_relative = 1e-9);
        assert_eq!(te.stiffness_runs, 3);
        assert!(te.wall_row.contains("intercept of the 3 stiffness runs"), "{}", te.wall_row);
        // The layer wall it did not measure: the grid as before.
        let layer = derive(&rows, &[], &scene(1e5, false), "synthetic").unwrap();
        let tl = t(&layer, "mean_temperature_over_T0").unwrap();
        approx::assert_relative_eq!(tl.stiffness_slope_per_overlap, 0.5, max_relative = 1e-9);
        assert_eq!(tl.stiffness_runs, 4);
    }

    #[test]
    fn the_line_recovers_slope_and_intercept() {
        let pts: Vec<(f64, f64, f64)> = (0..5).map(|i| (i as f64, 0.5 + 2.0 * i as f64, 0.1)).collect();
        let (a, c, sa, sc, chi2) = fit_line(&pts).unwrap();
        approx::assert_relative_eq!(a, 0.5, epsilon = 1e-12);
        approx::assert_relative_eq!(c, 2.0, epsilon = 1e-12);
        // σ_c = σ/√(Σ(x − x̄)²) = 0.1/√10 for x = 0..4; σ_a = σ √(Σx²/(n Σ(x − x̄)²)) = 0.1 √(30/50).
        approx::assert_relative_eq!(sc, 0.1 / 10f64.sqrt(), max_relative = 1e-12);
        approx::assert_relative_eq!(sa, 0.1 * (30.0f64 / 50.0).sqrt(), max_relative = 1e-12);
        assert!(chi2 < 1e-20);
        assert!(fit_line(&pts[..2]).is_none(), "two points leave no degree of freedom");
    }

    #[test]
    fn the_stiffness_term_shrinks_as_kn_grows_and_the_wall_term_is_the_rows_offset() {
        let rows = synthetic(-0.004, 0.5, 0.002);
        let soft = derive(&rows, &[], &scene(1e4, true), "synthetic").unwrap();
        let stiff = derive(&rows, &[], &scene(1e6, true), "synthetic").unwrap();
        let t =
            |m: &ModelErrors| m.quantities.iter().find(|q| q.quantity == "mean_temperature_over_T0").unwrap().clone();
        let (ts, th) = (t(&soft), t(&stiff));
        approx::assert_relative_eq!(ts.stiffness_slope_per_overlap, 0.5, max_relative = 1e-9);
        approx::assert_relative_eq!(ts.stiffness_intercept, -0.004, max_relative = 1e-9);
        // δ ∝ kn^(-1/2): 100 times stiffer, a tenth of the term.
        approx::assert_relative_eq!(ts.stiffness_term / th.stiffness_term, 10.0, max_relative = 1e-9);
        // The exact row's offset with c·δ removed is the 0.2 % put in; its error is the row's
        // 0.1 % and the slope's error at the row's δ in quadrature (the reference's error is 0).
        approx::assert_relative_eq!(ts.wall_offset, 0.002, max_relative = 1e-6);
        let d5 = 1.33 / 1e5f64.sqrt();
        let err = (1e-6 + (d5 * ts.stiffness_slope_error).powi(2)).sqrt();
        approx::assert_relative_eq!(ts.wall_offset_error, err, max_relative = 1e-9);
        approx::assert_relative_eq!(ts.wall_term, 0.002 + 2.0 * err, max_relative = 1e-6);
        approx::assert_relative_eq!(ts.model_error_relative, ts.stiffness_term + ts.wall_term, max_relative = 1e-12);
        assert_eq!(ts.wall_row, "exact");
        // Only T is in the synthetic table; every other quantity is left out, not invented.
        assert_eq!(soft.quantities.len(), 1);
        assert!(soft.notes.is_empty(), "{:?}", soft.notes);
    }

    #[test]
    fn a_wall_row_with_its_streams_temperature_has_it_divided_out() {
        // The exact row measured T 0.2 % off (after c·δ) with a stream that realised 0.99 T0:
        // T scales with the wall's temperature, so its offset is (1 + y)/0.99 − 1, and the
        // stream's error joins the row's in quadrature.
        let mut rows = synthetic(-0.004, 0.5, 0.002);
        let alone = derive(&rows, &[], &scene(1e5, true), "synthetic").unwrap().quantities[0].clone();
        let exact = rows.iter_mut().find(|r| r.study == "wall").unwrap();
        exact.lammps_realized_wall_temperature_over_t0 = Some(0.99);
        exact.lammps_realized_wall_temperature_over_t0_error = Some(0.003);
        let t = derive(&rows, &[], &scene(1e5, true), "synthetic").unwrap().quantities[0].clone();
        let d5 = 1.33 / 1e5f64.sqrt();
        let y = 0.002 + 0.5 * d5;
        let yc = (1.0 + y) / 0.99 - 1.0;
        approx::assert_relative_eq!(t.wall_offset, yc - t.stiffness_slope_per_overlap * d5, max_relative = 1e-6);
        assert!(t.wall_offset_error > alone.wall_offset_error, "{t:?} {alone:?}");
    }

    #[test]
    fn long_runs_of_the_scenes_wall_are_pooled_after_their_own_stiffness_part() {
        // Trade-off row: offset +0.2 % ± 0.1 %. Two long runs of the exact wall that, with
        // their own c·δ removed, measure −0.4 % ± 0.1 % each: the pooled offset is the mean of
        // three equal-weight points only if their errors match, so compare with the formula.
        let (a, c) = (-0.004, 0.5);
        let rows = synthetic(a, c, 0.002);
        let long = |kn: f64, off: f64, n: usize| {
            let x = 1.33 / kn.sqrt();
            WallRun {
                cross_check: format!("xc{n}-{kn}"),
                n,
                kn,
                steps_per_contact: 50.0,
                typical_overlap_over_d: x,
                lammps_wall: "exact".into(),
                lammps_production: 14_000.0,
                native_production: 100_000.0,
                quantity: "mean_temperature_over_T0".into(),
                relative_difference: off + c * x,
                relative_difference_error: 1e-3,
                ..WallRun::default()
            }
        };
        let runs = vec![long(1e4, -0.004, 1716), long(1e5, -0.004, 2761)];
        let alone = derive(&rows, &[], &scene(1e5, true), "synthetic").unwrap().quantities[0].clone();
        let m = derive(&rows, &runs, &scene(1e5, true), "synthetic").unwrap();
        let t = &m.quantities[0];
        let sc = t.stiffness_slope_error;
        let pts = [
            (alone.wall_offset, alone.wall_offset_error),
            (-0.004, (1e-6 + (1.33e-2 * sc).powi(2)).sqrt()),
            (-0.004, (1e-6 + (1.33 / 1e5f64.sqrt() * sc).powi(2)).sqrt()),
        ];
        let w: f64 = pts.iter().map(|p| p.1.powi(-2)).sum();
        let mean = pts.iter().map(|p| p.0 * p.1.powi(-2)).sum::<f64>() / w;
        approx::assert_relative_eq!(t.wall_offset, mean, max_relative = 1e-9);
        // The points lie 6σ apart (χ²/dof > 1): the pooled error is Birge-scaled.
        let chi2 = pts.iter().map(|p| ((p.0 - mean) / p.1).powi(2)).sum::<f64>() / 2.0;
        assert!(chi2 > 1.0);
        approx::assert_relative_eq!(t.wall_offset_error, (chi2 / w).sqrt(), max_relative = 1e-9);
        approx::assert_relative_eq!(t.wall_term, mean.abs() + 2.0 * t.wall_offset_error, max_relative = 1e-12);
        assert_eq!(t.wall_runs, 2);
        assert!(t.wall_row.starts_with("exact pooled with 2 long runs at N = 1716, 2761"), "{}", t.wall_row);
        // Another wall's runs do not enter; the layer (the grid's wall) keeps its intercept.
        let layer = derive(&rows, &runs, &scene(1e5, false), "synthetic").unwrap();
        assert_eq!(layer.quantities[0].wall_runs, 0);
        approx::assert_relative_eq!(layer.quantities[0].wall_offset, a, max_relative = 1e-9);
    }

    #[test]
    fn scenes_outside_the_table_are_noted_and_bad_tables_refused() {
        let rows = synthetic(-0.003, 0.5, 0.0);
        // The grid's own layer wall: its offset is the line's intercept, with no note.
        let m = derive(&rows, &[], &scene(1e5, false), "synthetic").unwrap();
        assert!(m.notes.is_empty(), "{:?}", m.notes);
        approx::assert_relative_eq!(m.quantities[0].wall_offset, -0.003, max_relative = 1e-9);
        assert!(m.quantities[0].wall_row.contains("intercept of the 4 grid runs"), "{:?}", m.quantities[0]);
        // A stiffness beyond the grid, and a layer the wall study did not measure: the largest
        // layer bound of the wall study (it has none here, so nothing can be bounded).
        let mut s = scene(1e7, false);
        s.lammps.layer_width = 3.0;
        let m = derive(&rows, &[], &s, "synthetic").unwrap();
        assert!(m.notes.iter().any(|n| n.contains("outside the measured 1e3 to 1e6")), "{:?}", m.notes);
        assert!(m.notes.iter().any(|n| n.contains("no wall-study row for `layer w=3 damping=1`")), "{:?}", m.notes);
        assert!(m.quantities.is_empty(), "no layer row: nothing can be bounded");
        let no_ref: Vec<Row> = rows.iter().filter(|r| r.study != "reference").cloned().collect();
        let e = derive(&no_ref, &[], &scene(1e5, true), "t.csv").unwrap_err().to_string();
        assert!(e.contains("t.csv: no `reference` row"), "{e}");
        let grid_only = tradeoff::parse("study,label\nreference,native\nlammps,a\n", "short.csv").unwrap();
        let e = derive(&grid_only, &[], &scene(1e5, true), "short.csv").unwrap_err().to_string();
        assert!(e.contains("short.csv: 1 rows of the `lammps` study, at least 3 needed"), "{e}");
    }

    #[test]
    fn the_shipped_table_bounds_every_quantity_for_both_walls() {
        for exact in [false, true] {
            let m = for_scene(&scene(1e5, exact), None, None).unwrap();
            let names: Vec<&str> = m.quantities.iter().map(|q| q.quantity.as_str()).collect();
            assert_eq!(names, QUANTITIES.map(|q| q.0), "exact = {exact}");
            assert!(m.notes.is_empty(), "{:?}", m.notes);
            for q in &m.quantities {
                // Each term is a 2σ bound: at least twice the error of what it bounds.
                assert!(q.wall_term >= q.wall_offset.abs() + 2.0 * q.wall_offset_error - 1e-15, "{q:?}");
                assert!(q.stiffness_term >= 2.0 * q.stiffness_slope_error * q.typical_overlap_over_d - 1e-15, "{q:?}");
                // The exact wall's quantities come from the long stiffness study's ten runs;
                // the profile, which it does not measure, from the layer grid's twelve.
                let want = if exact && q.quantity != "density" { 10 } else { 12 };
                assert_eq!(q.stiffness_runs, want, "{q:?}");
            }
            // The exact wall's T offset: the intercept of the line through the stiffness study's
            // (T/T_ref − 1) against δ, recomputed here from the CSV text; then pooled with the
            // long runs of data/wall_runs.csv by weights 1/σ².
            if exact {
                let rows = tradeoff::embedded().unwrap();
                let t_ref = rows.iter().find(|r| r.study == stiffness::REFERENCE).unwrap();
                let (tr, tre) = (
                    t_ref.value("mean_temperature_over_T0").unwrap(),
                    t_ref.value("mean_temperature_over_T0_error").unwrap(),
                );
                let line: Vec<(f64, f64, f64)> = rows
                    .iter()
                    .filter(|r| r.study == stiffness::STUDY)
                    .map(|r| {
                        let (t, e) = (
                            r.value("mean_temperature_over_T0").unwrap(),
                            r.value("mean_temperature_over_T0_error").unwrap(),
                        );
                        (r.value("typical_overlap_over_d").unwrap(), t / tr - 1.0, e / tr)
                    })
                    .collect();
                assert_eq!(line.len(), 10);
                let (a, _, sa, _, _) = fit_line(&line).unwrap();
                let alone = derive(&rows, &[], &scene(1e5, true), "embedded").unwrap();
                let t0 = alone.quantities.iter().find(|q| q.quantity == "mean_temperature_over_T0").unwrap();
                let (c, sc) = (t0.stiffness_slope_per_overlap, t0.stiffness_slope_error);
                approx::assert_relative_eq!(t0.wall_offset, a, max_relative = 1e-12);
                approx::assert_relative_eq!(
                    t0.wall_offset_error,
                    (sa * sa + (tre / tr).powi(2)).sqrt(),
                    max_relative = 1e-12
                );
                assert_eq!(t0.wall_runs, 0);
                let long: Vec<(f64, f64)> = crate::record::wall_runs::embedded()
                    .unwrap()
                    .iter()
                    .filter(|r| r.lammps_wall == "exact" && r.quantity == "mean_temperature_over_T0")
                    .map(|r| {
                        let x = r.typical_overlap_over_d;
                        let (y, e) = r.stream_corrected();
                        (y - c * x, (e.powi(2) + (x * sc).powi(2)).sqrt())
                    })
                    .collect();
                assert!(long.len() >= 2, "the N = 1716 long runs: {long:?}");
                let mut pts = long.clone();
                pts.push((a, t0.wall_offset_error));
                let w: f64 = pts.iter().map(|p| p.1.powi(-2)).sum();
                let mean = pts.iter().map(|p| p.0 * p.1.powi(-2)).sum::<f64>() / w;
                let t = m.quantities.iter().find(|q| q.quantity == "mean_temperature_over_T0").unwrap();
                approx::assert_relative_eq!(t.wall_offset, mean, max_relative = 1e-9);
                assert_eq!(t.wall_runs, long.len());
                assert!(t.wall_offset_error >= w.powf(-0.5) * (1.0 - 1e-12), "{t:?}");
                assert!(t.wall_offset_error < t0.wall_offset_error, "long runs tighten the bound: {t:?} {t0:?}");
                assert!(t.wall_row.contains("pooled with"), "{}", t.wall_row);
            }
        }
    }
}
