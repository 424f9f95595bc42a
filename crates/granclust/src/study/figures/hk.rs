//! h/k against N: the relaxation time of the centre of mass's wandering.

use super::*;

/// A row of `fig_relaxation_time.csv`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct FigHkRow {
    /// N.
    pub n: usize,
    /// h/k in d·√(m/T0), mean over seeds.
    pub relaxation_time: f64,
    /// Its error.
    pub relaxation_time_error: f64,
    /// Seeds.
    pub seeds: usize,
}

/// What the study lacked: the relaxation time h/k of the wandering versus N.
pub(super) fn fig_hk(cx: &mut Ctx, aggs: &[sweep::Aggregate]) -> Result<()> {
    let mut csv: Vec<FigHkRow> = vec![];
    let (mut x, mut y, mut e) = (vec![], vec![], vec![]);
    for a in aggs {
        if let Some(h) = a.relaxation_time {
            csv.push(FigHkRow { n: a.n, relaxation_time: h.mean, relaxation_time_error: honest(&h), seeds: h.count });
            x.push(a.n as f64);
            y.push(h.mean);
            e.push(honest(&h));
        }
    }
    let log = spans_decades(&x);
    let (xlo, xhi) = n_range(&x, log);
    let ymax = y.iter().zip(&e).map(|(a, b)| a + b).fold(1.0, f64::max) * 1.1;
    both(
        &cx.out,
        "fig_relaxation_time",
        (900, 600),
        &XyFigure {
            axes: Axes {
                title: "Relaxation time of the wandering",
                x_label: "N",
                y_label: "h / k  (d·√(m/T0))",
                x: (xlo, xhi),
                y: (0.0, ymax),
            },
            series: vec![Series {
                label: "e-folding time of the r_m autocorrelation",
                x: &x,
                y: &y,
                err: &e,
                color: COLORS[0],
                style: Style::Points,
            }],
            hlines: vec![],
            vlines: vec![],
            log_x: log,
            legend: Legend::UpperLeft,
        },
    )?;
    table::write(&cx.out.join("fig_relaxation_time.csv"), &csv)?;
    cx.entry(
        "fig_relaxation_time",
        "fig_relaxation_time.csv",
        "beyond the study: h/k, the e-folding time of ⟨r_m(t)·r_m(0)⟩/⟨r_m²⟩, versus N",
    );
    Ok(())
}
