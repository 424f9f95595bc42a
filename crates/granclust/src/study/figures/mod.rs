//! The study's figures regenerated from a sweep: snapshots, profiles against theory, n_max and
//! σ versus N, ln P versus r_m², the marginal-stability curves, and h/k versus N; each PNG +
//! SVG with the CSV behind it (typed rows), and a `figures.md` index.

mod fig1;
mod fig2;
mod fig3;
mod fig3_from;
mod fig4;
mod hk;
mod marginal;
mod order;
#[cfg(test)]
mod tests;

pub use fig1::Fig1Row;
pub use fig2::Fig2Row;
pub use fig3::Fig3Row;
pub use fig3_from::{Fig3FromOptions, fig3_from};
pub use fig4::Fig4Row;
pub use hk::FigHkRow;
pub use marginal::{KmaxRow, MarginalRow};
pub use order::FigOrderRow;

use super::figure_runs::{self, NRuns, RunKind, time_text};
use crate::error::{Result, ResultExt};
use crate::io::{atomic, snapshot, table};
use crate::plan::System;
use crate::plot::{Axes, InsetFigure, Legend, Panels, Series, SnapshotFigure, Style, XyFigure, both};
use crate::run::analyze::{ComPdfRow, ProfileRow};
use crate::sweep::{self, EngineKind, SweepPlan};
use crate::theory::constitutive::{Enskog, Grossman};
use crate::theory::{hydrostatic, stability};
use plotters::style::RGBColor;
use serde::{Deserialize, Serialize};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// What `figures` needs.
pub struct FiguresOptions {
    /// The sweep directories: one, or several of the same box, disks, restitution and wall
    /// (each N drawn from one of them, [`figure_runs::merge`]).
    pub dirs: Vec<PathBuf>,
    /// Where the figures go (default DIR/figures; required with several sweeps).
    pub out: Option<PathBuf>,
    /// Which runs: one engine's, or `None` (auto): at each N the native engine's runs where
    /// there are any, LAMMPS's elsewhere (see [`figure_runs::select`]).
    pub engine: Option<EngineKind>,
    /// The N of Fig. 2 and Fig. 4 (default: four spread over the sweep, ends included).
    pub profile_ns: Option<Vec<usize>>,
    /// Points on each marginal curve k(f) of Fig. 2b.
    pub stability_points: usize,
    /// Λ values of the k_max(ln Λ) inset, log-spaced over 1e4..1e8.
    pub kmax_points: usize,
    /// Skip Fig. 2b.
    pub no_stability: bool,
    /// Say on stderr which figure is being drawn.
    pub progress: bool,
}

const COLORS: [RGBColor; 4] =
    [RGBColor(30, 80, 160), RGBColor(200, 40, 40), RGBColor(20, 140, 60), RGBColor(150, 60, 170)];

/// The colour of a kind of run's points (the theories keep red and green).
fn kind_color(k: RunKind) -> RGBColor {
    match k {
        RunKind::Native => COLORS[0],
        RunKind::NativeTc(_) => RGBColor(230, 130, 0),
        RunKind::Lammps => RGBColor(0, 0, 0),
    }
}

/// Mean over seeds of a per-bin value, with errors propagated: √(Σe²)/K.
fn mean_bins(values: &[(Vec<f64>, Vec<f64>)]) -> (Vec<f64>, Vec<f64>) {
    let k = values.len() as f64;
    let n = values.iter().map(|v| v.0.len()).min().unwrap_or(0);
    let mean = (0..n).map(|i| values.iter().map(|v| v.0[i]).sum::<f64>() / k).collect();
    let err = (0..n).map(|i| values.iter().map(|v| v.1[i].powi(2)).sum::<f64>().sqrt() / k).collect();
    (mean, err)
}

/// The ends of the f window where a curve k(f) has solutions (finite k).
fn window(f: &[f64], k: &[f64]) -> Vec<f64> {
    let inside: Vec<f64> = f.iter().zip(k).filter(|(_, k)| k.is_finite()).map(|(f, _)| *f).collect();
    match (inside.first(), inside.last()) {
        (Some(a), Some(b)) => vec![*a, *b],
        _ => vec![],
    }
}

/// "1 seed", "3 seeds".
fn seeds(k: usize) -> String {
    if k == 1 { "1 seed".into() } else { format!("{k} seeds") }
}

/// Whether values span more than a decade (then the axis is logarithmic).
fn spans_decades(xs: &[f64]) -> bool {
    let (lo, hi) = xs
        .iter()
        .filter(|x| x.is_finite() && **x > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
    hi > 10.0 * lo
}

/// An x range for N values: padded linearly from 0, or by a factor on a log axis.
fn n_range(xs: &[f64], log: bool) -> (f64, f64) {
    let (lo, hi) = xs.iter().fold((f64::INFINITY, 1.0f64), |(l, h), &x| (l.min(x), h.max(x)));
    if log { (lo / 1.3, hi * 1.3) } else { (0.0, hi * 1.05) }
}

/// Up to `k` values spread evenly over a sorted list (always its ends).
fn spread(ns: &[usize], k: usize) -> Vec<usize> {
    if ns.len() <= k {
        return ns.to_vec();
    }
    let mut out: Vec<usize> = (0..k).map(|i| ns[(i * (ns.len() - 1) + (k - 1) / 2) / (k - 1)]).collect();
    out.dedup();
    out
}

/// Error bar of a quantity combined over seeds: the larger of the propagated error and the
/// seed-to-seed standard error, so neither hides the other.
fn honest(c: &sweep::Combined) -> f64 {
    c.spread_error.map_or(c.error, |s| s.max(c.error))
}

struct Ctx {
    out: PathBuf,
    radius: f64,
    diameter: f64,
    eps: f64,
    /// The runs drawn at each N, in order of N.
    runs: Vec<NRuns>,
    /// The N of Fig. 2 and Fig. 4 when the user chose them.
    profile_ns: Option<Vec<usize>>,
    index: String,
}

impl Ctx {
    /// The box, disks and restitution of the sweeps.
    fn sys(&self) -> fig3::Sys {
        fig3::Sys { radius: self.radius, diameter: self.diameter, eps: self.eps }
    }

    fn f_of(&self, n: usize) -> f64 {
        crate::theory::mean_density_over_close_packing(n, self.radius, self.diameter)
    }

    /// The runs at N (N is always one of `runs`).
    fn at(&self, n: usize) -> &NRuns {
        self.runs.iter().find(|r| r.n == n).expect("N picked from the runs")
    }

    /// The completed run directories at N.
    fn dirs(&self, n: usize) -> &[PathBuf] {
        &self.at(n).dirs
    }

    /// The N of Fig. 2 and Fig. 4: the user's, or four spread over the sweep.
    fn profile_pick(&self) -> Vec<usize> {
        let ns: Vec<usize> = self.runs.iter().map(|r| r.n).collect();
        self.profile_ns.clone().unwrap_or_else(|| spread(&ns, 4))
    }

    fn entry(&mut self, stem: &str, csv: &str, what: &str) {
        let _ = writeln!(self.index, "- **{stem}** (`{stem}.png`, `{stem}.svg`; data `{csv}`): {what}");
    }
}

/// Refuses to draw two sweeps together unless they hold the same system (the planner's
/// [`System`]: box, disk size and mass, restitution, wall temperature; N, t_c, run lengths
/// and engines may differ).
fn same_system(a: &crate::scene::Scene, da: &Path, b: &crate::scene::Scene, db: &Path) -> Result<()> {
    let (Some(sa), Some(sb)) = (System::of(a), System::of(b)) else {
        crate::fail!(
            "{} and {}: figures of several sweeps need a circle with a thermal wall in each",
            da.display(),
            db.display()
        );
    };
    if let Some((key, va, vb)) = sa.first_difference(&sb) {
        crate::fail!(
            "{}: {key} = {vb}, but {} has {va}: figures of several sweeps need the same box, disks, restitution and wall",
            db.display(),
            da.display()
        );
    }
    Ok(())
}

/// The sweeps of `a.dirs` read: their common scene and the runs to draw at each N.
fn read_sweeps(a: &FiguresOptions, which: &str) -> Result<(crate::scene::Scene, Vec<NRuns>)> {
    let mut per_sweep = vec![];
    let mut scene: Option<(crate::scene::Scene, &PathBuf)> = None;
    for dir in &a.dirs {
        let plan = SweepPlan::read(dir)?;
        if let Some(h) = crate::io::lock::writer(dir) {
            eprintln!(
                "granclust figures: note: the sweep in {} is in progress ({h}): figures of its completed runs",
                dir.display()
            );
        }
        let rows = sweep::exec::rows(dir, &plan)?;
        let runs = figure_runs::select(dir, &plan, &rows, a.engine)?;
        let Some(first) = runs.first() else {
            crate::fail!(
                "{}: no {which} runs to draw (`granclust sweep --collect {}` lists the runs and why)",
                dir.display(),
                dir.display()
            );
        };
        let job = plan.jobs.iter().find(|j| j.dir == first.rows[0].dir).expect("a completed row has a job");
        let s = sweep::exec::job_scene(&plan, job)?;
        match &scene {
            None => scene = Some((s, dir)),
            Some((s0, d0)) => same_system(s0, d0, &s, dir)?,
        }
        per_sweep.push(runs);
    }
    let (scene, _) = scene.expect("at least one sweep");
    Ok((scene, figure_runs::merge(per_sweep, a.engine)))
}

/// The head of `figures.md`: what was drawn, from which sweeps, and the runs at each N.
fn index_head(a: &FiguresOptions, out: &Path, runs: &[NRuns], which: &str, radius: f64, eps: f64) -> String {
    let ns: Vec<usize> = runs.iter().map(|r| r.n).collect();
    let names: Vec<String> = a.dirs.iter().map(|d| d.display().to_string()).collect();
    let (what, sweep_col, sweep_sep) = if a.dirs.len() == 1 {
        (format!("the sweep in {}", names[0]), "", "")
    } else {
        (format!("the sweeps in {}", names.join(", ")), " sweep |", " --- |")
    };
    let total_runs: usize = runs.iter().map(|r| r.dirs.len()).sum();
    let mut index = format!(
        "# Figures of {what}\n\n{total_runs} {which} runs, N = {ns:?}; R = {radius}, ε = {eps}. \
         Regenerate with `granclust figures {}{}`.\n\n\
         | N |{sweep_col} engine | runs | production per run | completed there, not drawn (another engine, t_c or sweep) |\n\
         | --- |{sweep_sep} --- | --- | --- | --- |\n",
        names.join(" "),
        if a.dirs.len() > 1 { format!(" --out {}", out.display()) } else { String::new() }
    );
    for r in runs {
        let from = match a.dirs.len() {
            1 => String::new(),
            _ => {
                let d = a.dirs.iter().find(|d| r.dirs[0].starts_with(d)).expect("a run lies in its sweep");
                format!(" {} |", d.display())
            }
        };
        let _ = writeln!(
            index,
            "| {} |{from} {} | {} | {} | {} |",
            r.n,
            r.kind.label(),
            r.dirs.len(),
            time_text(r.production),
            match r.left_out {
                0 => "–".to_string(),
                1 => "1 other run".to_string(),
                k => format!("{k} other runs"),
            }
        );
    }
    index.push('\n');
    index
}

/// Draws every figure of the sweeps in `a.dirs`; returns the output directory.
pub fn figures(a: &FiguresOptions) -> Result<PathBuf> {
    if !(3..=400).contains(&a.stability_points) || !(2..=40).contains(&a.kmax_points) {
        crate::fail!(
            "{} must be in 3..=400 and {} in 2..=40",
            crate::error::opt("stability_points"),
            crate::error::opt("kmax_points")
        );
    }
    let [first_dir, ..] = a.dirs.as_slice() else { crate::fail!("figures: no sweep directory given") };
    let which = a.engine.map_or_else(|| "completed".to_string(), |e| format!("completed {e}"));
    let (scene, runs) = read_sweeps(a, &which)?;
    let ns: Vec<usize> = runs.iter().map(|r| r.n).collect();
    if let Some(bad) = a.profile_ns.iter().flatten().find(|n| !ns.contains(n)) {
        crate::fail!("{} = {bad}: allowed: the N with {which} runs, {ns:?}", crate::error::opt("profile_n"));
    }
    let crate::scene::Container::Circle { radius } = scene.container else {
        crate::fail!("a sweep is always in a circle");
    };
    let out = match (&a.out, a.dirs.len()) {
        (Some(o), _) => o.clone(),
        (None, 1) => first_dir.join("figures"),
        (None, k) => {
            crate::fail!("{} is required with several sweep directories ({k} given)", crate::error::opt("out"))
        }
    };
    let _lock = crate::io::lock::DirLock::acquire(&out, "figures", false)?;
    let index = index_head(a, &out, &runs, &which, radius, scene.collisions.restitution);
    let aggs: Vec<sweep::Aggregate> = runs.iter().flat_map(|r| sweep::aggregate(&r.rows)).collect();
    let mut cx = Ctx {
        out,
        radius,
        diameter: scene.particles.diameter,
        eps: scene.collisions.restitution,
        runs,
        profile_ns: a.profile_ns.clone(),
        index,
    };
    let say = |what: &str| {
        if a.progress {
            eprintln!("granclust figures: {what}");
        }
    };
    // One step per figure; on a log a line every ~30 s says the long ones are still going.
    let total = if a.no_stability { 5.0 } else { 6.0 };
    let pb = if a.progress {
        crate::progress::Progress::new("granclust figures", "figures", total).with_heartbeat()
    } else {
        crate::progress::Progress::hidden()
    };
    let mut done = 0.0;
    let mut step = || {
        done += 1.0;
        pb.set(done, String::new);
    };
    say("Fig. 1, snapshots");
    fig1::fig1(&mut cx)?;
    step();
    say("Fig. 2, profiles against the hydrostatic theory");
    fig2::fig2(&mut cx)?;
    step();
    say("Fig. 3, n_max and sigma against N");
    fig3::fig3(&mut cx, &aggs)?;
    step();
    say("Fig. 4, centre-of-mass PDFs");
    fig4::fig4(&mut cx)?;
    step();
    hk::fig_hk(&mut cx, &aggs)?;
    order::fig_order(&mut cx)?;
    step();
    if a.no_stability {
        let _ = writeln!(cx.index, "- Fig. 2b skipped (`--no-stability`).");
    } else {
        say("Fig. 2b, marginal-stability curves (about 30 s; --no-stability skips it)");
        marginal::fig2b(&mut cx, a.stability_points, a.kmax_points)?;
        step();
    }
    atomic::write(&cx.out.join("figures.md"), cx.index.as_bytes())?;
    crate::record::readme::write_dir_readme(&cx.out, crate::record::readme::DirKind::Figures)?;
    Ok(cx.out)
}
