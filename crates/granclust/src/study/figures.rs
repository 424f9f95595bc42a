//! The study's figures regenerated from a sweep: snapshots, profiles against theory, n_max and
//! σ versus N, ln P versus r_m², the marginal-stability curves, and h/k versus N; each PNG +
//! SVG with the CSV behind it (typed rows), and a `figures.md` index.

use super::figure_runs::{self, NRuns, RunKind, time_text};
use crate::error::{Result, ResultExt};
use crate::io::{atomic, snapshot, table};
use crate::plan::System;
use crate::plot::{Axes, InsetFigure, Legend, Panels, Series, SnapshotFigure, Style, XyFigure, both};
use crate::run::analyze::{ComPdfRow, ProfileRow};
use crate::sweep::{self, EngineKind, Plan};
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
    let mut per_sweep = vec![];
    let mut scene: Option<(crate::scene::Scene, &PathBuf)> = None;
    for dir in &a.dirs {
        let plan = Plan::read(dir)?;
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
    let runs = figure_runs::merge(per_sweep, a.engine);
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
    let names: Vec<String> = a.dirs.iter().map(|d| d.display().to_string()).collect();
    let (what, sweep_col, sweep_sep) = if a.dirs.len() == 1 {
        (format!("the sweep in {}", names[0]), "", "")
    } else {
        (format!("the sweeps in {}", names.join(", ")), " sweep |", " --- |")
    };
    let _lock = crate::io::lock::DirLock::acquire(&out, "figures", false)?;
    let total_runs: usize = runs.iter().map(|r| r.dirs.len()).sum();
    let mut index = format!(
        "# Figures of {what}\n\n{total_runs} {which} runs, N = {ns:?}; R = {radius}, ε = {}. \
         Regenerate with `granclust figures {}{}`.\n\n\
         | N |{sweep_col} engine | runs | production per run | completed there, not drawn (another engine, t_c or sweep) |\n\
         | --- |{sweep_sep} --- | --- | --- | --- |\n",
        scene.collisions.restitution,
        names.join(" "),
        if a.dirs.len() > 1 { format!(" --out {}", out.display()) } else { String::new() }
    );
    for r in &runs {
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
    fig1(&mut cx)?;
    step();
    say("Fig. 2, profiles against the hydrostatic theory");
    fig2(&mut cx)?;
    step();
    say("Fig. 3, n_max and sigma against N");
    fig3(&mut cx, &aggs)?;
    step();
    say("Fig. 4, centre-of-mass PDFs");
    fig4(&mut cx)?;
    step();
    fig_hk(&mut cx, &aggs)?;
    step();
    if a.no_stability {
        let _ = writeln!(cx.index, "- Fig. 2b skipped (`--no-stability`).");
    } else {
        say("Fig. 2b, marginal-stability curves (about 30 s; --no-stability skips it)");
        fig2b(&mut cx, a.stability_points, a.kmax_points)?;
        step();
    }
    atomic::write(&cx.out.join("figures.md"), cx.index.as_bytes())?;
    Ok(cx.out)
}

/// A row of `fig1_snapshots.csv`: a disk centre (positions in d, origin at the circle's centre).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Fig1Row {
    /// N of the run.
    pub n: usize,
    /// x / d.
    pub x_over_d: f64,
    /// y / d.
    pub y_over_d: f64,
}

/// Fig. 1: the last snapshot of the first seed at three N.
fn fig1(cx: &mut Ctx) -> Result<()> {
    let ns: Vec<usize> = cx.runs.iter().map(|r| r.n).collect();
    let pick = spread(&ns, 3);
    let mut frames = vec![];
    let mut csv: Vec<Fig1Row> = vec![];
    for &n in &pick {
        let dir = &cx.dirs(n)[0];
        let s = snapshot::read(&dir.join("snapshots.bin")).with_context(|| dir.display().to_string())?;
        let last = s.frames.last().ok_or_else(|| crate::err!("{}: no snapshots", dir.display()))?;
        let x: Vec<[f64; 2]> = last.x.clone();
        csv.extend(x.iter().map(|p| Fig1Row { n, x_over_d: p[0], y_over_d: p[1] }));
        frames.push((n, x));
    }
    let titles: Vec<String> = frames.iter().map(|(n, _)| format!("N = {n}")).collect();
    let panels: Vec<SnapshotFigure> = frames
        .iter()
        .zip(&titles)
        .map(|((_, x), t)| {
            let k = x.len().max(1) as f64;
            let com = x.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0] / k, a[1] + p[1] / k]);
            SnapshotFigure {
                title: t,
                x,
                radius: cx.radius,
                diameter: cx.diameter,
                inset_at: com,
                inset_side: 14.0 * cx.diameter,
                target_px: 560,
            }
        })
        .collect();
    let (w, h) = panels.first().map_or((600, 600), |p| p.size());
    both(&cx.out, "fig1_snapshots", (w * panels.len() as u32, h), &Panels { panels })?;
    table::write(&cx.out.join("fig1_snapshots.csv"), &csv)?;
    cx.entry("fig1_snapshots", "fig1_snapshots.csv", &format!("Fig. 1: the last snapshot at N = {pick:?} (first seed), disks to scale, inset magnifying the centre of mass"));
    Ok(())
}

/// Profile of one N, averaged over seeds: (r_mid, n_com, err_com, n_box, err_box).
type Binned = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

fn profile_of(dirs: &[PathBuf]) -> Result<Binned> {
    let mut com = vec![];
    let mut bx = vec![];
    let mut r = vec![];
    for d in dirs {
        let c: Vec<ProfileRow> = table::read(&d.join("profile.csv"))?;
        r = c.iter().map(|b| b.r_mid_over_r).collect();
        com.push((c.iter().map(|b| b.n_over_nc_com).collect(), c.iter().map(|b| b.n_over_nc_com_error).collect()));
        bx.push((c.iter().map(|b| b.n_over_nc_box).collect(), c.iter().map(|b| b.n_over_nc_box_error).collect()));
    }
    let (nc, ec) = mean_bins(&com);
    let (nb, eb) = mean_bins(&bx);
    Ok((r, nc, ec, nb, eb))
}

/// A row of `fig2_profiles.csv`: one radial bin at one N, averaged over seeds, with both
/// theories.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Fig2Row {
    /// N.
    pub n: usize,
    /// Bin centre r/R.
    #[serde(rename = "r_mid_over_R")]
    pub r_mid_over_r: f64,
    /// n/n_c about the centre of mass.
    pub n_over_nc_com: f64,
    /// Its error (propagated over seeds).
    pub n_over_nc_com_error: f64,
    /// n/n_c about the box centre.
    pub n_over_nc_box: f64,
    /// Its error.
    pub n_over_nc_box_error: f64,
    /// Grossman hydrostatics.
    pub grossman: f64,
    /// Enskog-type hydrostatics.
    pub enskog: f64,
    /// The runs' kind: native, native_tc or lammps.
    pub engine: String,
    /// The TC model's t_c of native_tc runs.
    pub tc: Option<f64>,
    /// Production (sampled simulated time) of each run.
    pub production_per_run: f64,
}

/// Fig. 2: engine profiles (about the centre of mass) against Grossman (solid) and
/// Enskog-type (dashed) hydrostatics, four N.
fn fig2(cx: &mut Ctx) -> Result<()> {
    let pick = cx.profile_pick();
    let grid: Vec<f64> = (0..=200).map(|i| i as f64 / 200.0).collect();
    let g = Grossman::from_system(cx.radius / cx.diameter, cx.eps);
    let e = Enskog::from_system(cx.radius / cx.diameter, cx.eps);
    let mut csv: Vec<Fig2Row> = vec![];
    struct Panel {
        title: String,
        label: String,
        color: RGBColor,
        r: Vec<f64>,
        n: Vec<f64>,
        e: Vec<f64>,
        g: Vec<f64>,
        s: Vec<f64>,
    }
    let mut panels = vec![];
    for &n in &pick {
        let at = cx.at(n);
        let (kind, production, dirs) = (at.kind, at.production, at.dirs.clone());
        let (r, nc, ec, nb, eb) = profile_of(&dirs)?;
        let f = cx.f_of(n);
        let gb = hydrostatic::shoot(&g, f, &r)?;
        let en = hydrostatic::shoot(&e, f, &r)?;
        csv.extend((0..r.len()).map(|i| Fig2Row {
            n,
            r_mid_over_r: r[i],
            n_over_nc_com: nc[i],
            n_over_nc_com_error: ec[i],
            n_over_nc_box: nb[i],
            n_over_nc_box_error: eb[i],
            grossman: gb.density[i],
            enskog: en.density[i],
            engine: kind.key().into(),
            tc: kind.tc(),
            production_per_run: production,
        }));
        let gl = hydrostatic::shoot(&g, f, &grid)?;
        let el = hydrostatic::shoot(&e, f, &grid)?;
        panels.push(Panel {
            title: format!("N = {n}, f = {f:.4}"),
            label: format!("{} ({} × {} t.u.)", kind.label(), seeds(dirs.len()), time_text(production)),
            color: kind_color(kind),
            r,
            n: nc,
            e: ec,
            g: gl.density,
            s: el.density,
        });
    }
    // Each panel scaled to its own data (a dilute N is not squashed under a dense one).
    let ymax = |p: &Panel| {
        p.n.iter()
            .zip(&p.e)
            .map(|(n, e)| n + e)
            .chain(p.g.iter().cloned())
            .chain(p.s.iter().cloned())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
            * 1.1
    };
    let figs: Vec<XyFigure> = panels
        .iter()
        .map(|p| XyFigure {
            axes: Axes {
                title: &p.title,
                x_label: "r / R",
                y_label: "n / n_c",
                x: (0.0, 1.0),
                y: (0.0, ymax(p).max(1e-3)),
            },
            series: vec![
                Series { label: &p.label, x: &p.r, y: &p.n, err: &p.e, color: p.color, style: Style::Points },
                Series { label: "Grossman", x: &grid, y: &p.g, err: &[], color: COLORS[1], style: Style::Line },
                Series { label: "Enskog-type", x: &grid, y: &p.s, err: &[], color: COLORS[2], style: Style::Dashed },
            ],
            hlines: vec![1.0],
            vlines: vec![],
            log_x: false,
            legend: Legend::UpperRight,
        })
        .collect();
    let w = 560 * figs.len() as u32;
    both(&cx.out, "fig2_profiles", (w, 480), &Panels { panels: figs })?;
    table::write(&cx.out.join("fig2_profiles.csv"), &csv)?;
    cx.entry(
        "fig2_profiles",
        "fig2_profiles.csv",
        &format!(
            "Fig. 2: n/n_c about the instantaneous centre of mass (points, error bars propagated over seeds) \
             against the Grossman (solid) and Enskog-type (dashed) hydrostatic profiles at N = {pick:?}; \
             each legend names the runs' engine, their number and each run's production in time units (t.u.); \
             the CSV also holds the profile about the box centre"
        ),
    );
    Ok(())
}

/// A row of `fig3_nmax_sigma.csv`: one N, combined over seeds, with both theories and the
/// independent-disk guide.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Fig3Row {
    /// N.
    pub n: usize,
    /// Mean density over close packing.
    pub f: f64,
    /// n_max/n_c about the box centre.
    pub n_max_over_nc_box: f64,
    /// Its error (the larger of propagated and seed-to-seed).
    pub n_max_over_nc_box_error: f64,
    /// n_max/n_c about the centre of mass.
    pub n_max_over_nc_com: f64,
    /// Its error.
    pub n_max_over_nc_com_error: f64,
    /// Grossman's n_max/n_c.
    pub n_max_over_nc_grossman: f64,
    /// Enskog-type n_max/n_c.
    pub n_max_over_nc_enskog: f64,
    /// σ/R.
    #[serde(rename = "sigma_over_R")]
    pub sigma_over_r: f64,
    /// Its error.
    #[serde(rename = "sigma_over_R_error")]
    pub sigma_over_r_error: f64,
    /// (R_w/R)/√(2N) of independent disks.
    #[serde(rename = "sigma_over_R_independent")]
    pub sigma_over_r_independent: f64,
    /// The runs' kind: native, native_tc or lammps.
    pub engine: String,
    /// The TC model's t_c of native_tc runs.
    pub tc: Option<f64>,
    /// Runs combined.
    pub runs: usize,
    /// Production (sampled simulated time) of each run: the bars' length of sampling.
    pub production_per_run: f64,
}

/// Fig. 3: n_max/n_c and σ/R versus N.
/// The rows of fig3_nmax_sigma.csv: each N's combined numbers with both theories and the
/// independent-disk guide.
fn fig3_rows(cx: &Ctx, aggs: &[sweep::Aggregate]) -> Result<Vec<Fig3Row>> {
    let g = Grossman::from_system(cx.radius / cx.diameter, cx.eps);
    let e = Enskog::from_system(cx.radius / cx.diameter, cx.eps);
    // Independent disks uniform in the disk of radius R_w = R − d/2: ⟨r_m²⟩ = R_w²/(2N).
    let rw = (cx.radius - 0.5 * cx.diameter) / cx.radius;
    let mut csv = vec![];
    for a in aggs {
        let (Some(b), Some(c), Some(s)) = (a.n_max_over_nc, a.n_max_over_nc_com, a.sigma_over_r) else { continue };
        let f = cx.f_of(a.n);
        let at = cx.at(a.n);
        csv.push(Fig3Row {
            n: a.n,
            f,
            n_max_over_nc_box: b.mean,
            n_max_over_nc_box_error: honest(&b),
            n_max_over_nc_com: c.mean,
            n_max_over_nc_com_error: honest(&c),
            n_max_over_nc_grossman: hydrostatic::shoot(&g, f, &[0.0])?.n_max_over_nc,
            n_max_over_nc_enskog: hydrostatic::shoot(&e, f, &[0.0])?.n_max_over_nc,
            sigma_over_r: s.mean,
            sigma_over_r_error: honest(&s),
            sigma_over_r_independent: rw / (2.0 * a.n as f64).sqrt(),
            engine: at.kind.key().into(),
            tc: at.kind.tc(),
            runs: at.dirs.len(),
            production_per_run: at.production,
        });
    }
    Ok(csv)
}

/// 60 N over the axis (geometric on a log axis) where the box is below close packing
/// (`f(N)` < 0.98).
fn theory_grid(xlo: f64, xhi: f64, log: bool, f: impl Fn(usize) -> f64) -> Vec<f64> {
    (1..=60)
        .map(|i| if log { xlo * (xhi / xlo).powf(i as f64 / 60.0) } else { xhi * i as f64 / 60.0 })
        .filter(|&n| f(n as usize) < 0.98)
        .collect()
}

/// Grossman's and Enskog's n_max/n_c at each N of `ns`.
fn theory_n_max(cx: &Ctx, ns: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let g = Grossman::from_system(cx.radius / cx.diameter, cx.eps);
    let e = Enskog::from_system(cx.radius / cx.diameter, cx.eps);
    let at = |c: &dyn Fn(f64) -> Result<f64>| ns.iter().map(|&n| c(n)).collect::<Result<Vec<f64>>>();
    let tg = at(&|n| Ok(hydrostatic::shoot(&g, cx.f_of(n as usize), &[0.0])?.n_max_over_nc))?;
    let te = at(&|n| Ok(hydrostatic::shoot(&e, cx.f_of(n as usize), &[0.0])?.n_max_over_nc))?;
    Ok((tg, te))
}

fn fig3(cx: &mut Ctx, aggs: &[sweep::Aggregate]) -> Result<()> {
    let csv = fig3_rows(cx, aggs)?;
    let rw = (cx.radius - 0.5 * cx.diameter) / cx.radius;
    let col = |f: fn(&Fig3Row) -> f64| csv.iter().map(f).collect::<Vec<f64>>();
    let nx = col(|r| r.n as f64);
    let (nb, nbe) = (col(|r| r.n_max_over_nc_box), col(|r| r.n_max_over_nc_box_error));
    let (ncm, nce) = (col(|r| r.n_max_over_nc_com), col(|r| r.n_max_over_nc_com_error));
    let (sg, sge) = (col(|r| r.sigma_over_r), col(|r| r.sigma_over_r_error));
    // One series per kind of run (engine, TC model), each in its own colour.
    let mut kinds: Vec<RunKind> = vec![];
    for r in &csv {
        let k = cx.at(r.n).kind;
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    struct Group {
        label_com: String,
        label_sigma: String,
        color: RGBColor,
        x: Vec<f64>,
        ncm: Vec<f64>,
        nce: Vec<f64>,
        sg: Vec<f64>,
        sge: Vec<f64>,
    }
    let groups: Vec<Group> = kinds
        .iter()
        .map(|&k| {
            let rows: Vec<&Fig3Row> = csv.iter().filter(|r| cx.at(r.n).kind == k).collect();
            let c = |f: fn(&Fig3Row) -> f64| rows.iter().map(|r| f(r)).collect::<Vec<f64>>();
            Group {
                label_com: format!("{}, about the centre of mass", k.label()),
                label_sigma: k.label(),
                color: kind_color(k),
                x: c(|r| r.n as f64),
                ncm: c(|r| r.n_max_over_nc_com),
                nce: c(|r| r.n_max_over_nc_com_error),
                sg: c(|r| r.sigma_over_r),
                sge: c(|r| r.sigma_over_r_error),
            }
        })
        .collect();
    let log = spans_decades(&nx);
    let (xlo, xhi) = n_range(&nx, log);
    // Theory curves on a grid that suits the axis (geometric on a log axis), short of the
    // box's close packing (f < 1: the hydrostatic problem has no solution there), which the
    // axis's padding passes when the largest N is near it.
    let tn = theory_grid(xlo, xhi, log, |n| cx.f_of(n));
    let (tg, te) = theory_n_max(cx, &tn)?;
    let nmin = nx.iter().cloned().fold(f64::INFINITY, f64::min);
    let guide_n: Vec<f64> = tn.iter().cloned().filter(|&n| n >= 2.0 && n >= 0.7 * nmin).collect();
    let guide: Vec<f64> = guide_n.iter().map(|n| rw / (2.0 * n).sqrt()).collect();
    // Autoscaled with padding: the data with their bars and the theory over the data's N.
    let (lo1, hi1) = crate::plot::padded_range(
        nb.iter()
            .zip(&nbe)
            .flat_map(|(v, e)| [v - e, v + e])
            .chain(ncm.iter().zip(&nce).flat_map(|(v, e)| [v - e, v + e]))
            .chain(tg.iter().cloned())
            .chain(te.iter().cloned()),
        0.0,
    );
    let pad1 = 0.08 * (hi1 - lo1).max(1e-3);
    let smax = sg.iter().zip(&sge).map(|(s, e)| s + e).chain(guide.iter().take(1).cloned()).fold(0.0, f64::max) * 1.15;
    let figs = vec![
        XyFigure {
            axes: Axes {
                title: "Peak density versus N",
                x_label: "N",
                y_label: "n_max / n_c",
                x: (xlo, xhi),
                y: ((lo1 - pad1).max(0.0), hi1 + pad1),
            },
            series: groups
                .iter()
                .map(|g| Series {
                    label: &g.label_com,
                    x: &g.x,
                    y: &g.ncm,
                    err: &g.nce,
                    color: g.color,
                    style: Style::Points,
                })
                .chain([
                    Series {
                        label: "about the box centre",
                        x: &nx,
                        y: &nb,
                        err: &nbe,
                        color: COLORS[3],
                        style: Style::Points,
                    },
                    Series { label: "Grossman", x: &tn, y: &tg, err: &[], color: COLORS[1], style: Style::Line },
                    Series { label: "Enskog-type", x: &tn, y: &te, err: &[], color: COLORS[2], style: Style::Dashed },
                ])
                .collect(),
            hlines: vec![1.0],
            vlines: vec![],
            log_x: log,
            legend: Legend::Below,
        },
        XyFigure {
            axes: Axes {
                title: "Centre-of-mass spread versus N",
                x_label: "N",
                y_label: "σ / R",
                x: (xlo, xhi),
                y: (0.0, smax.max(1e-3)),
            },
            series: groups
                .iter()
                .map(|g| Series {
                    label: &g.label_sigma,
                    x: &g.x,
                    y: &g.sg,
                    err: &g.sge,
                    color: g.color,
                    style: Style::Points,
                })
                .chain([Series {
                    label: "independent disks, (R_w/R)/√(2N)",
                    x: &guide_n,
                    y: &guide,
                    err: &[],
                    color: COLORS[1],
                    style: Style::Dashed,
                }])
                .collect(),
            hlines: vec![],
            vlines: vec![],
            log_x: log,
            legend: Legend::Below,
        },
    ];
    both(&cx.out, "fig3_nmax_sigma", (1300, 520), &Panels { panels: figs })?;
    table::write(&cx.out.join("fig3_nmax_sigma.csv"), &csv)?;
    cx.entry(
        "fig3_nmax_sigma",
        "fig3_nmax_sigma.csv",
        "Fig. 3: (a) n_max/n_c versus N from the runs (about the centre of mass, one colour per engine: \
         native blue, native with the TC model orange, LAMMPS black; about the box centre purple) \
         and from Grossman and Enskog-type hydrostatics; (b) σ/R versus N with the N^(-1/2) guide of \
         independent disks, ⟨r_m²⟩ = R_w²/(2N). Error bars: the larger of the propagated error and the \
         seed-to-seed standard error; the CSV gives each point's engine, runs and production per run \
         (the table above), which set how far the bars can be trusted (docs/coverage.md)",
    );
    Ok(())
}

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
fn fig4(cx: &mut Ctx) -> Result<()> {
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
fn fig_hk(cx: &mut Ctx, aggs: &[sweep::Aggregate]) -> Result<()> {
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

pub use crate::theory::stability::KmaxRow;

/// Fig. 2b: the marginal curves k(f) at Λ = 5·10⁴ and 10⁵, with k_max(ln Λ) as an inset.
/// The three computations run on separate threads.
fn fig2b(cx: &mut Ctx, points: usize, kmax_points: usize) -> Result<()> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_theory_grid_stops_short_of_close_packing() {
        // Close packing at N = 1000; the log axis of data up to N = 950 runs to 950 × 1.3.
        let f = |n: usize| n as f64 / 1000.0;
        let g = theory_grid(100.0 / 1.3, 950.0 * 1.3, true, f);
        assert!(g.len() > 40 && g.len() < 60, "{}", g.len());
        assert!(g.iter().all(|&n| f(n as usize) < 0.98) && *g.last().unwrap() > 900.0, "{g:?}");
        // Far from close packing: all 60 points, up to the axis's end.
        let g = theory_grid(0.0, 500.0, false, f);
        assert_eq!((g.len(), g[59]), (60, 500.0));
    }
}
