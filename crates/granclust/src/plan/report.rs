//! The plan in words: each candidate's label, durations as a person reads them, and the
//! plan's Markdown table with one reason line per N (`plan.md`).

use super::{PlanReport, Prediction};
use crate::record::EngineKind;
use std::fmt::Write;

/// `native`, `native (t_c = …)` or `lammps ×K`.
pub fn label(p: &Prediction) -> String {
    match p.engine {
        EngineKind::Native if p.tc > 0.0 => format!("native (t_c = {:e})", p.tc),
        EngineKind::Native => "native".into(),
        EngineKind::Lammps if p.lammps_wall.is_some() => format!("lammps exact wall ×{}", p.ranks),
        EngineKind::Lammps => format!("lammps ×{}", p.ranks),
    }
}

/// Seconds as `12 s`, `3.4 min`, `5.6 h` or `7.8 d`.
pub fn hms(s: f64) -> String {
    if !s.is_finite() {
        "–".into()
    } else if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 3.0 * 86400.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} d", s / 86400.0)
    }
}

/// The plan as a Markdown table and one reason line per N.
pub fn markdown(r: &PlanReport) -> String {
    let mut s = format!("## Plan: {} on {} core(s)\n\n", r.target, r.cores);
    s.push_str("| N | engine | feasible | production | s per time unit | wall-clock | core-hours | memory | stat. error | model error | meets | chosen |\n");
    s.push_str("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    let pct = |v: Option<f64>| v.map_or("–".into(), |v| format!("{:.2} %", 100.0 * v));
    for e in &r.entries {
        for p in &e.candidates {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                p.n,
                label(p),
                if p.feasible { "yes" } else { "no" },
                p.production.map_or("–".into(), |t| format!("{t:.3e}")),
                p.wall_seconds_per_time_unit.map_or("–".into(), |v| format!("{v:.3e}")),
                hms(p.wall_clock_seconds.unwrap_or(f64::NAN)),
                p.core_hours.map_or("–".into(), |v| format!("{v:.3}")),
                p.memory_bytes.map_or("–".into(), |v| format!("{:.0} MB", v / 1e6)),
                pct(p.statistical_error_relative),
                pct(p.model_error_relative),
                if p.meets_target { "yes" } else { "no" },
                if p.chosen { "**yes**" } else { "" },
            );
        }
    }
    s.push('\n');
    for e in &r.entries {
        let _ = writeln!(s, "- N = {}: {}", e.n, e.reason);
        for p in &e.candidates {
            for note in &p.notes {
                let _ = writeln!(s, "  - {}: {note}", label(p));
            }
        }
    }
    let _ = writeln!(
        s,
        "\nTotal of the chosen runs: {:.3} core-hours, {} run one after another.",
        r.total_core_hours,
        hms(r.total_wall_clock_seconds)
    );
    s
}
