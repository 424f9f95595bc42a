//! Fig. 3 redrawn from tables and single runs (`granclust figures --fig3-from`): rows of
//! `fig3_nmax_sigma.csv` files and analysed run directories merged, one row per N.

use super::fig3::{self, Fig3Row, Sys};
use crate::error::{Result, ResultExt};
use crate::io::{atomic, table};
use crate::record::summary::{Status, Summary};
use crate::sweep::EngineKind;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// What `granclust figures --fig3-from` draws.
#[derive(Debug, Clone)]
pub struct Fig3FromOptions {
    /// `fig3_nmax_sigma.csv` tables (of `granclust figures` or of this command) and run
    /// directories (`granclust run`, analysed), in any order.
    pub inputs: Vec<PathBuf>,
    /// Where the figure, its merged table and `figures.md` go.
    pub out: PathBuf,
}

/// Relative tolerance on a table's `f` against the box's f(N): a table from another box or
/// disk size differs by far more, round-off of a CSV by far less.
const F_TOLERANCE: f64 = 1e-9;

/// Draws Fig. 3 from the rows of `o.inputs` into `o.out`; returns `o.out`. The box, disks and
/// restitution are the run directories' (they must agree), or the embedded default scene's when
/// only tables are given; a table row whose `f` is not that box's f(N) is refused, as is an N
/// given twice.
pub fn fig3_from(o: &Fig3FromOptions) -> Result<PathBuf> {
    if o.inputs.is_empty() {
        crate::fail!("--fig3-from: no input given (allowed: fig3_nmax_sigma.csv files and run directories)");
    }
    let mut sys: Option<(Sys, &Path)> = None;
    let mut rows: Vec<(Fig3Row, &Path)> = vec![];
    for p in o.inputs.iter().filter(|p| p.is_dir()) {
        let (row, s) = row_of_run(p)?;
        match sys {
            None => sys = Some((s, p)),
            Some((s0, p0)) if s0 != s => crate::fail!(
                "{} and {}: not the same box, disk diameter and restitution (R = {}, d = {}, ε = {} against R = {}, d = {}, ε = {}); \
                 Fig. 3 draws one system",
                p0.display(),
                p.display(),
                s0.radius,
                s0.diameter,
                s0.eps,
                s.radius,
                s.diameter,
                s.eps
            ),
            Some(_) => {}
        }
        rows.push((row, p));
    }
    let sys = sys.map_or_else(default_sys, |s| s.0);
    for p in o.inputs.iter().filter(|p| !p.is_dir()) {
        let read: Vec<Fig3Row> = table::read_with_later_columns_defaulted(p)?;
        for r in read {
            let f = sys.f_of(r.n);
            if r.f.is_nan() || (r.f - f).abs() > F_TOLERANCE * f {
                crate::fail!(
                    "{}: N = {} has f = {} where the box drawn (R = {}, d = {}) gives {f}: a table of another system \
                     (allowed: tables of the runs' system, or of the embedded default scene when no run directory is given)",
                    p.display(),
                    r.n,
                    r.f,
                    sys.radius,
                    sys.diameter
                );
            }
            rows.push((r, p));
        }
    }
    rows.sort_by_key(|r| r.0.n);
    if let Some(w) = rows.windows(2).find(|w| w[0].0.n == w[1].0.n) {
        crate::fail!(
            "N = {} is in both {} and {}: give each N once (leave it out of one table, or drop one run)",
            w[0].0.n,
            w[0].1.display(),
            w[1].1.display()
        );
    }
    std::fs::create_dir_all(&o.out).with_context(|| format!("cannot create {}", o.out.display()))?;
    let _lock = crate::io::lock::DirLock::acquire(&o.out, "figures", false)?;
    let csv: Vec<Fig3Row> = rows.iter().map(|r| r.0.clone()).collect();
    fig3::draw(&o.out, &sys, &csv)?;
    atomic::write(&o.out.join("figures.md"), index(o, &sys, &rows).as_bytes())?;
    Ok(o.out.clone())
}

/// The embedded default scene's box, disks and restitution.
fn default_sys() -> Sys {
    let s = crate::scene::Scene::default_scene();
    let crate::scene::Container::Circle { radius } = s.container else { unreachable!("the default scene is a circle") };
    Sys { radius, diameter: s.particles.diameter, eps: s.collisions.restitution }
}

/// One completed, analysed run as a row of Fig. 3, with its system.
fn row_of_run(dir: &Path) -> Result<(Fig3Row, Sys)> {
    let s = Summary::read(dir)?;
    if s.status != Status::Completed {
        crate::fail!("{}: status {}: Fig. 3 draws completed runs only", dir.display(), s.status);
    }
    let Some(an) = &s.analysis else {
        crate::fail!("{}: not analysed: run `granclust analyze {}` first", dir.display(), dir.display());
    };
    let crate::scene::Container::Circle { radius } = s.scene.container else {
        crate::fail!("{}: not a circle: Fig. 3 is drawn for a circular box", dir.display());
    };
    let sys = Sys { radius, diameter: s.scene.particles.diameter, eps: s.scene.collisions.restitution };
    let need = |v: Option<f64>, what: &str| {
        v.filter(|x| x.is_finite()).ok_or_else(|| crate::err!("{}: summary.json has no finite {what}", dir.display()))
    };
    let (f, grossman, enskog, independent) = sys.theory_at(s.n)?;
    let [sigma_ok, com_ok, box_ok] = fig3::RELIABILITY_KEYS.map(|k| an.estimates.get(k).is_some_and(|e| e.reliable));
    let (engine, tc) = match (s.engine, s.scene.collisions.tc) {
        (EngineKind::Lammps, _) => ("lammps", None),
        (_, Some(tc)) => ("native_tc", Some(tc)),
        _ => ("native", None),
    };
    let row = Fig3Row {
        n: s.n,
        f,
        n_max_over_nc_box: need(s.n_max_over_nc, "n_max_over_nc")?,
        n_max_over_nc_box_error: need(s.n_max_over_nc_error, "n_max_over_nc_error")?,
        n_max_over_nc_com: need(Some(an.n_max_over_nc_com_frame), "analysis.n_max_over_nc_com_frame")?,
        n_max_over_nc_com_error: need(
            Some(an.n_max_over_nc_com_frame_error),
            "analysis.n_max_over_nc_com_frame_error",
        )?,
        n_max_over_nc_grossman: grossman,
        n_max_over_nc_enskog: enskog,
        sigma_over_r: need(s.sigma_over_r, "sigma_over_R")?,
        sigma_over_r_error: need(s.sigma_over_r_error, "sigma_over_R_error")?,
        sigma_over_r_independent: independent,
        engine: engine.into(),
        tc,
        runs: 1,
        production_per_run: s.production_time,
        sigma_over_r_reliable: sigma_ok,
        n_max_over_nc_com_reliable: com_ok,
        n_max_over_nc_box_reliable: box_ok,
    };
    Ok((row, sys))
}

/// `figures.md` of a redrawn Fig. 3: the inputs, each N's source and reliability, the caption.
fn index(o: &Fig3FromOptions, sys: &Sys, rows: &[(Fig3Row, &Path)]) -> String {
    let inputs: Vec<String> = o.inputs.iter().map(|p| p.display().to_string()).collect();
    let mut s = format!(
        "# Fig. 3 from tables and runs\n\nR = {}, d = {}, ε = {}. Regenerate with \
         `granclust figures --fig3-from {} --out {}`.\n\n\
         | N | from | engine | t_c | runs | production per run | σ/R reliable | n_max reliable (centre of mass) | n_max reliable (box centre) |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        sys.radius,
        sys.diameter,
        sys.eps,
        inputs.join(" "),
        o.out.display()
    );
    for (r, p) in rows {
        let yes = |b: bool| if b { "yes" } else { "no" };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.n,
            p.display(),
            r.engine,
            r.tc.map_or_else(|| "–".to_string(), |t| format!("{t:e}")),
            r.runs,
            r.production_per_run,
            yes(r.sigma_over_r_reliable),
            yes(r.n_max_over_nc_com_reliable),
            yes(r.n_max_over_nc_box_reliable)
        );
    }
    let _ = writeln!(
        s,
        "\n- **fig3_nmax_sigma** (`fig3_nmax_sigma.png`, `fig3_nmax_sigma.svg`; data `fig3_nmax_sigma.csv`): {}",
        fig3::CAPTION
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row of the default scene's box at N with σ/R = `sigma`.
    fn row(n: usize, sigma: f64, reliable: bool) -> Fig3Row {
        let sys = default_sys();
        Fig3Row {
            n,
            f: sys.f_of(n),
            n_max_over_nc_box: 0.9,
            n_max_over_nc_box_error: 0.01,
            n_max_over_nc_com: 0.95,
            n_max_over_nc_com_error: 0.01,
            n_max_over_nc_grossman: 0.9,
            n_max_over_nc_enskog: 0.92,
            sigma_over_r: sigma,
            sigma_over_r_error: 0.003,
            sigma_over_r_independent: 0.01,
            engine: "native".into(),
            runs: 1,
            production_per_run: 1000.0,
            sigma_over_r_reliable: reliable,
            n_max_over_nc_com_reliable: reliable,
            n_max_over_nc_box_reliable: reliable,
            ..Default::default()
        }
    }

    #[test]
    fn tables_merge_one_row_per_n_in_order_of_n() {
        let tmp = tempfile::tempdir().unwrap();
        let (a, b) = (tmp.path().join("a.csv"), tmp.path().join("b.csv"));
        table::write(&a, &[row(3500, 0.074, true), row(700, 0.030, true)]).unwrap();
        let mut tc = row(10000, 0.023, false);
        (tc.engine, tc.tc) = ("native_tc".into(), Some(1e-6));
        table::write(&b, &[tc]).unwrap();
        let out = tmp.path().join("fig");
        fig3_from(&Fig3FromOptions { inputs: vec![b.clone(), a.clone()], out: out.clone() }).unwrap();
        let merged: Vec<Fig3Row> = table::read(&out.join("fig3_nmax_sigma.csv")).unwrap();
        assert_eq!(merged.iter().map(|r| r.n).collect::<Vec<_>>(), [700, 3500, 10000]);
        assert_eq!(merged[2].tc, Some(1e-6));
        assert!((merged[1].sigma_over_r - 0.074).abs() < 1e-15);
        assert!(!merged[2].sigma_over_r_reliable && merged[0].sigma_over_r_reliable);
        let index = std::fs::read_to_string(out.join("figures.md")).unwrap();
        assert!(index.contains("| 10000 | ") && index.contains("| native_tc | 1e-6 |"), "{index}");
        assert!(out.join("fig3_nmax_sigma.png").is_file() && out.join("fig3_nmax_sigma.svg").is_file());
    }

    #[test]
    fn the_box_centre_verdict_is_its_own_and_a_table_without_it_reads_unreliable() {
        let tmp = tempfile::tempdir().unwrap();
        let (a, legacy) = (tmp.path().join("a.csv"), tmp.path().join("legacy.csv"));
        let mut r = row(4300, 0.074, true);
        r.n_max_over_nc_box_reliable = false;
        table::write(&a, &[r]).unwrap();
        // A table written before the box-centre column: its last column dropped.
        table::write(&legacy, &[row(3500, 0.074, true)]).unwrap();
        let text = std::fs::read_to_string(&legacy).unwrap();
        let cut: String = text.lines().map(|l| format!("{}\n", &l[..l.rfind(',').unwrap()])).collect();
        assert!(!cut.contains("n_max_over_nc_box_reliable") && text.contains("n_max_over_nc_box_reliable"));
        std::fs::write(&legacy, cut).unwrap();
        let out = tmp.path().join("fig");
        fig3_from(&Fig3FromOptions { inputs: vec![a, legacy], out: out.clone() }).unwrap();
        let merged: Vec<Fig3Row> = table::read(&out.join("fig3_nmax_sigma.csv")).unwrap();
        let verdicts: Vec<_> =
            merged.iter().map(|r| (r.n, r.n_max_over_nc_com_reliable, r.n_max_over_nc_box_reliable)).collect();
        assert_eq!(verdicts, [(3500, true, false), (4300, true, false)]);
        let index = std::fs::read_to_string(out.join("figures.md")).unwrap();
        assert!(index.contains("| yes | yes | no |"), "{index}");
    }

    #[test]
    fn an_n_given_twice_is_refused_with_both_sources() {
        let tmp = tempfile::tempdir().unwrap();
        let (a, b) = (tmp.path().join("a.csv"), tmp.path().join("b.csv"));
        table::write(&a, &[row(2761, 0.074, true)]).unwrap();
        table::write(&b, &[row(2761, 0.070, false)]).unwrap();
        let e =
            fig3_from(&Fig3FromOptions { inputs: vec![a, b], out: tmp.path().join("fig") }).unwrap_err().to_string();
        assert!(e.contains("N = 2761 is in both") && e.contains("a.csv") && e.contains("b.csv"), "{e}");
        assert!(!tmp.path().join("fig").exists(), "nothing drawn");
    }

    #[test]
    fn a_table_of_another_box_is_refused() {
        let tmp = tempfile::tempdir().unwrap();
        let a = tmp.path().join("a.csv");
        let mut r = row(2761, 0.074, true);
        // f(N) of a box of radius 50 instead of the default scene's.
        r.f = crate::theory::mean_density_over_close_packing(2761, 50.0, 1.0);
        table::write(&a, &[r]).unwrap();
        let e = fig3_from(&Fig3FromOptions { inputs: vec![a], out: tmp.path().join("fig") }).unwrap_err().to_string();
        assert!(e.contains("N = 2761 has f = ") && e.contains("a table of another system"), "{e}");
    }

    #[test]
    fn a_run_not_analysed_is_named_with_the_command_that_analyses_it() {
        let tmp = tempfile::tempdir().unwrap();
        let scene = crate::scene::Scene::default_scene();
        let s = Summary::new(EngineKind::Native, &scene, Status::Completed, None);
        std::fs::write(tmp.path().join("summary.json"), serde_json::to_string(&s).unwrap()).unwrap();
        let e = fig3_from(&Fig3FromOptions { inputs: vec![tmp.path().into()], out: tmp.path().join("fig") })
            .unwrap_err()
            .to_string();
        assert!(e.contains("not analysed: run `granclust analyze"), "{e}");
    }
}
