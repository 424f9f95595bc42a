//! Fig. 3: n_max/n_c and σ/R against N, with the theories' n_max and the independent-disk
//! guide to σ.

use super::*;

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
    /// Whether every run's σ/R bar is reliable at its length (`analysis.estimates`); drawn
    /// filled when so, hollow when not.
    #[serde(rename = "sigma_over_R_reliable", default)]
    pub sigma_over_r_reliable: bool,
    /// The same for n_max/n_c about the centre of mass.
    #[serde(default)]
    pub n_max_over_nc_com_reliable: bool,
    /// The same for n_max/n_c about the box centre (false in a table written without it: drawn
    /// hollow).
    #[serde(default)]
    pub n_max_over_nc_box_reliable: bool,
}

impl Fig3Row {
    /// The kind of run the row holds, from its `engine` and `tc` columns.
    pub(super) fn kind(&self) -> RunKind {
        match (self.engine.as_str(), self.tc) {
            ("lammps", _) => RunKind::Lammps,
            (_, Some(tc)) => RunKind::NativeTc(tc),
            _ => RunKind::Native,
        }
    }
}

/// The estimates whose reliability Fig. 3 draws: σ/R, n_max/n_c about the centre of mass and
/// about the box centre.
pub(super) const RELIABILITY_KEYS: [&str; 3] = ["sigma_over_R", "n_max_over_nc_com", "n_max_over_nc"];

/// Whether every run in `dirs` reports each of [`RELIABILITY_KEYS`]' bars as reliable (false
/// when a run has no analysis or no such estimate); each summary read once.
fn all_reliable(dirs: &[std::path::PathBuf]) -> [bool; 3] {
    let verdicts: Vec<[bool; 3]> = dirs
        .iter()
        .map(|d| {
            let an = crate::record::summary::Summary::read(d).ok().and_then(|s| s.analysis);
            RELIABILITY_KEYS.map(|k| an.as_ref().and_then(|a| a.estimates.get(k)).is_some_and(|e| e.reliable))
        })
        .collect();
    std::array::from_fn(|i| !verdicts.is_empty() && verdicts.iter().all(|v| v[i]))
}

/// Fig. 3: n_max/n_c and σ/R versus N.
/// The rows of fig3_nmax_sigma.csv: each N's combined numbers with both theories and the
/// independent-disk guide.
pub(super) fn fig3_rows(cx: &Ctx, aggs: &[sweep::Aggregate]) -> Result<Vec<Fig3Row>> {
    let sys = cx.sys();
    let mut csv = vec![];
    for a in aggs {
        let (Some(b), Some(c), Some(s)) = (a.n_max_over_nc, a.n_max_over_nc_com, a.sigma_over_r) else { continue };
        let (f, grossman, enskog, independent) = sys.theory_at(a.n)?;
        let at = cx.at(a.n);
        let reliable = all_reliable(&at.dirs);
        csv.push(Fig3Row {
            n: a.n,
            f,
            n_max_over_nc_box: b.mean,
            n_max_over_nc_box_error: honest(&b),
            n_max_over_nc_com: c.mean,
            n_max_over_nc_com_error: honest(&c),
            n_max_over_nc_grossman: grossman,
            n_max_over_nc_enskog: enskog,
            sigma_over_r: s.mean,
            sigma_over_r_error: honest(&s),
            sigma_over_r_independent: independent,
            engine: at.kind.key().into(),
            tc: at.kind.tc(),
            runs: at.dirs.len(),
            production_per_run: at.production,
            sigma_over_r_reliable: reliable[0],
            n_max_over_nc_com_reliable: reliable[1],
            n_max_over_nc_box_reliable: reliable[2],
        });
    }
    Ok(csv)
}

/// 60 N over the axis (geometric on a log axis) where the box is below close packing
/// (`f(N)` < 0.98).
pub(super) fn theory_grid(xlo: f64, xhi: f64, log: bool, f: impl Fn(usize) -> f64) -> Vec<f64> {
    (1..=60)
        .map(|i| if log { xlo * (xhi / xlo).powf(i as f64 / 60.0) } else { xhi * i as f64 / 60.0 })
        .filter(|&n| f(n as usize) < 0.98)
        .collect()
}

/// The box, disks and restitution Fig. 3 is drawn for (its theories and guide).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Sys {
    pub(super) radius: f64,
    pub(super) diameter: f64,
    pub(super) eps: f64,
}

impl Sys {
    /// Mean density over close packing at N.
    pub(super) fn f_of(&self, n: usize) -> f64 {
        crate::theory::mean_density_over_close_packing(n, self.radius, self.diameter)
    }

    /// A row's theory columns at N: f, Grossman's and Enskog's n_max/n_c, and σ/R of
    /// independent disks uniform in the disk of radius R_w = R − d/2, ⟨r_m²⟩ = R_w²/(2N).
    pub(super) fn theory_at(&self, n: usize) -> Result<(f64, f64, f64, f64)> {
        let r_over_d = self.radius / self.diameter;
        let f = self.f_of(n);
        let g = hydrostatic::shoot(&Grossman::from_system(r_over_d, self.eps), f, &[0.0])?.n_max_over_nc;
        let e = hydrostatic::shoot(&Enskog::from_system(r_over_d, self.eps), f, &[0.0])?.n_max_over_nc;
        let rw = (self.radius - 0.5 * self.diameter) / self.radius;
        Ok((f, g, e, rw / (2.0 * n as f64).sqrt()))
    }
}

/// Grossman's and Enskog's n_max/n_c at each N of `ns`.
pub(super) fn theory_n_max(cx: &Sys, ns: &[f64]) -> Result<(Vec<f64>, Vec<f64>)> {
    let g = Grossman::from_system(cx.radius / cx.diameter, cx.eps);
    let e = Enskog::from_system(cx.radius / cx.diameter, cx.eps);
    let at = |c: &dyn Fn(f64) -> Result<f64>| ns.iter().map(|&n| c(n)).collect::<Result<Vec<f64>>>();
    let tg = at(&|n| Ok(hydrostatic::shoot(&g, cx.f_of(n as usize), &[0.0])?.n_max_over_nc))?;
    let te = at(&|n| Ok(hydrostatic::shoot(&e, cx.f_of(n as usize), &[0.0])?.n_max_over_nc))?;
    Ok((tg, te))
}

/// The points of (x, y, err) whose flag is `keep`.
type Split = (Vec<f64>, Vec<f64>, Vec<f64>);
fn split(x: &[f64], y: &[f64], e: &[f64], ok: &[bool], keep: bool) -> Split {
    let idx: Vec<usize> = (0..x.len()).filter(|&i| ok[i] == keep).collect();
    (idx.iter().map(|&i| x[i]).collect(), idx.iter().map(|&i| y[i]).collect(), idx.iter().map(|&i| e[i]).collect())
}

/// One labelled series of Fig. 3: (label, (colour, style), points).
type Part = (String, (RGBColor, Style), Split);

/// The n_max (centre of mass) and σ series of Fig. 3: per kind of run (engine, TC model) in its
/// own colour, filled where every run's bar is reliable, hollow where not.
fn kind_series(csv: &[Fig3Row]) -> (Vec<Part>, Vec<Part>) {
    // One series per kind of run (engine, TC model), each in its own colour.
    let mut kinds: Vec<RunKind> = vec![];
    for r in csv {
        let k = r.kind();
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
        n_ok: Vec<bool>,
        s_ok: Vec<bool>,
    }
    let groups: Vec<Group> = kinds
        .iter()
        .map(|&k| {
            let rows: Vec<&Fig3Row> = csv.iter().filter(|r| r.kind() == k).collect();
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
                n_ok: rows.iter().map(|r| r.n_max_over_nc_com_reliable).collect(),
                s_ok: rows.iter().map(|r| r.sigma_over_r_reliable).collect(),
            }
        })
        .collect();
    // Each kind's points in two series: filled where every run's bar is reliable, hollow
    // (with the production still needed in the analysis) where not.
    type Pick = fn(&Group) -> (&Vec<f64>, &Vec<f64>, &Vec<bool>);
    let parts = |label: &dyn Fn(&Group) -> String, y: Pick| {
        groups
            .iter()
            .flat_map(|g| {
                let (v, e, ok) = y(g);
                [
                    (label(g), (g.color, Style::Points), split(&g.x, v, e, ok, true)),
                    (
                        format!("{} (bar not yet reliable)", label(g)),
                        (g.color, Style::Hollow),
                        split(&g.x, v, e, ok, false),
                    ),
                ]
            })
            .collect::<Vec<Part>>()
    };
    (
        parts(&|g| g.label_com.clone(), |g| (&g.ncm, &g.nce, &g.n_ok)),
        parts(&|g| g.label_sigma.to_string(), |g| (&g.sg, &g.sge, &g.s_ok)),
    )
}

pub(super) fn fig3(cx: &mut Ctx, aggs: &[sweep::Aggregate]) -> Result<()> {
    let csv = fig3_rows(cx, aggs)?;
    draw(&cx.out, &cx.sys(), &csv)?;
    cx.entry("fig3_nmax_sigma", "fig3_nmax_sigma.csv", CAPTION);
    Ok(())
}

/// What `figures.md` says of Fig. 3.
pub(super) const CAPTION: &str = "Fig. 3: (a) n_max/n_c versus N from the runs (about the centre of mass, one colour per engine: \
     native blue, native with the TC model orange, LAMMPS black; about the box centre purple) \
     and from Grossman and Enskog-type hydrostatics; (b) σ/R versus N with the N^(-1/2) guide of \
     independent disks, ⟨r_m²⟩ = R_w²/(2N). Error bars: the larger of the propagated error and the \
     seed-to-seed standard error; filled where every run's bar is reliable at its length, hollow where \
     not (the runs' analysis.md names the production they still need); the CSV gives each point's \
     engine, runs, production per run and reliability (docs/validation/coverage.md)";

/// Draws `fig3_nmax_sigma.png`/`.svg` in `out` from its rows and writes them as
/// `fig3_nmax_sigma.csv`.
pub(super) fn draw(out: &Path, cx: &Sys, csv: &[Fig3Row]) -> Result<()> {
    let rw = (cx.radius - 0.5 * cx.diameter) / cx.radius;
    let col = |f: fn(&Fig3Row) -> f64| csv.iter().map(f).collect::<Vec<f64>>();
    let nx = col(|r| r.n as f64);
    let (nb, nbe) = (col(|r| r.n_max_over_nc_box), col(|r| r.n_max_over_nc_box_error));
    let (ncm, nce) = (col(|r| r.n_max_over_nc_com), col(|r| r.n_max_over_nc_com_error));
    let (sg, sge) = (col(|r| r.sigma_over_r), col(|r| r.sigma_over_r_error));
    let (n_parts, s_parts) = kind_series(csv);
    // About the box centre: one colour for every kind, filled where every run's bar is reliable.
    let nb_ok: Vec<bool> = csv.iter().map(|r| r.n_max_over_nc_box_reliable).collect();
    let box_parts = [
        ("about the box centre", split(&nx, &nb, &nbe, &nb_ok, true), Style::Points),
        ("about the box centre (bar not yet reliable)", split(&nx, &nb, &nbe, &nb_ok, false), Style::Hollow),
    ];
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
            series: n_parts
                .iter()
                .filter(|p| !p.2.0.is_empty())
                .map(|(label, (color, style), (x, y, e))| Series { label, x, y, err: e, color: *color, style: *style })
                .chain(box_parts.iter().filter(|p| !p.1.0.is_empty()).map(|(label, (x, y, e), style)| Series {
                    label,
                    x,
                    y,
                    err: e,
                    color: COLORS[3],
                    style: *style,
                }))
                .chain([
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
            series: s_parts
                .iter()
                .filter(|p| !p.2.0.is_empty())
                .map(|(label, (color, style), (x, y, e))| Series { label, x, y, err: e, color: *color, style: *style })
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
    both(out, "fig3_nmax_sigma", (1300, 520), &Panels { panels: figs })?;
    table::write(&out.join("fig3_nmax_sigma.csv"), csv)?;
    Ok(())
}
