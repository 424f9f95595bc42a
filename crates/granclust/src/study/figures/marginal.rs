//! Fig. 2b: the marginal-stability curves k(f) at the study's Λ, and k_max(Λ).

use super::*;

pub use crate::theory::stability::KmaxRow;

/// A row of `fig2b_marginal.csv`: the marginal k at (Λ, f) (NaN where no solution exists).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct MarginalRow {
    /// Λ.
    pub lambda: f64,
    /// f.
    pub f: f64,
    /// k.
    pub k: f64,
}

/// Fig. 2b: the marginal curves k(f) at Λ = 5·10⁴ and 10⁵, with k_max(ln Λ) as an inset.
/// The three computations run on separate threads.
pub(super) fn fig2b(cx: &mut Ctx, points: usize, kmax_points: usize) -> Result<()> {
    let curve = |lambda: f64| -> Result<(Vec<f64>, Vec<f64>)> {
        let scan = stability::f_scan(120);
        let hits: Vec<usize> =
            (0..scan.len()).filter(|&i| stability::k_shooting(lambda, scan[i]).ok().flatten().is_some()).collect();
        let (Some(&i), Some(&j)) = (hits.first(), hits.last()) else { return Ok((vec![], vec![])) };
        let (a, b) = (scan[i.saturating_sub(1)], scan[(j + 1).min(scan.len() - 1)]);
        let mut fs = vec![];
        let mut ks = vec![];
        for p in 0..points {
            let f = a + (b - a) * p as f64 / (points - 1) as f64;
            fs.push(f);
            ks.push(stability::k_shooting(lambda, f)?.unwrap_or(f64::NAN));
        }
        Ok((fs, ks))
    };
    let lambdas: Vec<f64> =
        (0..kmax_points).map(|i| 10f64.powf(4.0 + 4.0 * i as f64 / (kmax_points - 1) as f64)).collect();
    let (c1, c2, km) = std::thread::scope(|s| {
        let h1 = s.spawn(|| curve(5e4));
        let h2 = s.spawn(|| curve(1e5));
        let km: Result<Vec<Option<(f64, f64)>>> =
            lambdas.iter().map(|&l| stability::k_max(l, 120).map_err(crate::error::Error::from)).collect();
        (h1.join().expect("no panic in the theory"), h2.join().expect("no panic in the theory"), km)
    });
    let (c1, c2, km) = (c1?, c2?, km?);
    let mut csv: Vec<MarginalRow> = vec![];
    for (l, c) in [(5e4, &c1), (1e5, &c2)] {
        csv.extend(c.0.iter().zip(&c.1).map(|(f, k)| MarginalRow { lambda: l, f: *f, k: *k }));
    }
    let mut kcsv: Vec<KmaxRow> = vec![];
    let (mut lx, mut ky): (Vec<f64>, Vec<f64>) = (vec![], vec![]);
    for (l, r) in lambdas.iter().zip(&km) {
        if let Some((k, f)) = r {
            kcsv.push(KmaxRow { lambda: *l, ln_lambda: l.ln(), k_max: *k, f_at_k_max: *f });
            lx.push(l.ln());
            ky.push(*k);
        }
    }
    let fmax = c1.0.iter().chain(&c2.0).cloned().fold(0.0, f64::max) * 1.05;
    let fmin = c1.0.iter().chain(&c2.0).cloned().fold(f64::INFINITY, f64::min) * 0.95;
    // Head room above the curves for the inset (top right), so it never covers them.
    let kmax_y = c1.1.iter().chain(&c2.1).cloned().filter(|k| k.is_finite()).fold(0.0, f64::max) * 2.3;
    let main = XyFigure {
        axes: Axes {
            title: "Marginal stability of the symmetric state",
            x_label: "f = N / N_cp",
            y_label: "k",
            x: (fmin.min(fmax * 0.5), fmax.max(1e-6)),
            y: (0.0, kmax_y.max(0.1)),
        },
        series: vec![
            Series { label: "Λ = 5·10⁴", x: &c1.0, y: &c1.1, err: &[], color: COLORS[0], style: Style::Line },
            Series { label: "Λ = 10⁵", x: &c2.0, y: &c2.1, err: &[], color: COLORS[1], style: Style::Dashed },
        ],
        hlines: vec![],
        // The windows where marginal solutions exist (nothing is drawn outside them).
        vlines: [&c1, &c2].iter().flat_map(|c| window(&c.0, &c.1)).collect(),
        log_x: false,
        legend: Legend::UpperLeft,
    };
    let inset = XyFigure {
        axes: Axes {
            title: "k_max",
            x_label: "ln Λ",
            y_label: "k_max",
            x: (lambdas[0].ln() - 0.5, lambdas[lambdas.len() - 1].ln() + 0.5),
            y: (0.0, 1.05),
        },
        series: vec![Series { label: "k_max", x: &lx, y: &ky, err: &[], color: COLORS[2], style: Style::Points }],
        hlines: vec![1.0],
        vlines: vec![],
        log_x: false,
        legend: Legend::Hidden,
    };
    both(&cx.out, "fig2b_marginal", (900, 650), &InsetFigure { main, inset, at: (0.58, 0.09, 0.4, 0.38) })?;
    table::write(&cx.out.join("fig2b_marginal.csv"), &csv)?;
    table::write(&cx.out.join("fig2b_kmax.csv"), &kcsv)?;
    cx.entry(
        "fig2b_marginal",
        "fig2b_marginal.csv, fig2b_kmax.csv",
        &format!(
            "Fig. 2b: the marginal-stability curves k(f) (Prüfer shooting) at Λ = 5·10⁴ and 10⁵, inset k_max \
             against ln Λ over 10⁴..10⁸; largest k_max found {:.3}{}",
            ky.iter().cloned().fold(0.0, f64::max),
            if ky.iter().all(|&k| k < 1.0) {
                " < 1: no integer azimuthal mode is unstable"
            } else {
                " ≥ 1: an azimuthal mode is unstable"
            }
        ),
    );
    Ok(())
}
