//! Rows of `sweep.csv` (one per run, read from its summary.json) and `sweep_by_n.csv` (seeds
//! combined per engine and N).

use super::{EngineKind, Job, RunState, SweepError, run_state};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One run's results: a row of `sweep.csv` (the column names are the field names).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Row {
    /// Simulator.
    pub engine: EngineKind,
    /// Disks.
    pub n: usize,
    /// Seed.
    pub seed: u64,
    /// completed, inelastic_collapse, failed, unfinished, not_started.
    pub status: String,
    /// Peak density about the box centre.
    pub n_max_over_nc: Option<f64>,
    /// Its error.
    pub n_max_over_nc_error: Option<f64>,
    /// Peak density about the instantaneous centre of mass.
    pub n_max_over_nc_com: Option<f64>,
    /// Its error.
    pub n_max_over_nc_com_error: Option<f64>,
    /// σ/R of the centre of mass.
    #[serde(rename = "sigma_over_R")]
    pub sigma_over_r: Option<f64>,
    /// Its error.
    #[serde(rename = "sigma_over_R_error")]
    pub sigma_over_r_error: Option<f64>,
    /// Kurtosis of the centre-of-mass position (2 for a 2D Gaussian).
    pub kurtosis: Option<f64>,
    /// Its error.
    pub kurtosis_error: Option<f64>,
    /// e-folding time h/k of the centre-of-mass autocorrelation.
    pub relaxation_time: Option<f64>,
    /// Its error.
    pub relaxation_time_error: Option<f64>,
    /// Mean granular temperature over T0.
    #[serde(rename = "mean_temperature_over_T0")]
    pub mean_temperature_over_t0: Option<f64>,
    /// Independent centre-of-mass samples.
    pub independent_samples: Option<f64>,
    /// Simulated time reached.
    pub simulated_time: Option<f64>,
    /// Pair collisions (native only).
    pub collisions: Option<u64>,
    /// Wall-clock seconds of the simulation.
    pub wall_clock_seconds: Option<f64>,
    /// Wall-clock seconds the planner predicted for it (`summary.json`).
    pub predicted_wall_clock_seconds: Option<f64>,
    /// Simulated time per wall-clock second.
    pub simulated_time_per_wall_second: Option<f64>,
    /// The run directory relative to the sweep directory.
    pub dir: String,
    /// Why a number is missing, or the run's error.
    pub note: String,
}

/// A finite value.
fn finite(x: Option<f64>) -> Option<f64> {
    x.filter(|v| v.is_finite())
}

/// A value with its error, when both exist.
pub fn pair(v: Option<f64>, e: Option<f64>) -> Option<(f64, f64)> {
    Some((finite(v)?, finite(e)?))
}

/// Reads one run's row from `SWEEP/job.dir/summary.json`.
pub fn read_row(sweep_dir: &Path, job: &Job) -> Result<Row, SweepError> {
    let dir = sweep_dir.join(&job.dir);
    let mut row = Row { engine: job.engine, n: job.n, seed: job.seed, dir: job.dir.clone(), ..Default::default() };
    match run_state(&dir) {
        RunState::NotStarted => {
            row.status = "not_started".into();
            return Ok(row);
        }
        RunState::Unfinished => {
            row.status = "unfinished".into();
            row.note = "no summary.json: still running, or killed (rerun the sweep to continue it)".into();
            return Ok(row);
        }
        RunState::InProgress => {
            row.status = "in_progress".into();
            row.note = crate::io::lock::writer(&dir)
                .map_or_else(|| "being written".into(), |h| format!("being written by {h}"));
            return Ok(row);
        }
        RunState::Finished => {}
    }
    let s = crate::record::Summary::read(&dir).map_err(|e| SweepError::BadSummary {
        path: dir.join("summary.json").display().to_string(),
        why: e.to_string(),
    })?;
    row.status = s.status.to_string();
    if let Some(err) = &s.error {
        row.note = err.replace('\n', " ");
    }
    row.n_max_over_nc = finite(s.n_max_over_nc);
    row.n_max_over_nc_error = finite(s.n_max_over_nc_error);
    row.sigma_over_r = finite(s.sigma_over_r);
    row.sigma_over_r_error = finite(s.sigma_over_r_error);
    row.relaxation_time = finite(s.relaxation_time);
    row.relaxation_time_error = finite(s.relaxation_time_error);
    if let Some(a) = &s.analysis {
        row.n_max_over_nc_com = finite(Some(a.n_max_over_nc_com_frame));
        row.n_max_over_nc_com_error = finite(Some(a.n_max_over_nc_com_frame_error));
        row.kurtosis = finite(Some(a.com.kurtosis));
        row.kurtosis_error = finite(Some(a.com.kurtosis_error));
        row.mean_temperature_over_t0 = finite(Some(a.mean_temperature_over_t0));
        row.independent_samples = finite(Some(a.com.independent_samples));
    }
    row.simulated_time = finite(Some(s.simulated_time));
    row.collisions = s.collisions;
    row.wall_clock_seconds = finite(s.wall_clock_seconds);
    row.predicted_wall_clock_seconds = finite(s.predicted_wall_clock_seconds);
    row.simulated_time_per_wall_second = finite(s.simulated_time_per_wall_second);
    if row.status == "completed" && s.analysis.is_none() && row.note.is_empty() {
        row.note = format!("not analysed: run `granclust analyze {}`", dir.display());
    }
    Ok(row)
}

/// A quantity combined over the seeds of one (engine, N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Combined {
    /// Mean over seeds.
    pub mean: f64,
    /// The runs' own error bars propagated to the mean: √(Σ eᵢ²)/K.
    pub error: f64,
    /// Standard error from the spread over seeds, sd/√K (K ≥ 2).
    pub spread_error: Option<f64>,
    /// Seeds that had this quantity.
    pub count: usize,
}

fn combine(vals: impl Iterator<Item = (f64, f64)>) -> Option<Combined> {
    let v: Vec<(f64, f64)> = vals.collect();
    if v.is_empty() {
        return None;
    }
    let k = v.len() as f64;
    let mean = v.iter().map(|p| p.0).sum::<f64>() / k;
    let error = v.iter().map(|p| p.1 * p.1).sum::<f64>().sqrt() / k;
    let values: Vec<f64> = v.iter().map(|p| p.0).collect();
    let spread_error = (v.len() >= 2).then(|| crate::observe::stats::standard_error_of_mean(&values));
    Some(Combined { mean, error, spread_error, count: v.len() })
}

/// One line of `sweep_by_n.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Aggregate {
    /// Simulator.
    pub engine: EngineKind,
    /// Disks.
    pub n: usize,
    /// Runs planned.
    pub runs: usize,
    /// Runs completed.
    pub completed: usize,
    /// n_max/n_c about the box centre.
    pub n_max_over_nc: Option<Combined>,
    /// n_max/n_c about the centre of mass.
    pub n_max_over_nc_com: Option<Combined>,
    /// σ/R.
    pub sigma_over_r: Option<Combined>,
    /// Kurtosis.
    pub kurtosis: Option<Combined>,
    /// h/k.
    pub relaxation_time: Option<Combined>,
    /// Mean wall-clock seconds per simulated time unit.
    pub wall_seconds_per_time_unit: Option<f64>,
}

/// Combines completed runs per (engine, N), in order of engine then N.
pub fn aggregate(rows: &[Row]) -> Vec<Aggregate> {
    let mut keys: Vec<(EngineKind, usize)> = rows.iter().map(|r| (r.engine, r.n)).collect();
    keys.sort_unstable();
    keys.dedup();
    keys.into_iter()
        .map(|(engine, n)| {
            let all: Vec<&Row> = rows.iter().filter(|r| r.engine == engine && r.n == n).collect();
            let done: Vec<&Row> = all.iter().copied().filter(|r| r.status == "completed").collect();
            let cost: Vec<f64> =
                done.iter().filter_map(|r| r.simulated_time_per_wall_second).map(|x| 1.0 / x).collect();
            let of = |f: fn(&Row) -> Option<(f64, f64)>| combine(done.iter().filter_map(|r| f(r)));
            Aggregate {
                engine,
                n,
                runs: all.len(),
                completed: done.len(),
                n_max_over_nc: of(|r| pair(r.n_max_over_nc, r.n_max_over_nc_error)),
                n_max_over_nc_com: of(|r| pair(r.n_max_over_nc_com, r.n_max_over_nc_com_error)),
                sigma_over_r: of(|r| pair(r.sigma_over_r, r.sigma_over_r_error)),
                kurtosis: of(|r| pair(r.kurtosis, r.kurtosis_error)),
                relaxation_time: of(|r| pair(r.relaxation_time, r.relaxation_time_error)),
                wall_seconds_per_time_unit: (!cost.is_empty()).then(|| cost.iter().sum::<f64>() / cost.len() as f64),
            }
        })
        .collect()
}

/// One line of `sweep_by_n.csv`: each quantity as its mean over seeds, the runs' errors
/// propagated (`_error`), and the seed-to-seed standard error (`_spread_error`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct AggregateRow {
    /// Simulator.
    pub engine: EngineKind,
    /// Disks.
    pub n: usize,
    /// Runs planned.
    pub runs: usize,
    /// Runs completed.
    pub completed: usize,
    /// n_max/n_c about the box centre.
    pub n_max_over_nc: Option<f64>,
    /// Propagated error.
    pub n_max_over_nc_error: Option<f64>,
    /// Seed-to-seed standard error.
    pub n_max_over_nc_spread_error: Option<f64>,
    /// n_max/n_c about the centre of mass.
    pub n_max_over_nc_com: Option<f64>,
    /// Propagated error.
    pub n_max_over_nc_com_error: Option<f64>,
    /// Seed-to-seed standard error.
    pub n_max_over_nc_com_spread_error: Option<f64>,
    /// σ/R.
    #[serde(rename = "sigma_over_R")]
    pub sigma_over_r: Option<f64>,
    /// Propagated error.
    #[serde(rename = "sigma_over_R_error")]
    pub sigma_over_r_error: Option<f64>,
    /// Seed-to-seed standard error.
    #[serde(rename = "sigma_over_R_spread_error")]
    pub sigma_over_r_spread_error: Option<f64>,
    /// Kurtosis.
    pub kurtosis: Option<f64>,
    /// Propagated error.
    pub kurtosis_error: Option<f64>,
    /// Seed-to-seed standard error.
    pub kurtosis_spread_error: Option<f64>,
    /// h/k.
    pub relaxation_time: Option<f64>,
    /// Propagated error.
    pub relaxation_time_error: Option<f64>,
    /// Seed-to-seed standard error.
    pub relaxation_time_spread_error: Option<f64>,
    /// Mean wall-clock seconds per simulated time unit.
    pub wall_seconds_per_time_unit: Option<f64>,
}

impl From<&Aggregate> for AggregateRow {
    fn from(a: &Aggregate) -> AggregateRow {
        let m = |c: Option<Combined>| c.map(|c| c.mean);
        let e = |c: Option<Combined>| c.map(|c| c.error);
        let s = |c: Option<Combined>| c.and_then(|c| c.spread_error);
        AggregateRow {
            engine: a.engine,
            n: a.n,
            runs: a.runs,
            completed: a.completed,
            n_max_over_nc: m(a.n_max_over_nc),
            n_max_over_nc_error: e(a.n_max_over_nc),
            n_max_over_nc_spread_error: s(a.n_max_over_nc),
            n_max_over_nc_com: m(a.n_max_over_nc_com),
            n_max_over_nc_com_error: e(a.n_max_over_nc_com),
            n_max_over_nc_com_spread_error: s(a.n_max_over_nc_com),
            sigma_over_r: m(a.sigma_over_r),
            sigma_over_r_error: e(a.sigma_over_r),
            sigma_over_r_spread_error: s(a.sigma_over_r),
            kurtosis: m(a.kurtosis),
            kurtosis_error: e(a.kurtosis),
            kurtosis_spread_error: s(a.kurtosis),
            relaxation_time: m(a.relaxation_time),
            relaxation_time_error: e(a.relaxation_time),
            relaxation_time_spread_error: s(a.relaxation_time),
            wall_seconds_per_time_unit: a.wall_seconds_per_time_unit,
        }
    }
}

/// The rows of `sweep_by_n.csv`.
pub fn aggregate_rows(aggs: &[Aggregate]) -> Vec<AggregateRow> {
    aggs.iter().map(AggregateRow::from).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combine_propagates_and_spreads() {
        // Two seeds 1 ± 0.3 and 3 ± 0.4: mean 2, propagated 0.5/2, spread sd √2 / √2 = 1.
        let c = combine([(1.0, 0.3), (3.0, 0.4)].into_iter()).unwrap();
        assert!((c.mean - 2.0).abs() < 1e-15);
        assert!((c.error - 0.25).abs() < 1e-15);
        assert!((c.spread_error.unwrap() - 1.0).abs() < 1e-15);
        let one = combine([(5.0, 0.1)].into_iter()).unwrap();
        assert_eq!(one.spread_error, None);
        assert!(combine(std::iter::empty()).is_none());
    }
}
