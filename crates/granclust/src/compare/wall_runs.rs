//! Long native-against-LAMMPS comparisons of a thermal wall (`data/wall_runs.csv`): collected
//! from cross-check directories, and pooled with the trade-off study's wall offset into the
//! wall's model-error term (`model_error`).
//!
//! The trade-off study measures each LAMMPS wall once, at N = 150 and 1500 time units
//! (docs/validation/tradeoff.md); a bound from one short run is its statistical reach. A cross-check of
//! two long runs (many relaxation times each, so both error bars are reliable) measures the
//! same offset far more precisely. Each such comparison gives, per quantity whose bars are
//! reliable on both sides, y = q_LAMMPS/q_native − 1 with σ_y from both bars. The exact
//! wall's random stream realises a temperature τ·T0 slightly off T0 over a finite run (its
//! mean energy out over (3/2) T0, about ±0.4 % over 5·10⁴ re-draws), and a hard-disk steady
//! state scales with the wall's temperature (`wall_temperature_exponent`), so y is taken with
//! τ divided out (`WallRun::stream_corrected`); two LAMMPS runs of one seed share a stream,
//! and without this their offsets are one draw counted twice. With the
//! stiffness part c·δ of the run's own kn removed, every measurement of a wall estimates one
//! offset (the wall at infinite stiffness); they are pooled by inverse-variance weights, the
//! error scaled by the Birge ratio √(χ²/dof) when they scatter more than their bars allow
//! (Birge, Phys. Rev. 40, 207 (1932)).

use crate::error::{Result, ResultExt};
use crate::record::crosscheck::CrossCheckReport;
use crate::record::wall_runs::WallRun;
use std::path::{Path, PathBuf};

/// How a quantity scales with the wall temperature for hard disks with constant restitution:
/// q ∝ T_w^p. Velocities scale as √T_w and times as 1/√T_w, so temperatures go as T_w (p = 1),
/// the energy input rate (energy per time) as T_w^(3/2), the relaxation time as T_w^(−1/2),
/// and densities, n_max/n_c and σ/R not at all (p = 0).
pub fn wall_temperature_exponent(quantity: &str) -> f64 {
    match quantity {
        "mean_temperature_over_T0" => 1.0,
        "energy_input_rate" => 1.5,
        "relaxation_time" => -0.5,
        _ => 0.0,
    }
}

impl WallRun {
    /// The relative difference with the LAMMPS wall's realised temperature τ divided out:
    /// (1 + y)/τ^p − 1, its error the difference's and p·σ_τ/τ in quadrature (the stream's
    /// own spread added, not assumed to cancel). A run whose τ is not known, or a quantity with
    /// p = 0, is returned as it is. The native side's stream is not divided out: its spread
    /// is in its own error bar.
    pub fn stream_corrected(&self) -> (f64, f64) {
        divide_out(
            &self.quantity,
            (self.relative_difference, self.relative_difference_error),
            (self.lammps_realized_wall_temperature_over_t0, self.lammps_realized_wall_temperature_over_t0_error),
        )
    }
}

/// A relative difference (y, σ_y) of `quantity` with a realised wall temperature (τ, σ_τ)
/// divided out: (1 + y)/τ^p − 1, its error σ_y/τ^p and p·σ_τ/τ·(1 + y′) in quadrature
/// (`WallRun::stream_corrected`). Unchanged for p = 0 or an unknown τ.
pub fn divide_out(quantity: &str, (y, ey): (f64, f64), (t, et): (f64, f64)) -> (f64, f64) {
    let p = wall_temperature_exponent(quantity);
    if p == 0.0 || !(t.is_finite() && et.is_finite() && t > 0.0) {
        return (y, ey);
    }
    let scale = t.powf(-p);
    let yc = (1.0 + y) * scale - 1.0;
    (yc, (ey * scale).hypot((1.0 + yc) * p * et / t))
}

/// y = b/a − 1 and its error from both bars (first-order propagation).
pub fn relative_difference(a: f64, ea: f64, b: f64, eb: f64) -> (f64, f64) {
    (b / a - 1.0, ((eb / a).powi(2) + (b * ea / (a * a)).powi(2)).sqrt())
}

/// The rows of one cross-check directory: every model-error quantity whose error bars are
/// reliable on both sides. A comparison of two long runs (`cross-check --native A --lammps B`)
/// or over K ≥ 4 seeds per engine (`cross-check --seeds K`) is collected; a same-start one
/// (`--lammps DIR --seeds K`, one LAMMPS run over a short window) is refused.
pub fn collect_one(dir: &Path) -> Result<Vec<WallRun>> {
    let path = dir.join(crate::record::crosscheck::FILE);
    if !path.is_file() {
        crate::fail!("{}: no crosscheck.json: not a cross-check directory", dir.display());
    }
    let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
    let r: CrossCheckReport =
        serde_json::from_str(&text).with_context(|| format!("{}: not a cross-check report", path.display()))?;
    if !r.lammps {
        crate::fail!("{}: LAMMPS did not run in this cross-check: there is no wall to measure", dir.display());
    }
    if r.same_start {
        crate::fail!(
            "{}: a comparison over {} seeds from one start (a short window): collect one-against-one comparisons of long runs (`cross-check --native A --lammps B`) or comparisons over seeds (`cross-check --seeds K`)",
            dir.display(),
            r.seeds,
        );
    }
    let Some(c) = &r.compared else {
        crate::fail!(
            "{}: written by a granclust that did not record the compared deck: rerun `granclust cross-check --native A --lammps B` on its runs",
            dir.display()
        );
    };
    let names = crate::record::model_errors::QUANTITIES.map(|q| q.0);
    let stream = match (
        r.lammps_seeds,
        c.lammps_realized_wall_temperature_over_t0,
        c.lammps_realized_wall_temperature_over_t0_error,
    ) {
        (1, Some(t), Some(e)) => (t, e),
        _ => (f64::NAN, f64::NAN),
    };
    let rows: Vec<WallRun> = r
        .verdicts
        .iter()
        .filter(|v| names.contains(&v.quantity.as_str()) && v.a.reliable && v.b.reliable && v.a.value != 0.0)
        .map(|v| {
            let (y, e) = relative_difference(v.a.value, v.a.error, v.b.value, v.b.error);
            WallRun {
                cross_check: dir.display().to_string(),
                n: c.n,
                kn: c.lammps_kn,
                steps_per_contact: c.lammps_steps_per_contact,
                typical_overlap_over_d: c.typical_overlap_over_d,
                lammps_wall: c.lammps_wall.clone(),
                native_production: c.native_production,
                lammps_production: c.lammps_production,
                quantity: v.quantity.clone(),
                native_value: v.a.value,
                native_error: v.a.error,
                lammps_value: v.b.value,
                lammps_error: v.b.error,
                relative_difference: y,
                relative_difference_error: e,
                // Over K seeds each stream's realised temperature is part of the spread the
                // bars come from, so it is not divided out (it would be counted twice).
                lammps_realized_wall_temperature_over_t0: stream.0,
                lammps_realized_wall_temperature_over_t0_error: stream.1,
                seeds: r.lammps_seeds,
            }
        })
        .collect();
    if rows.is_empty() {
        crate::fail!(
            "{}: no quantity has reliable error bars on both sides: the runs are too short to measure the wall (the cross-check says how long to run)",
            dir.display()
        );
    }
    Ok(rows)
}

/// The rows of several cross-check directories, in the order given.
pub fn collect(dirs: &[PathBuf]) -> Result<Vec<WallRun>> {
    let mut rows = vec![];
    for d in dirs {
        rows.extend(collect_one(d)?);
    }
    Ok(rows)
}

/// The inverse-variance weighted mean of (value, error) points: (mean, error, χ²/dof), the
/// error scaled by the Birge ratio when χ²/dof > 1 (dof = points − 1; 0 for one point).
pub fn pool(points: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    if points.is_empty() || points.iter().any(|p| p.1.is_nan() || p.1 <= 0.0 || !p.0.is_finite()) {
        return None;
    }
    let w: f64 = points.iter().map(|p| 1.0 / (p.1 * p.1)).sum();
    let mean = points.iter().map(|p| p.0 / (p.1 * p.1)).sum::<f64>() / w;
    let chi2 = if points.len() > 1 {
        points.iter().map(|p| ((p.0 - mean) / p.1).powi(2)).sum::<f64>() / (points.len() - 1) as f64
    } else {
        0.0
    };
    Some((mean, (chi2.max(1.0) / w).sqrt(), chi2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::wall_runs::{embedded, parse};

    #[test]
    fn pooling_weights_by_inverse_variance_and_scales_by_the_birge_ratio() {
        // Two consistent points: the weighted mean, error 1/√Σw, no scaling.
        let (m, e, chi2) = pool(&[(1.0, 1.0), (2.0, 2.0)]).unwrap();
        approx::assert_relative_eq!(m, (1.0 + 2.0 / 4.0) / 1.25, max_relative = 1e-12);
        approx::assert_relative_eq!(e, 1.0 / 1.25f64.sqrt(), max_relative = 1e-12);
        assert!(chi2 < 1.0);
        // Two points 10σ apart: χ²/dof = 50 and the error grows by √50.
        let (m, e, chi2) = pool(&[(0.0, 0.1), (1.0, 0.1)]).unwrap();
        approx::assert_relative_eq!(m, 0.5, max_relative = 1e-12);
        approx::assert_relative_eq!(chi2, 50.0, max_relative = 1e-12);
        approx::assert_relative_eq!(e, (50.0f64 / 200.0).sqrt(), max_relative = 1e-12);
        assert!(pool(&[]).is_none());
        assert!(pool(&[(1.0, 0.0)]).is_none(), "a zero error bar cannot be weighted");
    }

    #[test]
    fn the_stream_correction_divides_out_the_realised_wall_temperature() {
        let run = |q: &str, y: f64, t: f64| WallRun {
            quantity: q.into(),
            relative_difference: y,
            relative_difference_error: 0.005,
            lammps_realized_wall_temperature_over_t0: t,
            lammps_realized_wall_temperature_over_t0_error: 0.004,
            ..WallRun::default()
        };
        // A stream 0.7 % cold: T 0.7 % low is no difference at all; the energy input rate
        // (∝ T_w^(3/2)) 1.05 % low neither; n_max/n_c is untouched.
        let (y, e) = run("mean_temperature_over_T0", 0.993 - 1.0, 0.993).stream_corrected();
        assert!(y.abs() < 1e-12, "{y}");
        approx::assert_relative_eq!(e, (0.005f64 / 0.993).hypot(0.004 / 0.993), max_relative = 1e-9);
        let (y, e) = run("energy_input_rate", 0.993f64.powf(1.5) - 1.0, 0.993).stream_corrected();
        assert!(y.abs() < 1e-12, "{y}");
        approx::assert_relative_eq!(e, (0.005 * 0.993f64.powf(-1.5)).hypot(1.5 * 0.004 / 0.993), max_relative = 1e-9);
        assert_eq!(run("n_max_over_nc", 0.02, 0.993).stream_corrected(), (0.02, 0.005));
        // A run whose stream is not known is left as it is.
        assert_eq!(run("mean_temperature_over_T0", -0.007, f64::NAN).stream_corrected(), (-0.007, 0.005));
    }

    #[test]
    fn a_table_from_before_the_seeds_column_reads_as_two_run_comparisons() {
        let rows = vec![
            WallRun {
                cross_check: "a".into(),
                n: 1716,
                quantity: "mean_temperature_over_T0".into(),
                seeds: 4,
                ..Default::default()
            },
            WallRun { cross_check: "b".into(), n: 2761, relative_difference: 0.005, seeds: 1, ..Default::default() },
        ];
        let text = crate::io::table::to_text(&rows);
        assert_eq!(parse(&text, "t.csv").unwrap(), rows);
        // The same table without its last column, as granclust wrote it before.
        let old: String = text.lines().map(|l| format!("{}\n", &l[..l.rfind(',').unwrap()])).collect();
        let back = parse(&old, "t.csv").unwrap();
        assert!(back.iter().all(|r| r.seeds == 1), "{back:?}");
        assert_eq!(back[1].relative_difference, 0.005);
        assert_eq!(back[0].n, 1716);
        // Any other header is refused, naming the file.
        let bad = parse("cross_check,n\na,1\n", "t.csv").unwrap_err().to_string();
        assert!(bad.contains("t.csv") && bad.contains("unexpected header"), "{bad}");
    }

    #[test]
    fn the_relative_difference_carries_both_bars() {
        // b/a − 1 with a = 0.2 ± 0.001 and b = 0.198 ± 0.002: −1 %, error √(0.01² + 0.00495²).
        let (y, e) = relative_difference(0.2, 0.001, 0.198, 0.002);
        approx::assert_relative_eq!(y, -0.01, max_relative = 1e-12);
        approx::assert_relative_eq!(e, (0.01f64.powi(2) + 0.00495f64.powi(2)).sqrt(), max_relative = 1e-12);
    }

    #[test]
    fn the_shipped_table_is_what_its_cross_checks_measured() {
        let rows = embedded().unwrap();
        assert!(!rows.is_empty());
        for r in &rows {
            // Each row's difference is recomputed from its own two values and bars.
            let (y, e) = relative_difference(r.native_value, r.native_error, r.lammps_value, r.lammps_error);
            approx::assert_relative_eq!(r.relative_difference, y, max_relative = 1e-9);
            approx::assert_relative_eq!(r.relative_difference_error, e, max_relative = 1e-9);
            // δ/d = 1.33 √(T0/kn)/d (docs/physics.md §5) at m = d = T0 = 1.
            approx::assert_relative_eq!(r.typical_overlap_over_d, 1.33 / r.kn.sqrt(), max_relative = 0.05);
            // Long runs, or seeds whose production adds up to as much.
            assert!(r.lammps_production * r.seeds as f64 >= 10_000.0, "a long run: {r:?}");
            // Over seeds the streams' draws are in the spread and are not divided out.
            if r.seeds > 1 {
                assert!(r.lammps_realized_wall_temperature_over_t0.is_nan(), "{r:?}");
                assert_eq!(r.stream_corrected(), (r.relative_difference, r.relative_difference_error));
            } else if r.lammps_wall == "exact" {
                // The exact wall's stream realises T0 up to its statistical spread (< 4σ).
                let (t, e) =
                    (r.lammps_realized_wall_temperature_over_t0, r.lammps_realized_wall_temperature_over_t0_error);
                assert!((t - 1.0).abs() < 4.0 * e, "{r:?}");
            }
        }
    }
}
