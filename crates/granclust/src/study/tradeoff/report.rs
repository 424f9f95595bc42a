//! The trade-off's report: one markdown section per study.

use super::Entry;
use crate::scene::Scene;
use std::fmt::Write;

fn f4(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| format!("{v:.4}"))
}

fn g3(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| format!("{v:.3e}"))
}

fn z2(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| format!("{v:+.2}"))
}

pub(super) fn lammps_md(es: &[Entry], base: &Scene) -> String {
    let mut s = format!(
        "\n## LAMMPS: stiffness and time step\n\nScene N = {}, ε = {}, {} time units of production; dt = t_c/n_c.\n\n\
         | kn | n_c | s per time unit | ε achieved (two disks) | ε error | max overlap / d | typical overlap / d | profile χ²/bin | max abs Δn/n_c | z(n_max) | z(σ) |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        base.particles.n, base.collisions.restitution, base.run.production
    );
    for e in es {
        let err = match (e.restitution_achieved, e.restitution_target) {
            (Some(a), Some(t)) => format!("{:+.2} %", 100.0 * (a - t) / t),
            _ => "–".into(),
        };
        let _ = writeln!(
            s,
            "| {:e} | {} | {} | {} | {err} | {} | {} | {:.2} | {} | {} | {} |",
            e.kn.unwrap_or(f64::NAN),
            e.steps_per_contact.unwrap_or(f64::NAN),
            g3(e.wall_seconds_per_time_unit),
            f4(e.restitution_achieved),
            f4(e.max_overlap_over_d),
            f4(e.typical_overlap_over_d),
            e.profile_chi2_per_bin.unwrap_or(f64::NAN),
            f4(e.profile_max_abs_deviation),
            z2(e.n_max_z),
            z2(e.sigma_z)
        );
    }
    s
}

/// A value with its error, or a dash.
fn pm4(v: Option<f64>, e: Option<f64>) -> String {
    match (v, e) {
        (Some(v), Some(e)) if e.is_finite() => format!("{v:.4} ± {e:.4}"),
        (Some(v), _) => format!("{v:.4}"),
        _ => "–".into(),
    }
}

/// The relative difference (a − r)/r in percent with its error, or a dash.
fn rel_pct(a: Option<(f64, f64)>, r: Option<(f64, f64)>) -> String {
    match (a, r) {
        (Some((a, ea)), Some((r, er))) if r != 0.0 => {
            let d = a / r - 1.0;
            let e = (a / r) * ((ea / a).powi(2) + (er / r).powi(2)).sqrt();
            format!("{:+.2} % ± {:.2} %", 100.0 * d, 100.0 * e)
        }
        _ => "–".into(),
    }
}

pub(super) fn wall_md(es: &[Entry], reference: &Entry) -> String {
    let mut s = format!(
        "\n## LAMMPS: the thermal wall\n\nA Langevin-thermostatted annulus of width w inside an elastic wall, against the exact \
         wall (velocities re-drawn at R − d/2 as in the native engine, `lammps.wall = \"exact\"`). One seed each; the \
         native reference ran {} times longer, so ΔT is dominated by the LAMMPS run's own error.\n\n\
         | wall | s per time unit | mean T/T0 | ΔT/T (against native) | Δ energy input rate | profile χ²/bin | max abs Δn/n_c | z(n_max) | z(σ) |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        super::REFERENCE_LENGTH
    );
    let t = |e: &Entry| e.mean_temperature_over_t0.zip(e.mean_temperature_over_t0_error);
    for e in es {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            e.label,
            g3(e.wall_seconds_per_time_unit),
            pm4(e.mean_temperature_over_t0, e.mean_temperature_over_t0_error),
            rel_pct(t(e), t(reference)),
            rel_pct(e.energy_input_rate, reference.energy_input_rate),
            e.profile_chi2_per_bin.map_or("–".into(), |v| format!("{v:.2}")),
            f4(e.profile_max_abs_deviation),
            z2(e.n_max_z),
            z2(e.sigma_z)
        );
    }
    let _ = writeln!(
        s,
        "| {} ({} time units) | – | {} | – | – | – | – | – | – |",
        reference.label,
        reference.production.unwrap_or(f64::NAN),
        pm4(reference.mean_temperature_over_t0, reference.mean_temperature_over_t0_error)
    );
    s
}

pub(super) fn tc_md(es: &[Entry]) -> String {
    let mut s = String::from(
        "\n## Native engine: the TC threshold\n\nThe TC model (Luding & McNamara 1998) makes a collision elastic when a partner \
         collided less than t_c ago; accuracy against the run without it (same seed).\n\n\
         | t_c | collisions/s | collisions per time unit | s per time unit | elastic fraction | profile χ²/bin | z(n_max) | z(σ) | n_max/n_c | σ/R |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for e in es {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.2} | {} | {} | {} | {} |",
            e.label,
            g3(e.collisions_per_second),
            g3(e.collisions_per_time_unit),
            g3(e.wall_seconds_per_time_unit),
            g3(e.elastic_fraction),
            e.profile_chi2_per_bin.unwrap_or(f64::NAN),
            z2(e.n_max_z),
            z2(e.sigma_z),
            e.n_max_over_nc.map_or("–".into(), |(v, er)| format!("{v:.4} ± {er:.4}")),
            e.sigma_over_r.map_or("–".into(), |(v, er)| format!("{v:.4} ± {er:.4}")),
        );
    }
    s
}

/// Production time that buys a 1 % relative error, from the longest prefix, assuming the
/// error falls as T^(-1/2) (independent blocks).
fn one_percent(es: &[Entry], pick: fn(&Entry) -> Option<(f64, f64)>) -> Option<f64> {
    let e = es
        .iter()
        .filter(|e| e.study == "production")
        .max_by(|a, b| a.production.partial_cmp(&b.production).expect("finite"))?;
    let (v, er) = pick(e)?;
    Some(e.production? * (er / v / 0.01).powi(2))
}

pub(super) fn production_md(es: &[Entry]) -> String {
    let mut s = String::from(
        "\n## Native engine: production time against error bars\n\nOne run analysed over growing prefixes of its production.\n\n\
         | production | n_max/n_c | relative error | σ/R | relative error |\n| --- | --- | --- | --- | --- |\n",
    );
    for e in es {
        let (n, ne) = e.n_max_over_nc.unwrap_or((f64::NAN, f64::NAN));
        let (g, ge) = e.sigma_over_r.unwrap_or((f64::NAN, f64::NAN));
        let _ = writeln!(
            s,
            "| {} | {n:.4} ± {ne:.4} | {:.2} % | {g:.4} ± {ge:.4} | {:.2} % |",
            e.production.unwrap_or(f64::NAN),
            100.0 * ne / n,
            100.0 * ge / g
        );
    }
    let per = es.first().and_then(|e| e.wall_seconds_per_time_unit).unwrap_or(f64::NAN);
    for (what, t) in [("n_max/n_c", one_percent(es, |e| e.n_max_over_nc)), ("σ/R", one_percent(es, |e| e.sigma_over_r))]
    {
        if let Some(t) = t {
            let _ = writeln!(
                s,
                "\n1 % relative error on {what} needs about {t:.3e} time units of production (error ∝ T^(-1/2) from the longest run), \
                 {:.0} s of wall-clock time at this run's speed.",
                t * per
            );
        }
    }
    s
}

pub(super) fn methods_md(es: &[Entry]) -> String {
    let mut s = String::from(
        "\n## Event-driven against soft-disk DEM: cost versus N\n\nBoth codes start from the same warmed-up native state \
         (the cluster already formed); the native cost is measured over the next stretch of simulated time, LAMMPS's over \
         a short run from that state (kn and n_c as in the scene), counting only its run loops (\"Loop time\" in log.lammps, \
         no start-up).\n\n\
         | N | native s per time unit | collisions per time unit | LAMMPS s per time unit | LAMMPS / native |\n| --- | --- | --- | --- | --- |\n",
    );
    let ns: Vec<usize> = es.iter().filter(|e| e.label == "native").filter_map(|e| e.n).collect();
    for n in ns {
        let nat = es.iter().find(|e| e.label == "native" && e.n == Some(n));
        let lam = es.iter().find(|e| e.label == "lammps" && e.n == Some(n));
        let (a, b) = (nat.and_then(|e| e.wall_seconds_per_time_unit), lam.and_then(|e| e.wall_seconds_per_time_unit));
        let _ = writeln!(
            s,
            "| {n} | {} | {} | {} | {} |",
            g3(a),
            g3(nat.and_then(|e| e.collisions_per_time_unit)),
            g3(b),
            match (a, b) {
                (Some(a), Some(b)) => format!("{:.0}", b / a),
                _ => "–".into(),
            }
        );
    }
    s
}
