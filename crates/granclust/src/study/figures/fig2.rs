//! Fig. 2: the radial density profiles against the Grossman and Enskog-type hydrostatic
//! profiles of the same system.

use super::*;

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
pub(super) fn fig2(cx: &mut Ctx) -> Result<()> {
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
