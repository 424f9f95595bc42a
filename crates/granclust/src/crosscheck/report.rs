//! A judged cross-check written out: `crosscheck.md` (the verdicts in words and tables),
//! `crosscheck.json`, `crosscheck.csv` and `crosscheck_profile.png`.

use super::BIN_Z_MARGIN;
use super::judge::Judgement;
use crate::compare::model_error;
use crate::error::Result;
use crate::io::{atomic, table};
use crate::observe::analysis::Analysis;
use crate::record::crosscheck::{CrossCheckReport, ProfileComparisonRow};
use crate::record::verdict::{Measured, Outcome};
use crate::scene::Scene;
use crate::theory::hydrostatic;
use std::fmt::Write;
use std::path::Path;

/// Writes the report's files into `out`.
pub(super) fn write(
    out: &Path,
    scene: &Scene,
    r: &CrossCheckReport,
    j: &Judgement,
    native: &Analysis,
    lammps: Option<&Analysis>,
) -> Result<()> {
    table::write(&out.join("crosscheck.csv"), &j.rows)?;
    atomic::write(&out.join(crate::record::crosscheck::FILE), serde_json::to_string_pretty(r)?.as_bytes())?;
    atomic::write(&out.join("crosscheck.md"), markdown(scene, r, &j.rows, native, &j.theory, r.lammps).as_bytes())?;
    plot(out, &j.mids, native, lammps, &j.theory.density)
}

/// What the LAMMPS wall's random stream realised, and the temperature and energy input with
/// it divided out (compare::wall_runs), when the LAMMPS run had the exact wall.
fn stream_paragraph(r: &CrossCheckReport) -> Option<String> {
    let c = r.compared.as_ref()?;
    let (t, et) = (c.lammps_realized_wall_temperature_over_t0?, c.lammps_realized_wall_temperature_over_t0_error?);
    let over = if r.lammps_seeds > 1 {
        format!(
            "its {} seeds' random streams realised a mean T_w = {t:.5} ± {et:.5} T0 over their production runs",
            r.lammps_seeds
        )
    } else {
        format!("its random stream realised T_w = {t:.5} ± {et:.5} T0 over the production run")
    };
    let mut m = format!(
        "LAMMPS's exact wall: {over} (the mean energy out of a re-draw over (3/2) T0). A hard-disk steady state scales with the wall's temperature (T ∝ T_w, energy input ∝ T_w^(3/2)), so with T_w divided out:"
    );
    for v in &r.verdicts {
        let p = crate::compare::wall_runs::wall_temperature_exponent(&v.quantity);
        if p == 0.0 || v.a.value == 0.0 {
            continue;
        }
        let (y, e) = crate::compare::wall_runs::relative_difference(v.a.value, v.a.error, v.b.value, v.b.error);
        let (yc, ec) = crate::compare::wall_runs::divide_out(&v.quantity, (y, e), (t, et));
        let _ = write!(
            m,
            " {} {:+.2} % ± {:.2} % (as measured {:+.2} % ± {:.2} %);",
            v.quantity,
            100.0 * yc,
            100.0 * ec,
            100.0 * y,
            100.0 * e
        );
    }
    m.pop();
    m.push_str(". The native engine's own stream is in its error bar.");
    if r.lammps_seeds > 1 {
        m.push_str(" The spread over seeds already holds each stream's noise, so the bars with T_w divided out count it twice (they are conservative).");
    }
    m.push_str("\n\n");
    Some(m)
}

fn markdown(
    scene: &Scene,
    r: &CrossCheckReport,
    rows: &[ProfileComparisonRow],
    nan: &Analysis,
    theory: &hydrostatic::Profile,
    lammps: bool,
) -> String {
    let mut m = format!(
        "# Cross-check: native engine, LAMMPS, hydrostatic theory\n\nScene: N = {}, restitution {}, seed {}, production {} time units; {}.\n\n",
        scene.particles.n,
        scene.collisions.restitution,
        scene.run.seed,
        scene.run.production,
        how_judged(r)
    );
    m.push_str(&sides_paragraphs(r));
    if !lammps {
        m.push_str("**LAMMPS not found: skipped.** Only the engine and the theory are compared.\n\n");
    } else {
        m.push_str(&verdict_table(r));
        m.push_str(&profile_paragraph(r, rows));
        if let Some(para) = stream_paragraph(r) {
            m.push_str(&para);
        }
    }
    let _ = writeln!(
        m,
        "Theory (Grossman): n_max/n_c = {:.5}; native box frame {:.5} ± {:.5}, centre-of-mass frame {:.5} ± {:.5}. The theory describes the cluster without its wandering, so it is closer to the centre-of-mass frame; it is shown, not judged.\n",
        theory.n_max_over_nc,
        nan.n_max_over_nc,
        nan.n_max_over_nc_error,
        nan.n_max_over_nc_com_frame,
        nan.n_max_over_nc_com_frame_error
    );
    if let Some(me) = &r.model_errors {
        m.push_str(&model_error::markdown(me));
    }
    m
}

/// How each side's bars were obtained, in words (the scene line's end).
fn how_judged(r: &CrossCheckReport) -> String {
    if r.seeds == 1 && r.lammps_seeds > 1 {
        format!(
            "the native run judged by its own error bars, LAMMPS by the spread over its {} seeds (sd/√K)",
            r.lammps_seeds
        )
    } else if r.seeds > 1 && r.lammps_seeds == 1 && !r.same_start {
        format!(
            "the native side judged by the spread over its {} seeds (sd/√K), the LAMMPS run by its own error bars",
            r.seeds
        )
    } else if r.seeds > 1 && r.lammps_seeds > 1 && r.seeds != r.lammps_seeds {
        format!(
            "{} native and {} LAMMPS seeds, each side judged by the spread over its seeds (sd/√K)",
            r.seeds, r.lammps_seeds
        )
    } else if r.seeds == 1 {
        "one seed per engine, each judged by its own error bars".to_string()
    } else if r.same_start {
        format!("one LAMMPS run against {} native runs of its own scene (run.seed and up)", r.seeds)
    } else {
        format!("{} seeds per engine (run.seed and up), judged by the spread over them (sd/√K)", r.seeds)
    }
}

/// Which finished runs each side is, the same-start design and the TC model, when they apply.
fn sides_paragraphs(r: &CrossCheckReport) -> String {
    let mut m = String::new();
    for (engine, dirs) in [("native", &r.native_dirs), ("LAMMPS", &r.lammps_dirs)] {
        if dirs.len() > 1 {
            let list: Vec<String> = dirs.iter().map(|d| format!("`{}`", d.display())).collect();
            let _ = writeln!(
                m,
                "The {engine} side is the {} finished runs in {} (not re-run; analysed afresh).\n",
                list.len(),
                list.join(", ")
            );
        }
    }
    for (engine, dir, several) in [("native", &r.native_dir, &r.native_dirs), ("LAMMPS", &r.lammps_dir, &r.lammps_dirs)]
    {
        if several.len() > 1 {
            continue;
        }
        if let Some(d) = dir {
            let _ = writeln!(
                m,
                "The {engine} side is the finished run in `{}` (not re-run; analysed afresh).\n",
                d.display()
            );
        }
    }
    if r.same_start {
        let _ = writeln!(
            m,
            "Same-start comparison: the native engine ran the LAMMPS run's own scene (its start, warm-up, production and intervals) at {} seeds; each native number is their mean with the spread of one run about it, sd·√(1 + 1/K), and the one LAMMPS run is judged against that spread (its own bars are not used: the spread holds a run's noise, including the slow wandering a short run cannot average).\n",
            r.seeds
        );
    }
    if let Some(t) = r.native_tc {
        let _ = writeln!(
            m,
            "The native engine ran with the TC model at t_c = {t:e} (Luding & McNamara, Granular Matter 1, 113 (1998)); LAMMPS ran without it (soft disks have no counterpart). The comparison includes the TC model's accuracy cost (docs/validation/tradeoff.md).\n"
        );
    }
    m
}

/// The outcome line and the table of scalar verdicts, with the multipliers' degrees of freedom.
fn verdict_table(r: &CrossCheckReport) -> String {
    let mut m = String::new();
    let seeds = format!("{} K", crate::error::opt("seeds"));
    let _ = writeln!(
        m,
        "**Outcome: {}.**{}\n\n\
         | quantity | native | LAMMPS | difference | allowed: multiplier × combined error | model error | verdict |\n| --- | --- | --- | --- | --- | --- | --- |",
        outcome_word(r.outcome),
        match (r.outcome, r.production_needed) {
            (Outcome::Inconclusive, Some(t)) => format!(
                " Some error bars are unreliable at this run length (see docs/validation/coverage.md): run at least {t:.0} time units of production, or use {seeds}."
            ),
            (Outcome::Inconclusive, None) =>
                format!(" Some error bars are unreliable at this run length: run longer, or use {seeds}."),
            _ => String::new(),
        }
    );
    for v in &r.verdicts {
        let flag = |x: &Measured| if x.reliable { "" } else { " (unreliable)" };
        let _ = writeln!(
            m,
            "| {} | {:.5} ± {:.5}{} | {:.5} ± {:.5}{} | {:+.5} | {:.5} | {:.5} | {} |",
            v.quantity,
            v.a.value,
            v.a.error,
            flag(&v.a),
            v.b.value,
            v.b.error,
            flag(&v.b),
            v.difference,
            v.error_multiplier * v.combined_error,
            v.model_error,
            match v.outcome {
                Outcome::Disagree => "**disagree**",
                o => outcome_word(o),
            }
        );
    }
    let t: Vec<String> = r
        .verdicts
        .iter()
        .filter_map(|v| {
            v.welch_degrees_of_freedom.map(|nu| format!("{} ν = {nu:.1}, {:.2}", v.quantity, v.error_multiplier))
        })
        .collect();
    if !t.is_empty() {
        let _ = writeln!(
            m,
            "\nA spread over K seeds is itself estimated from K − 1 degrees of freedom, so each multiplier is Student's t at the difference's Welch–Satterthwaite degrees of freedom, with the two-sided tail probability z = {} has under the normal (the false-alarm rate z promises): {}.",
            r.z,
            t.join("; ")
        );
    }
    m
}

/// `agree`, `disagree` or `inconclusive`.
fn outcome_word(o: Outcome) -> &'static str {
    match o {
        Outcome::Agree => "agree",
        Outcome::Disagree => "disagree",
        Outcome::Inconclusive => "inconclusive",
    }
}

/// The profile's bins in one paragraph, and the two engines' costs.
fn profile_paragraph(r: &CrossCheckReport, rows: &[ProfileComparisonRow]) -> String {
    let bin_t: Vec<f64> = rows.iter().filter_map(|row| row.error_multiplier).filter(|t| t.is_finite()).collect();
    let (t_lo, t_hi) = bin_t.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &t| (a.min(t), b.max(t)));
    let bins_t = if t_hi > r.z + BIN_Z_MARGIN + 1e-9 {
        format!(", as Student's t at each bin's Welch degrees of freedom: multipliers {t_lo:.2} to {t_hi:.2}")
    } else {
        String::new()
    };
    format!(
        "\nProfile: {} of {} radial bins disagree, {} inconclusive (z = {}{bins_t}, model error {}; bins use z + {BIN_Z_MARGIN}: among 50 bins of runs that agree, one beyond z = 3 turns up 13 % of the time, one beyond 3.5 only 2 %).\n\nCost: native {:.3e} s, LAMMPS {:.3e} s of wall clock per simulated time unit.\n\n",
        r.profile_bins_disagreeing,
        r.profile_bins,
        r.profile_bins_inconclusive,
        r.z + BIN_Z_MARGIN,
        r.model_errors
            .as_ref()
            .and_then(|m| m.relative("density"))
            .map_or("not derived".into(), |e| format!("{:.2} % of the larger density", 100.0 * e)),
        r.native_wall_seconds_per_time_unit,
        r.lammps_wall_seconds_per_time_unit.unwrap_or(f64::NAN)
    )
}

fn plot(dir: &Path, r: &[f64], nan: &Analysis, lan: Option<&Analysis>, theory: &[f64]) -> Result<()> {
    use crate::plot::{Axes, Legend, Series, Style, XyFigure, both};
    use plotters::style::RGBColor;
    let nv: Vec<f64> = nan.profile.iter().map(|b| b.density_box.value).collect();
    let ne: Vec<f64> = nan.profile.iter().map(|b| b.density_box.error).collect();
    let lv: Vec<f64> = lan.map(|l| l.profile.iter().map(|b| b.density_box.value).collect()).unwrap_or_default();
    let le: Vec<f64> = lan.map(|l| l.profile.iter().map(|b| b.density_box.error).collect()).unwrap_or_default();
    let mut series = vec![
        Series { label: "native engine", x: r, y: &nv, err: &ne, color: RGBColor(30, 80, 160), style: Style::Points },
        Series { label: "Grossman theory", x: r, y: theory, err: &[], color: RGBColor(20, 20, 20), style: Style::Line },
    ];
    if lan.is_some() {
        series.push(Series {
            label: "LAMMPS",
            x: r,
            y: &lv,
            err: &le,
            color: RGBColor(200, 40, 40),
            style: Style::Points,
        });
    }
    let ymax = nv.iter().chain(&lv).chain(theory).cloned().filter(|v| v.is_finite()).fold(0.1, f64::max) * 1.1;
    both(
        dir,
        "crosscheck_profile",
        (900, 600),
        &XyFigure {
            axes: Axes {
                title: "Native engine, LAMMPS and theory",
                x_label: "r / R",
                y_label: "n / n_c",
                x: (0.0, 1.0),
                y: (0.0, ymax),
            },
            series,
            hlines: vec![1.0],
            vlines: vec![],
            log_x: false,
            legend: Legend::Below,
        },
    )?;
    Ok(())
}
