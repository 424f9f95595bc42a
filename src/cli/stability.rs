//! `granclust stability`: the marginal-stability curve k(f) at fixed Λ and k_max(Λ) for the
//! symmetric Grossman state; stability_kf.csv/png, stability_kmax.csv/png.

use super::EXIT_OK;
use anyhow::{Result, bail};
use granclust::io::atomic;
use granclust::progress::Progress;
use granclust::theory::stability::{self, f_scan, k_matrix, k_shooting};
use std::fmt::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct StabilityArgs {
    /// Λ of the marginal curve k(f).
    #[arg(long)]
    lambda: Option<f64>,
    /// f interval of the curve, "a,b" (default: the window where solutions exist, found by a scan).
    #[arg(long, value_name = "A,B")]
    f_range: Option<String>,
    /// Points on the curve.
    #[arg(long, default_value_t = 80)]
    points: usize,
    /// k_max versus Λ over a log grid "Lmin,Lmax".
    #[arg(long, value_name = "LMIN,LMAX")]
    kmax: Option<String>,
    /// Λ values on the k_max grid.
    #[arg(long, default_value_t = 12)]
    kmax_points: usize,
    /// Output directory.
    #[arg(long, default_value = "granclust-stability")]
    out: PathBuf,
}

fn pair(flag: &str, s: &str) -> Result<(f64, f64)> {
    let parts: Vec<&str> = s.split(',').collect();
    let bad = || anyhow::anyhow!("{flag} = {s:?}: must be two numbers \"a,b\" with 0 < a < b");
    if parts.len() != 2 {
        return Err(bad());
    }
    let a: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let b: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    if !(a.is_finite() && b.is_finite() && a > 0.0 && b > a) {
        return Err(bad());
    }
    Ok((a, b))
}

pub fn run(a: StabilityArgs) -> Result<u8> {
    if a.lambda.is_none() && a.kmax.is_none() {
        bail!("give --lambda L for the curve k(f), or --kmax Lmin,Lmax for k_max(Λ), or both");
    }
    if !(5..=10_000).contains(&a.points) || !(2..=200).contains(&a.kmax_points) {
        bail!("--points must be in 5..=10000 and --kmax-points in 2..=200");
    }
    // Every input is checked before the output directory is created.
    if let Some(lambda) = a.lambda
        && !(lambda.is_finite() && lambda > 0.0 && lambda <= 1e12)
    {
        bail!("--lambda = {lambda}: must be a finite number in (0, 1e12]");
    }
    let f_range = match &a.f_range {
        Some(s) => {
            let (x, y) = pair("--f-range", s)?;
            if y >= 1.0 {
                bail!("--f-range = {s:?}: f must stay below 1");
            }
            Some((x, y))
        }
        None => None,
    };
    let kmax_range = match &a.kmax {
        Some(k) => {
            let (lo, hi) = pair("--kmax", k)?;
            if hi > 1e12 {
                bail!("--kmax = {k:?}: Λ above 1e12 is outside the solver's range");
            }
            Some((lo, hi))
        }
        None => None,
    };
    std::fs::create_dir_all(&a.out)
        .map_err(|e| anyhow::anyhow!("cannot create output directory {}: {e}", a.out.display()))?;
    if let Some(lambda) = a.lambda {
        curve(&a, lambda, f_range)?;
    }
    if let Some((lo, hi)) = kmax_range {
        kmax(&a.out, lo, hi, a.kmax_points)?;
    }
    eprintln!("granclust stability: outputs in {}", a.out.display());
    Ok(EXIT_OK)
}

fn curve(a: &StabilityArgs, lambda: f64, f_range: Option<(f64, f64)>) -> Result<()> {
    let (fa, fb) = match f_range {
        Some(r) => r,
        None => {
            let fs = f_scan(240);
            let pb = Progress::new("granclust stability: scanning f", "f values", fs.len() as f64);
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
                _ => {
                    eprintln!(
                        "granclust stability: no marginal solution for any f at Λ = {lambda}: the symmetric state is stable for every k"
                    );
                    (1e-5, 0.99)
                }
            }
        }
    };
    let mut csv = String::from("f,k_shooting,k_matrix\n");
    let (mut fs, mut ks) = (vec![], vec![]);
    let mut kmax: (f64, f64) = (0.0, f64::NAN);
    let mut worst: f64 = 0.0;
    let pb = Progress::new("granclust stability: k(f)", "points", a.points as f64);
    for i in 0..a.points {
        let f = fa + (fb - fa) * i as f64 / (a.points - 1) as f64;
        let k1 = k_shooting(lambda, f)?;
        let k2 = if k1.is_some() { k_matrix(lambda, f, 20_000)? } else { None };
        if let (Some(x), Some(y)) = (k1, k2) {
            worst = worst.max((x - y).abs());
        }
        let show = |k: Option<f64>| k.map_or("NaN".to_string(), |v| v.to_string());
        let _ = writeln!(csv, "{f},{},{}", show(k1), show(k2));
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
    atomic::write(&a.out.join("stability_kf.csv"), csv.as_bytes())?;
    let inside: Vec<f64> = fs.iter().zip(&ks).filter(|(_, k)| k.is_finite()).map(|(f, _)| *f).collect();
    eprintln!(
        "granclust stability: Λ = {lambda:e}: k_max = {:.5} at f = {:.5}; solutions for f in [{:.5}, {:.5}]; methods differ by at most {worst:.1e}",
        kmax.0,
        kmax.1,
        inside.first().copied().unwrap_or(f64::NAN),
        inside.last().copied().unwrap_or(f64::NAN)
    );
    plot_curve(&a.out, lambda, &fs, &ks)?;
    Ok(())
}

fn plot_curve(dir: &Path, lambda: f64, fs: &[f64], ks: &[f64]) -> Result<()> {
    use granclust::plot::{Figure, both, tick_label};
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

fn kmax(dir: &Path, lo: f64, hi: f64, n: usize) -> Result<()> {
    let mut csv = String::from("lambda,ln_lambda,k_max,f_at_k_max\n");
    let (mut xs, mut ys) = (vec![], vec![]);
    let pb = Progress::new("granclust stability: k_max(Λ)", "Λ values", n as f64);
    for i in 0..n {
        let lam = (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp();
        let r = stability::k_max(lam, 240)?;
        let (k, f) = r.unwrap_or((f64::NAN, f64::NAN));
        let _ = writeln!(csv, "{lam},{},{k},{f}", lam.ln());
        pb.println(&format!("granclust stability: Λ = {lam:.4e}: k_max = {k:.5} at f = {f:.5}"));
        xs.push(lam.ln());
        ys.push(k);
        pb.set((i + 1) as f64, String::new);
    }
    pb.finish();
    atomic::write(&dir.join("stability_kmax.csv"), csv.as_bytes())?;
    use granclust::plot::{Axes, Legend, Series, Style, XyFigure, both};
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
    Ok(())
}
