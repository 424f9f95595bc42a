//! Rows of `sweep.csv` (one per run, read from its summary.json) and `sweep_by_n.csv` (seeds
//! combined per engine and N).

use super::{EngineKind, Job, RunState, SweepError, run_state};
use serde_json::Value;
use std::fmt::Write;
use std::path::Path;

/// One run's results as `sweep.csv` holds them.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Simulator.
    pub engine: EngineKind,
    /// Disks.
    pub n: usize,
    /// Seed.
    pub seed: u64,
    /// completed, inelastic_collapse, failed, unfinished, not_started.
    pub status: String,
    /// Peak density about the box centre, with its error.
    pub n_max_over_nc: Option<(f64, f64)>,
    /// Peak density about the instantaneous centre of mass.
    pub n_max_over_nc_com: Option<(f64, f64)>,
    /// σ/R of the centre of mass.
    pub sigma_over_r: Option<(f64, f64)>,
    /// Kurtosis of the centre-of-mass position (2 for a 2D Gaussian).
    pub kurtosis: Option<(f64, f64)>,
    /// e-folding time h/k of the centre-of-mass autocorrelation.
    pub relaxation_time: Option<(f64, f64)>,
    /// Mean granular temperature over T0.
    pub mean_temperature_over_t0: Option<f64>,
    /// Independent centre-of-mass samples.
    pub independent_samples: Option<f64>,
    /// Simulated time reached.
    pub simulated_time: Option<f64>,
    /// Pair collisions (native only).
    pub collisions: Option<f64>,
    /// Wall-clock seconds of the simulation.
    pub wall_clock_seconds: Option<f64>,
    /// Simulated time per wall-clock second.
    pub simulated_time_per_wall_second: Option<f64>,
    /// The run directory relative to the sweep directory.
    pub dir: String,
    /// Why a number is missing, or the run's error.
    pub note: String,
}

fn at<'a>(v: &'a Value, path: &[&str]) -> Option<&'a Value> {
    path.iter().try_fold(v, |v, k| v.get(k))
}

fn num(v: &Value, path: &[&str]) -> Option<f64> {
    at(v, path)?.as_f64().filter(|x| x.is_finite())
}

fn pair(v: &Value, value: &[&str], error: &[&str]) -> Option<(f64, f64)> {
    Some((num(v, value)?, num(v, error)?))
}

/// Reads one run's row from `SWEEP/job.dir/summary.json`.
pub fn read_row(sweep_dir: &Path, job: &Job) -> Result<Row, SweepError> {
    let dir = sweep_dir.join(&job.dir);
    let mut row = Row {
        engine: job.engine,
        n: job.n,
        seed: job.seed,
        status: String::new(),
        n_max_over_nc: None,
        n_max_over_nc_com: None,
        sigma_over_r: None,
        kurtosis: None,
        relaxation_time: None,
        mean_temperature_over_t0: None,
        independent_samples: None,
        simulated_time: None,
        collisions: None,
        wall_clock_seconds: None,
        simulated_time_per_wall_second: None,
        dir: job.dir.clone(),
        note: String::new(),
    };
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
        RunState::Finished => {}
    }
    let path = dir.join("summary.json");
    let text =
        std::fs::read_to_string(&path).map_err(|e| SweepError::Io { path: path.display().to_string(), error: e })?;
    let s: Value = serde_json::from_str(&text)
        .map_err(|e| SweepError::BadSummary { path: path.display().to_string(), why: e.to_string() })?;
    row.status = s["status"].as_str().unwrap_or("unknown").to_string();
    if let Some(err) = s["error"].as_str() {
        row.note = err.replace(['\n', ','], " ");
    }
    row.n_max_over_nc = pair(&s, &["n_max_over_nc"], &["n_max_over_nc_error"]);
    row.n_max_over_nc_com =
        pair(&s, &["analysis", "n_max_over_nc_com_frame"], &["analysis", "n_max_over_nc_com_frame_error"]);
    row.sigma_over_r = pair(&s, &["sigma_over_R"], &["sigma_over_R_error"]);
    row.kurtosis = pair(&s, &["analysis", "com", "kurtosis"], &["analysis", "com", "kurtosis_error"]);
    row.relaxation_time = pair(&s, &["relaxation_time"], &["relaxation_time_error"]);
    row.mean_temperature_over_t0 = num(&s, &["analysis", "mean_temperature_over_T0"]);
    row.independent_samples = num(&s, &["analysis", "com", "independent_samples"]);
    row.simulated_time = num(&s, &["simulated_time"]);
    row.collisions = num(&s, &["collisions"]);
    row.wall_clock_seconds = num(&s, &["wall_clock_seconds"]);
    row.simulated_time_per_wall_second = num(&s, &["simulated_time_per_wall_second"]);
    if row.status == "completed" && s.get("analysis").is_none() && row.note.is_empty() {
        row.note = format!("not analysed: run `granclust analyze {}`", dir.display());
    }
    Ok(row)
}

fn opt(w: &mut String, x: Option<f64>) {
    if let Some(x) = x {
        let _ = write!(w, ",{x}");
    } else {
        w.push(',');
    }
}

fn opt_pair(w: &mut String, x: Option<(f64, f64)>) {
    opt(w, x.map(|p| p.0));
    opt(w, x.map(|p| p.1));
}

/// Header of `sweep.csv`.
pub const ROWS_HEADER: &str = "engine,n,seed,status,n_max_over_nc,n_max_over_nc_error,n_max_over_nc_com,n_max_over_nc_com_error,\
sigma_over_R,sigma_over_R_error,kurtosis,kurtosis_error,relaxation_time,relaxation_time_error,mean_temperature_over_T0,\
independent_samples,simulated_time,collisions,wall_clock_seconds,simulated_time_per_wall_second,dir,note\n";

/// `sweep.csv` text.
pub fn write_rows_csv(rows: &[Row]) -> String {
    let mut w = String::from(ROWS_HEADER);
    for r in rows {
        let _ = write!(w, "{},{},{},{}", r.engine, r.n, r.seed, r.status);
        opt_pair(&mut w, r.n_max_over_nc);
        opt_pair(&mut w, r.n_max_over_nc_com);
        opt_pair(&mut w, r.sigma_over_r);
        opt_pair(&mut w, r.kurtosis);
        opt_pair(&mut w, r.relaxation_time);
        opt(&mut w, r.mean_temperature_over_t0);
        opt(&mut w, r.independent_samples);
        opt(&mut w, r.simulated_time);
        opt(&mut w, r.collisions);
        opt(&mut w, r.wall_clock_seconds);
        opt(&mut w, r.simulated_time_per_wall_second);
        let _ = writeln!(w, ",{},{}", r.dir, r.note);
    }
    w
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
    let spread_error = (v.len() >= 2).then(|| {
        let var = v.iter().map(|p| (p.0 - mean).powi(2)).sum::<f64>() / (k - 1.0);
        (var / k).sqrt()
    });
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
            Aggregate {
                engine,
                n,
                runs: all.len(),
                completed: done.len(),
                n_max_over_nc: combine(done.iter().filter_map(|r| r.n_max_over_nc)),
                n_max_over_nc_com: combine(done.iter().filter_map(|r| r.n_max_over_nc_com)),
                sigma_over_r: combine(done.iter().filter_map(|r| r.sigma_over_r)),
                kurtosis: combine(done.iter().filter_map(|r| r.kurtosis)),
                relaxation_time: combine(done.iter().filter_map(|r| r.relaxation_time)),
                wall_seconds_per_time_unit: (!cost.is_empty()).then(|| cost.iter().sum::<f64>() / cost.len() as f64),
            }
        })
        .collect()
}

/// Header of `sweep_by_n.csv`.
pub const AGGREGATE_HEADER: &str = "engine,n,runs,completed,\
n_max_over_nc,n_max_over_nc_error,n_max_over_nc_spread_error,\
n_max_over_nc_com,n_max_over_nc_com_error,n_max_over_nc_com_spread_error,\
sigma_over_R,sigma_over_R_error,sigma_over_R_spread_error,\
kurtosis,kurtosis_error,kurtosis_spread_error,\
relaxation_time,relaxation_time_error,relaxation_time_spread_error,wall_seconds_per_time_unit\n";

/// `sweep_by_n.csv` text.
pub fn write_aggregate_csv(aggs: &[Aggregate]) -> String {
    let mut w = String::from(AGGREGATE_HEADER);
    for a in aggs {
        let _ = write!(w, "{},{},{},{}", a.engine, a.n, a.runs, a.completed);
        for c in [a.n_max_over_nc, a.n_max_over_nc_com, a.sigma_over_r, a.kurtosis, a.relaxation_time] {
            opt(&mut w, c.map(|c| c.mean));
            opt(&mut w, c.map(|c| c.error));
            opt(&mut w, c.and_then(|c| c.spread_error));
        }
        opt(&mut w, a.wall_seconds_per_time_unit);
        w.push('\n');
    }
    w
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
