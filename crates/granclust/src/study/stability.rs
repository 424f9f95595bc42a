//! Marginal stability of the symmetric Grossman state as outputs: the curve k(f) at fixed Λ
//! (`stability_kf.csv`/`.png`) and k_max(Λ) (`stability_kmax.csv`/`.png`).

use crate::error::Result;
use crate::io::table;
use crate::progress::Progress;
use crate::theory::stability::{self, KmaxRow, f_scan, k_matrix, k_shooting};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A row of `stability_kf.csv`: the marginal k by both methods (NaN where no solution exists).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct MarginalPoint {
    /// f.
    pub f: f64,
    /// k by Prüfer shooting.
    pub k_shooting: f64,
    /// k by the finite-difference matrix.
    pub k_matrix: f64,
}

/// The marginal curve at one Λ.
#[derive(Debug, Clone)]
pub struct MarginalCurve {
    /// Λ.
    pub lambda: f64,
    /// The largest k on the curve.
    pub k_max: f64,
    /// Where.
    pub f_at_k_max: f64,
    /// The f window where solutions exist (None: nowhere, stable for every k).
    pub window: Option<(f64, f64)>,
    /// Largest difference between the two methods.
    pub methods_differ_by: f64,
    /// The points.
    pub points: Vec<MarginalPoint>,
}

/// The marginal curve at Λ: `points` values of f over `f_range` (default: the window where
/// solutions exist, found by a scan); writes `stability_kf.csv` and `.png` into `out`.
pub fn marginal_curve(
    lambda: f64,
    f_range: Option<(f64, f64)>,
    points: usize,
    out: &Path,
    progress: bool,
) -> Result<MarginalCurve> {
    let bar = |label: &str, unit: &str, total: f64| {
        if progress { Progress::new(label, unit, total) } else { Progress::hidden() }
    };
    let (fa, fb) = match f_range {
        Some(r) => r,
        None => {
            let fs = f_scan(240);
            let pb = bar("granclust stability: scanning f", "f values", fs.len() as f64);
            let mut hits = vec![];
            for (i, &f) in fs.iter().enumerate() {
                if k_shooting(lambda, f).ok().flatten().is_some() {
                    hits.push(i);
                }
                pb.set((i + 1) as f64, String::new);
            }
            pb.finish();
            match (hits.first(), hits.last()) {
                (Some(&i), Some(&j)) => (fs[i.saturating_sub(1)], fs[(j + 1).min(fs.len() - 1)]),
                _ => (1e-5, 0.99),
            }
        }
    };
    let mut csv: Vec<MarginalPoint> = vec![];
    let (mut fs, mut ks) = (vec![], vec![]);
    let mut kmax: (f64, f64) = (0.0, f64::NAN);
    let mut worst: f64 = 0.0;
    let pb = bar("granclust stability: k(f)", "points", points as f64);
    for i in 0..points {
        let f = fa + (fb - fa) * i as f64 / (points - 1) as f64;
        let k1 = k_shooting(lambda, f)?;
        let k2 = if k1.is_some() { k_matrix(lambda, f, 20_000)? } else { None };
        if let (Some(x), Some(y)) = (k1, k2) {
            worst = worst.max((x - y).abs());
        }
        csv.push(MarginalPoint { f, k_shooting: k1.unwrap_or(f64::NAN), k_matrix: k2.unwrap_or(f64::NAN) });
        fs.push(f);
        // No solution: nothing is drawn there (NaN), not k = 0.
        ks.push(k1.unwrap_or(f64::NAN));
        if let Some(k) = k1
            && k > kmax.0
        {
            kmax = (k, f);
        }
        pb.set((i + 1) as f64, String::new);
    }
    pb.finish();
    table::write(&out.join("stability_kf.csv"), &csv)?;
    let inside: Vec<f64> = fs.iter().zip(&ks).filter(|(_, k)| k.is_finite()).map(|(f, _)| *f).collect();
    plot_curve(out, lambda, &fs, &ks)?;
    Ok(MarginalCurve {
        lambda,
        k_max: kmax.0,
        f_at_k_max: kmax.1,
        window: inside.first().copied().zip(inside.last().copied()),
        methods_differ_by: worst,
        points: csv,
    })
}

fn plot_curve(dir: &Path, lambda: f64, fs: &[f64], ks: &[f64]) -> Result<()> {
    use crate::plot::{Figure, both, tick_label};
    use plotters::prelude::*;
    struct Curve<'a> {
        lambda: f64,
        fs: &'a [f64],
        ks: &'a [f64],
    }
    impl Figure for Curve<'_> {
        fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), String> {
            let (fa, fb) = (self.fs[0], *self.fs.last().expect("points"));
            let ymax = self.ks.iter().cloned().filter(|k| k.is_finite()).fold(1.1, f64::max);
            let mut chart = ChartBuilder::on(root)
                .caption(format!("Marginal stability, Λ = {}", tick_label(self.lambda)), ("sans-serif", 22))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(55)
                .build_cartesian_2d(fa..fb, 0.0..ymax)
                .map_err(|e| e.to_string())?;
            chart
                .configure_mesh()
                .x_desc("f = N / N_cp")
                .y_desc("k")
                .x_label_formatter(&|v| tick_label(*v))
                .y_label_formatter(&|v| tick_label(*v))
                .label_style(("sans-serif", 15))
                .draw()
                .map_err(|e| e.to_string())?;
            // Only where a marginal solution exists: contiguous runs of finite k.
            let mut runs: Vec<Vec<(f64, f64)>> = vec![vec![]];
            for (f, k) in self.fs.iter().zip(self.ks) {
                if k.is_finite() {
                    runs.last_mut().expect("never empty").push((*f, *k));
                } else if !runs.last().expect("never empty").is_empty() {
                    runs.push(vec![]);
                }
            }
            runs.retain(|r| !r.is_empty());
            let red = RGBColor(200, 40, 40).mix(0.25);
            let blue = RGBColor(30, 80, 160);
            for (i, pts) in runs.iter().enumerate() {
                let area = chart.draw_series(AreaSeries::new(pts.clone(), 0.0, red)).map_err(|e| e.to_string())?;
                if i == 0 {
                    area.label("k < k(f): unstable if k were an integer")
                        .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], red.filled()));
                }
                let line =
                    chart.draw_series(LineSeries::new(pts.clone(), blue.stroke_width(2))).map_err(|e| e.to_string())?;
                if i == 0 {
                    line.label("marginal k(f)")
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2)));
                }
            }
            // The window where solutions exist, marked by dashed verticals at its ends.
            let grey = RGBColor(120, 120, 120);
            if let (Some(first), Some(last)) =
                (runs.first().and_then(|r| r.first()), runs.last().and_then(|r| r.last()))
            {
                for (k, f) in [first.0, last.0].into_iter().enumerate() {
                    let s = chart
                        .draw_series(DashedLineSeries::new(vec![(f, 0.0), (f, ymax)], 6, 4, grey.stroke_width(1)))
                        .map_err(|e| e.to_string())?;
                    if k == 0 {
                        s.label(format!("solutions exist for f in [{}, {}]", tick_label(first.0), tick_label(last.0)))
                            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], grey.stroke_width(1)));
                    }
                }
            }
            chart
                .draw_series(LineSeries::new(vec![(fa, 1.0), (fb, 1.0)], BLACK.stroke_width(1)))
                .map_err(|e| e.to_string())?
                .label("k = 1, the lowest azimuthal mode")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(1)));
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(|e| e.to_string())?;
            Ok(())
        }
    }
    both(dir, "stability_kf", (900, 600), &Curve { lambda, fs, ks })?;
    Ok(())
}

/// k_max(Λ) on `n` log-spaced Λ over [lo, hi]; writes `stability_kmax.csv` and `.png` into
/// `dir`.
pub fn kmax_curve(dir: &Path, lo: f64, hi: f64, n: usize, progress: bool) -> Result<Vec<KmaxRow>> {
    let mut csv: Vec<KmaxRow> = vec![];
    let (mut xs, mut ys) = (vec![], vec![]);
    let pb = if progress {
        Progress::new("granclust stability: k_max(Λ)", "Λ values", n as f64)
    } else {
        Progress::hidden()
    };
    for i in 0..n {
        let lam = (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp();
        let r = stability::k_max(lam, 240)?;
        let (k, f) = r.unwrap_or((f64::NAN, f64::NAN));
        csv.push(KmaxRow { lambda: lam, ln_lambda: lam.ln(), k_max: k, f_at_k_max: f });
        if progress {
            pb.println(&format!("granclust stability: Λ = {lam:.4e}: k_max = {k:.5} at f = {f:.5}"));
        }
        xs.push(lam.ln());
        ys.push(k);
        pb.set((i + 1) as f64, String::new);
    }
    pb.finish();
    table::write(&dir.join("stability_kmax.csv"), &csv)?;
    use crate::plot::{Axes, Legend, Series, Style, XyFigure, both};
    let ymax = ys.iter().cloned().filter(|v| v.is_finite()).fold(1.1, f64::max);
    both(
        dir,
        "stability_kmax",
        (900, 600),
        &XyFigure {
            axes: Axes {
                title: "Largest marginal k versus Λ",
                x_label: "ln Λ",
                y_label: "k_max",
                x: (xs[0] - 0.2, xs[n - 1] + 0.2),
                y: (0.0, ymax),
            },
            series: vec![Series {
                label: "k_max (shooting)",
                x: &xs,
                y: &ys,
                err: &[],
                color: plotters::style::RGBColor(30, 80, 160),
                style: Style::Points,
            }],
            hlines: vec![1.0],
            vlines: vec![],
            log_x: false,
            legend: Legend::MiddleRight,
        },
    )?;
    Ok(csv)
}
