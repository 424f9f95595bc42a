//! The soft-disk model's bias against stiffness, measured by long runs: rows of the trade-off
//! table's `stiffness` study (LAMMPS at several kn with one wall, each long enough for reliable
//! bars) and their own native reference (`stiffness-reference`, many times longer), built from
//! the runs' `summary.json`. `compare::model_error` fits its stiffness line to these rows, in
//! place of the short `lammps` grid, for a scene with the study's wall
//! (docs/validation/lammps-walls.md, "The bias against stiffness").

use crate::error::Result;
use crate::record::summary::Summary;
use crate::record::tradeoff::TradeoffRow as Row;
use std::path::Path;

/// The study's name in `tradeoff.csv`.
pub const STUDY: &str = "stiffness";
/// Its reference's study name.
pub const REFERENCE: &str = "stiffness-reference";

/// The row of one run directory's summary: its scene's stiffness and wall, the typical overlap
/// of its deck, and the estimates the model errors compare (n_max in the centre-of-mass
/// frame, as the trade-off table holds it).
fn row(dir: &Path, study: &str) -> Result<Row> {
    let s = Summary::read(dir)?;
    let an = s
        .analysis
        .as_ref()
        .ok_or_else(|| crate::err!("{}: the run has no analysis (`granclust analyze {0}`)", dir.display()))?;
    let est = |k: &str| an.estimates.get(k).map(|r| (r.value, r.error));
    let lammps = study == STUDY;
    let scene = &s.scene;
    // The deck's typical overlap, for the LAMMPS runs only (the native reference's scene may
    // be too long for a deck).
    let overlap = if lammps {
        Some(
            crate::lammps::deck::build(scene)
                .map_err(|e| crate::err!("{}: {e}", dir.display()))?
                .contact
                .typical_overlap,
        )
    } else {
        None
    };
    let label = if lammps {
        format!("lammps-{}-kn{:e}", scene.lammps.wall_name(), scene.lammps.kn)
    } else {
        "native engine (stiffness reference)".into()
    };
    Ok(Row {
        study: study.into(),
        label,
        kn: lammps.then_some(scene.lammps.kn),
        steps_per_contact: lammps.then_some(scene.lammps.steps_per_contact),
        n: Some(scene.particles.n),
        production: Some(scene.run.production),
        typical_overlap_over_d: overlap,
        n_max_over_nc: est("n_max_over_nc_com").map(|e| e.0),
        n_max_over_nc_error: est("n_max_over_nc_com").map(|e| e.1),
        sigma_over_r: est("sigma_over_R").map(|e| e.0),
        sigma_over_r_error: est("sigma_over_R").map(|e| e.1),
        mean_temperature_over_t0: est("mean_temperature_over_T0").map(|e| e.0),
        mean_temperature_over_t0_error: est("mean_temperature_over_T0").map(|e| e.1),
        relaxation_time: est("relaxation_time").map(|e| e.0),
        relaxation_time_error: est("relaxation_time").map(|e| e.1),
        energy_input_rate: est("energy_input_rate").map(|e| e.0),
        energy_input_rate_error: est("energy_input_rate").map(|e| e.1),
        lammps_wall: lammps.then(|| scene.lammps.wall_name()),
        ..Row::default()
    })
}

/// The study's rows from a campaign directory: `DIR/native/` (the reference) and every
/// `DIR/lammps-*/` (one LAMMPS run each), each holding a `summary.json`. Refused when the
/// LAMMPS runs do not share one wall and one N with the reference, or are fewer than 3.
pub fn rows_from_campaign(dir: &Path) -> Result<Vec<Row>> {
    let reference = row(&dir.join("native"), REFERENCE)?;
    let mut runs: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| crate::err!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir() && p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("lammps-")))
        .collect();
    runs.sort();
    let mut rows = vec![reference];
    for r in &runs {
        rows.push(row(r, STUDY)?);
    }
    rows[1..].sort_by(|a, b| a.kn.partial_cmp(&b.kn).unwrap_or(std::cmp::Ordering::Equal));
    let walls: std::collections::BTreeSet<_> = rows[1..].iter().filter_map(|r| r.lammps_wall.clone()).collect();
    if rows.len() < 4 || walls.len() != 1 {
        crate::fail!(
            "{}: a stiffness study needs at least 3 LAMMPS runs (lammps-*/summary.json) of one wall, found {} of walls {walls:?}",
            dir.display(),
            rows.len() - 1
        );
    }
    if rows.iter().any(|r| r.n != rows[0].n) {
        crate::fail!("{}: the native reference and the LAMMPS runs must have the same N", dir.display());
    }
    Ok(rows)
}

/// `table` with its stiffness study replaced by `rows`.
pub fn replace_study(table: &[Row], rows: Vec<Row>) -> Vec<Row> {
    let mut out: Vec<Row> = table.iter().filter(|r| r.study != STUDY && r.study != REFERENCE).cloned().collect();
    out.extend(rows);
    out
}
