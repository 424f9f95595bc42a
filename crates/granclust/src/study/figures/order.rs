//! The hexatic order of the core against N: where the close-packed core becomes a crystal.

use super::*;
use crate::observe::hexatic::CRYSTALLINE_ABS_PSI6;

/// A row of `fig_hexatic_order.csv`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct FigOrderRow {
    /// N.
    pub n: usize,
    /// ⟨|ψ₆|⟩ of the disks within 5 d of the centre of mass, mean over the runs.
    pub core_abs_psi6: f64,
    /// Its error: the runs' block errors propagated, or their spread if larger.
    pub core_abs_psi6_error: f64,
    /// Fraction of all disks with |ψ₆| ≥ 0.7, mean over the runs.
    pub crystalline_fraction: f64,
    /// Its error.
    pub crystalline_fraction_error: f64,
    /// Runs with an order analysis.
    pub runs: usize,
}

/// Mean over runs with the larger of the propagated error √(Σe²)/K and the spread sd/√K.
fn combine(v: &[(f64, f64)]) -> (f64, f64) {
    let k = v.len() as f64;
    let mean = v.iter().map(|p| p.0).sum::<f64>() / k;
    let propagated = v.iter().map(|p| p.1 * p.1).sum::<f64>().sqrt() / k;
    let spread = if v.len() > 1 {
        (v.iter().map(|p| (p.0 - mean).powi(2)).sum::<f64>() / (k - 1.0)).sqrt() / k.sqrt()
    } else {
        0.0
    };
    (mean, propagated.max(spread))
}

/// ⟨|ψ₆|⟩ in the core and the crystalline fraction against N, from each run's
/// `summary.json` (runs analysed before the order existed are left out).
pub(super) fn fig_order(cx: &mut Ctx) -> Result<()> {
    let mut rows = vec![];
    for r in &cx.runs {
        let (mut core, mut frac) = (vec![], vec![]);
        for d in &r.dirs {
            let Ok(s) = crate::record::summary::Summary::read(d) else { continue };
            if let Some(h) = s.analysis.as_ref().and_then(|a| a.hexatic.as_ref()) {
                core.push((h.core_abs_psi6.value, h.core_abs_psi6.error));
                frac.push((h.crystalline_fraction.value, h.crystalline_fraction.error));
            }
        }
        if core.is_empty() {
            continue;
        }
        let ((c, ce), (f, fe)) = (combine(&core), combine(&frac));
        rows.push(FigOrderRow {
            n: r.n,
            core_abs_psi6: c,
            core_abs_psi6_error: ce,
            crystalline_fraction: f,
            crystalline_fraction_error: fe,
            runs: core.len(),
        });
    }
    if rows.is_empty() {
        let _ = writeln!(
            cx.index,
            "- fig_hexatic_order skipped: no run holds an order analysis (`granclust analyze` adds it)."
        );
        return Ok(());
    }
    let x: Vec<f64> = rows.iter().map(|r| r.n as f64).collect();
    let col = |f: fn(&FigOrderRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
    let (c, ce, f, fe) = (
        col(|r| r.core_abs_psi6),
        col(|r| r.core_abs_psi6_error),
        col(|r| r.crystalline_fraction),
        col(|r| r.crystalline_fraction_error),
    );
    let log = spans_decades(&x);
    let (xlo, xhi) = n_range(&x, log);
    both(
        &cx.out,
        "fig_hexatic_order",
        (900, 600),
        &XyFigure {
            axes: Axes {
                title: "Hexatic order of the core",
                x_label: "N",
                y_label: "<|psi_6|> in the core, crystalline fraction",
                x: (xlo, xhi),
                y: (0.0, 1.05),
            },
            series: vec![
                Series {
                    label: "<|psi_6|>, disks within 5 d of the centre of mass",
                    x: &x,
                    y: &c,
                    err: &ce,
                    color: COLORS[0],
                    style: Style::Points,
                },
                Series {
                    label: "fraction of all disks with |psi_6| >= 0.7",
                    x: &x,
                    y: &f,
                    err: &fe,
                    color: COLORS[1],
                    style: Style::Points,
                },
            ],
            hlines: vec![CRYSTALLINE_ABS_PSI6],
            vlines: vec![],
            log_x: log,
            legend: Legend::Below,
        },
    )?;
    table::write(&cx.out.join("fig_hexatic_order.csv"), &rows)?;
    let onset = rows.iter().find(|r| r.core_abs_psi6 >= CRYSTALLINE_ABS_PSI6).map(|r| r.n);
    let what = match onset {
        Some(n) => format!(
            "beyond the study: the hexatic order of the core against N; the core is crystalline (⟨|ψ₆|⟩ ≥ {CRYSTALLINE_ABS_PSI6}) from N = {n} of the N drawn"
        ),
        None => format!(
            "beyond the study: the hexatic order of the core against N; no N drawn has a crystalline core (⟨|ψ₆|⟩ ≥ {CRYSTALLINE_ABS_PSI6})"
        ),
    };
    cx.entry("fig_hexatic_order", "fig_hexatic_order.csv", &what);
    Ok(())
}

#[cfg(test)]
mod tests {
    /// Two runs' mean with the larger of the propagated error and the spread.
    #[test]
    fn combined_error_is_the_larger_of_propagated_and_spread() {
        let (m, e) = super::combine(&[(0.9, 0.001), (0.7, 0.001)]);
        approx::assert_relative_eq!(m, 0.8, epsilon = 1e-12);
        // spread: sd = 0.1414, /√2 = 0.1; propagated √2·0.001/2.
        approx::assert_relative_eq!(e, 0.1, epsilon = 1e-12);
        let (_, e1) = super::combine(&[(0.9, 0.02)]);
        approx::assert_relative_eq!(e1, 0.02, epsilon = 1e-12);
    }
}
