//! `plan --accuracy DIR...`: how well the planner predicted finished runs — each run's
//! recorded prediction (or, for runs written before predictions were recorded, the current
//! calibration's) against its measured wall-clock time.

use super::predict_run_seconds;
use crate::error::Result;
use crate::record::Summary;
use serde::Serialize;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One finished run's predicted and measured cost.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AccuracyRow {
    /// The run directory.
    pub dir: PathBuf,
    /// `native` or `lammps`.
    pub engine: String,
    /// N.
    pub n: usize,
    /// MPI ranks.
    pub ranks: u32,
    /// Simulated time.
    pub simulated_time: f64,
    /// Predicted wall-clock seconds.
    pub predicted_wall_clock_seconds: f64,
    /// Whether the prediction was recorded by the run (else computed now).
    pub recorded: bool,
    /// Measured wall-clock seconds.
    pub wall_clock_seconds: f64,
    /// Measured over predicted.
    pub actual_over_predicted: f64,
}

/// Every run directory (one holding `summary.json`) under `roots`, sorted.
fn run_dirs(roots: &[PathBuf]) -> Vec<PathBuf> {
    fn walk(d: &Path, out: &mut Vec<PathBuf>) {
        if d.join("summary.json").is_file() {
            out.push(d.to_path_buf());
        }
        if let Ok(rd) = std::fs::read_dir(d) {
            let mut subs: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_dir()).collect();
            subs.sort();
            for s in subs {
                walk(&s, out);
            }
        }
    }
    let mut out = vec![];
    for r in roots {
        walk(r, &mut out);
    }
    out
}

/// The completed runs under `roots` that have a prediction and a measured time.
pub fn accuracy(roots: &[PathBuf]) -> Result<Vec<AccuracyRow>> {
    for r in roots {
        if !r.is_dir() {
            crate::fail!("{} {}: not a directory", crate::error::opt("accuracy"), r.display());
        }
    }
    let mut rows = vec![];
    for dir in run_dirs(roots) {
        let Ok(s) = Summary::read(&dir) else { continue };
        let Some(actual) = s.wall_clock_seconds.filter(|w| *w > 0.0) else { continue };
        if s.status != crate::record::Status::Completed {
            continue;
        }
        let ranks = s.lammps.as_ref().map_or(1, |l| l.ranks.max(1));
        let (predicted, recorded) = match s.predicted_wall_clock_seconds {
            Some(p) => (Some(p), true),
            None => (predict_run_seconds(&s.scene, s.engine, ranks), false),
        };
        let Some(predicted) = predicted.filter(|p| *p > 0.0) else { continue };
        rows.push(AccuracyRow {
            dir,
            engine: s.engine.to_string(),
            n: s.n,
            ranks,
            simulated_time: s.simulated_time,
            predicted_wall_clock_seconds: predicted,
            recorded,
            wall_clock_seconds: actual,
            actual_over_predicted: actual / predicted,
        });
    }
    Ok(rows)
}

/// The table, and the spread of the ratio: its geometric mean and the largest factor either way.
pub fn markdown(rows: &[AccuracyRow]) -> String {
    let mut s = String::from(
        "| run | engine | N | ranks | simulated time | predicted | measured | measured / predicted |\n| --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {}{} | {} | {:.2} |",
            r.dir.display(),
            r.engine,
            r.n,
            r.ranks,
            r.simulated_time,
            super::hms(r.predicted_wall_clock_seconds),
            if r.recorded { "" } else { " (computed now)" },
            super::hms(r.wall_clock_seconds),
            r.actual_over_predicted
        );
    }
    if rows.is_empty() {
        s.push_str("\nNo completed run with a prediction under these directories.\n");
        return s;
    }
    let logs: Vec<f64> = rows.iter().map(|r| r.actual_over_predicted.ln()).collect();
    let gmean = (logs.iter().sum::<f64>() / logs.len() as f64).exp();
    let worst = logs.iter().fold(0.0f64, |m, l| m.max(l.abs())).exp();
    let within = rows.iter().filter(|r| (r.actual_over_predicted.ln()).abs() <= 1.5f64.ln()).count();
    let _ = writeln!(
        s,
        "\n{} runs: measured / predicted has geometric mean {gmean:.2}; the worst is off by a factor {worst:.2}; {within} of {} within a factor 1.5.",
        rows.len(),
        rows.len()
    );
    s
}

/// Writes `accuracy.json`, `accuracy.md` and the directory's README into `out`.
pub fn write(out: &std::path::Path, rows: &[AccuracyRow]) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| crate::error::FormatError::Io { path: out.to_path_buf(), error: e })?;
    crate::io::atomic::write(&out.join("accuracy.json"), serde_json::to_string_pretty(rows)?.as_bytes())?;
    crate::io::atomic::write(&out.join("accuracy.md"), markdown(rows).as_bytes())?;
    crate::record::readme::write_dir_readme(out, crate::record::readme::DirKind::Plan)
}
