//! Fig. 4: ln P(r_m) against (r_m/R)², a straight line for a Gaussian.

use super::*;

/// A row of `fig4_com_pdf.csv`: ln P(r_m) at one N (mean over seeds), P in units of 1/R².
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Fig4Row {
    /// N.
    pub n: usize,
    /// (r_m/R)² at the bin.
    #[serde(rename = "r_mid_over_R_squared")]
    pub r_mid_over_r_squared: f64,
    /// ln [P R²].
    pub ln_pdf: f64,
    /// Its error.
    pub ln_pdf_error: f64,
    /// The Gaussian's ln [P R²].
    pub ln_gaussian_pdf: f64,
}

/// Fig. 4: ln P(r_m) against (r_m/R)² with the Gaussian, four N.
pub(super) fn fig4(cx: &mut Ctx) -> Result<()> {
    let pick = cx.profile_pick();
    let mut csv: Vec<Fig4Row> = vec![];
    let mut data = vec![];
    for &n in &pick {
        let dirs = cx.dirs(n);
        let mut per = vec![];
        let mut gauss = vec![];
        let mut u = vec![];
        for d in dirs {
            let c: Vec<ComPdfRow> = table::read(&d.join("com_pdf.csv"))?;
            u = c.iter().map(|b| b.r_mid_over_r_squared).collect();
            per.push((c.iter().map(|b| b.pdf).collect(), c.iter().map(|b| b.pdf_error).collect()));
            gauss.push((c.iter().map(|b| b.gaussian_pdf).collect(), vec![0.0; u.len()]));
        }
        let (p, pe) = mean_bins(&per);
        let (gp, _) = mean_bins(&gauss);
        let keep: Vec<usize> = (0..p.len()).filter(|&i| p[i] > 0.0 && pe[i] < p[i]).collect();
        let x: Vec<f64> = keep.iter().map(|&i| u[i]).collect();
        let y: Vec<f64> = keep.iter().map(|&i| p[i].ln()).collect();
        let ye: Vec<f64> = keep.iter().map(|&i| pe[i] / p[i]).collect();
        let gy: Vec<f64> = keep.iter().map(|&i| gp[i].ln()).collect();
        csv.extend((0..x.len()).map(|k| Fig4Row {
            n,
            r_mid_over_r_squared: x[k],
            ln_pdf: y[k],
            ln_pdf_error: ye[k],
            ln_gaussian_pdf: gy[k],
        }));
        data.push((n, x, y, ye, gy));
    }
    // An N whose every bin has an error as large as its value (a short run) has no points.
    let empty: Vec<usize> = data.iter().filter(|d| d.1.is_empty()).map(|d| d.0).collect();
    let xmax = data.iter().flat_map(|d| d.1.iter()).cloned().fold(1e-9, f64::max) * 1.05;
    let (lo, hi) = crate::plot::padded_range(data.iter().flat_map(|d| d.2.iter().chain(&d.4)).cloned(), 0.5);
    let labels: Vec<(String, String)> =
        data.iter().map(|d| (format!("N = {}", d.0), format!("Gaussian, N = {}", d.0))).collect();
    let mut series = vec![];
    for (k, d) in data.iter().enumerate() {
        series.push(Series {
            label: &labels[k].0,
            x: &d.1,
            y: &d.2,
            err: &d.3,
            color: COLORS[k % 4],
            style: Style::Points,
        });
        series.push(Series {
            label: &labels[k].1,
            x: &d.1,
            y: &d.4,
            err: &[],
            color: COLORS[k % 4],
            style: Style::Dashed,
        });
    }
    both(
        &cx.out,
        "fig4_com_pdf",
        (900, 620),
        &XyFigure {
            axes: Axes {
                title: "Centre-of-mass PDF",
                x_label: "(r_m / R)²",
                y_label: "ln [P(r_m) R²]",
                x: (0.0, xmax),
                y: (lo, hi),
            },
            series,
            hlines: vec![],
            vlines: vec![],
            log_x: false,
            legend: Legend::UpperRight,
        },
    )?;
    table::write(&cx.out.join("fig4_com_pdf.csv"), &csv)?;
    cx.entry(
        "fig4_com_pdf",
        "fig4_com_pdf.csv",
        &format!(
            "Fig. 4: ln P(r_m) against (r_m/R)² at N = {pick:?} (mean over seeds), with each run's Gaussian exp(−r²/σ²)/(πσ²) dashed: a straight line is Gaussian{}",
            if empty.is_empty() {
                String::new()
            } else {
                format!(" (no bin resolved at N = {empty:?}: every bin's error is as large as its value; longer runs resolve it)")
            }
        ),
    );
    Ok(())
}
