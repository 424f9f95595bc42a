//! Sweeps over N and seeds: the plan stored in `sweep.json`, the run directories, the rows of
//! `sweep.csv` and `sweep_by_n.csv`, the Slurm job-array script, and running it all
//! ([`exec`]).

pub mod exec;
mod slurm;
mod table;

pub use slurm::{
    SlurmArray, SlurmOutcome, SlurmResources, compress_indices, sbatch_script, slurm_arrays, slurm_duration,
    submit_slurm, time_limit_seconds,
};
pub use table::{Aggregate, AggregateRow, Combined, Row, aggregate, aggregate_rows, pair, read_row};

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub use crate::error::SweepError;
pub use crate::record::EngineKind;

/// Parses `--engine`: native, lammps or both.
pub fn parse_engines(s: &str) -> Result<Vec<EngineKind>, SweepError> {
    match s {
        "native" => Ok(vec![EngineKind::Native]),
        "lammps" => Ok(vec![EngineKind::Lammps]),
        "both" => Ok(vec![EngineKind::Native, EngineKind::Lammps]),
        _ => Err(SweepError::BadFlag {
            flag: "--engine",
            value: s.into(),
            allowed: "native, lammps, both or auto".into(),
        }),
    }
}

/// Parses `--n`: comma-separated N values or ranges `A:B:S` (A, A+S, … ≤ B); duplicates
/// dropped, order kept.
pub fn parse_n_list(s: &str) -> Result<Vec<usize>, SweepError> {
    let bad = |why: &str| SweepError::BadFlag {
        flag: "--n",
        value: s.into(),
        allowed: format!("{why}; allowed: comma-separated N ≥ 2 or ranges A:B:STEP, e.g. 150,315,480 or 150:5055:165"),
    };
    let mut out: Vec<usize> = Vec::new();
    for part in s.split(',').map(str::trim) {
        if part.is_empty() {
            return Err(bad("an empty entry"));
        }
        let nums: Vec<&str> = part.split(':').collect();
        let parse = |t: &str| t.trim().parse::<usize>().map_err(|_| bad(&format!("`{t}` is not a whole number")));
        let vals: Vec<usize> = match nums.as_slice() {
            [one] => vec![parse(one)?],
            [a, b, step] => {
                let (a, b, step) = (parse(a)?, parse(b)?, parse(step)?);
                if step == 0 || b < a {
                    return Err(bad(&format!("range `{part}` needs START ≤ END and STEP ≥ 1")));
                }
                (a..=b).step_by(step).collect()
            }
            _ => return Err(bad(&format!("`{part}` is neither N nor A:B:STEP"))),
        };
        for v in vals {
            if v < 2 {
                return Err(bad(&format!("N = {v} is below 2")));
            }
            if !out.contains(&v) {
                out.push(v);
            }
        }
    }
    if out.len() > 10_000 {
        return Err(bad("more than 10000 values"));
    }
    Ok(out)
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Job {
    /// Simulator.
    pub engine: EngineKind,
    /// Number of disks.
    pub n: usize,
    /// Seed (`run.seed`).
    pub seed: u64,
    /// Directory under the sweep directory.
    pub dir: String,
    /// Scene overrides of this run alone (`--engine auto`'s TC model where the plan chose it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub set: Vec<String>,
}

impl Job {
    /// A job with its conventional directory `runs/ENGINE-nN-sSEED`.
    pub fn new(engine: EngineKind, n: usize, seed: u64) -> Job {
        Job { engine, n, seed, dir: format!("runs/{engine}-n{n}-s{seed}"), set: vec![] }
    }

    /// A native job with the TC model at `tc`, in `runs/native-tc-nN-sSEED`.
    pub fn with_tc(n: usize, seed: u64, tc: f64) -> Job {
        Job {
            engine: EngineKind::Native,
            n,
            seed,
            dir: format!("runs/native-tc-n{n}-s{seed}"),
            set: vec![format!("collisions.tc={tc:e}")],
        }
    }

    /// The `--set` overrides that turn the sweep's scene into this run's scene.
    pub fn overrides(&self) -> Vec<String> {
        let mut o = vec![format!("particles.n={}", self.n), format!("run.seed={}", self.seed)];
        o.extend(self.set.iter().cloned());
        o
    }
}

/// The plan in `sweep.json`: the scene, the overrides, and the job list. Jobs are only ever
/// appended, so a job's index (its Slurm array index) never changes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPlan {
    /// Always "granclust-sweep".
    pub format: String,
    /// Crate version that wrote the plan.
    pub crate_version: String,
    /// The scene text (the embedded default when no file was given).
    pub scene_source: String,
    /// Where the scene came from ("(default)" or the path).
    pub scene_origin: String,
    /// `--set` overrides applied to every run before N and the seed.
    pub overrides: Vec<String>,
    /// The LAMMPS binary, when LAMMPS runs are part of the sweep.
    pub lmp: Option<PathBuf>,
    /// MPI ranks of every LAMMPS run (`--lmp-np`; absent: serial).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lmp_np: Option<u32>,
    /// The runs.
    pub jobs: Vec<Job>,
}

/// File name of the plan inside a sweep directory.
pub const PLAN_FILE: &str = "sweep.json";

impl SweepPlan {
    /// A new plan: jobs for every engine × N × seed, in that order.
    pub fn new(
        scene_source: String,
        scene_origin: String,
        overrides: Vec<String>,
        engines: &[EngineKind],
        ns: &[usize],
        seeds: &[u64],
    ) -> SweepPlan {
        let mut jobs = Vec::new();
        for &e in engines {
            for &n in ns {
                for &s in seeds {
                    jobs.push(Job::new(e, n, s));
                }
            }
        }
        SweepPlan {
            format: "granclust-sweep".into(),
            crate_version: env!("CARGO_PKG_VERSION").into(),
            scene_source,
            scene_origin,
            overrides,
            lmp: None,
            lmp_np: None,
            jobs,
        }
    }

    /// Reads `DIR/sweep.json`.
    pub fn read(dir: &Path) -> Result<SweepPlan, SweepError> {
        let path = dir.join(PLAN_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                SweepError::BadPlan {
                    path: path.display().to_string(),
                    why: "missing: this directory is not a sweep (run `granclust sweep --out DIR` first)".into(),
                }
            } else {
                SweepError::Io { path: path.display().to_string(), error: e }
            }
        })?;
        let plan: SweepPlan = serde_json::from_str(&text)
            .map_err(|e| SweepError::BadPlan { path: path.display().to_string(), why: e.to_string() })?;
        if plan.format != "granclust-sweep" {
            return Err(SweepError::BadPlan {
                path: path.display().to_string(),
                why: format!("format is {:?}, expected \"granclust-sweep\"", plan.format),
            });
        }
        Ok(plan)
    }

    /// Merges a freshly requested plan into this stored one: the same scene and overrides
    /// are required; jobs not yet present are appended.
    pub fn merge(&mut self, new: &SweepPlan, dir: &Path) -> Result<usize, SweepError> {
        let what = if self.scene_source != new.scene_source {
            Some("the scene")
        } else if self.overrides != new.overrides {
            Some("the --set overrides")
        } else {
            None
        };
        if let Some(what) = what {
            return Err(SweepError::OtherScene { dir: dir.display().to_string(), what: what.into() });
        }
        let before = self.jobs.len();
        for j in &new.jobs {
            if !self.jobs.iter().any(|k| k.dir == j.dir) {
                self.jobs.push(j.clone());
            }
        }
        if new.lmp.is_some() {
            self.lmp.clone_from(&new.lmp);
        }
        // The ranks change the cost, not the physics: the latest request wins.
        self.lmp_np = new.lmp_np;
        Ok(self.jobs.len() - before)
    }

    /// The scene overrides of one job: the sweep's, then N and the seed.
    pub fn job_overrides(&self, job: &Job) -> Vec<String> {
        let mut o = self.overrides.clone();
        o.extend(job.overrides());
        o
    }
}

/// State of a run directory, read from its files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunState {
    /// No output at all.
    NotStarted,
    /// Files but no summary.json, and no writer: killed.
    Unfinished,
    /// Another process writes it (its lock says so).
    InProgress,
    /// summary.json exists (completed, collapsed or failed).
    Finished,
}

/// Looks at a run directory.
pub fn run_state(dir: &Path) -> RunState {
    let output = |e: &std::fs::DirEntry| !crate::io::lock::is_lock_file(&e.file_name().to_string_lossy());
    if crate::io::lock::writer(dir).is_some() {
        RunState::InProgress
    } else if dir.join("summary.json").is_file() {
        RunState::Finished
    } else if std::fs::read_dir(dir).map(|d| d.filter_map(|e| e.ok()).any(|e| output(&e))).unwrap_or(false) {
        RunState::Unfinished
    } else {
        RunState::NotStarted
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn n_lists_and_ranges() {
        assert_eq!(parse_n_list("150,315, 480").unwrap(), vec![150, 315, 480]);
        assert_eq!(parse_n_list("100:400:100,150,200").unwrap(), vec![100, 200, 300, 400, 150]);
        for bad in ["", "1", "a", "10:5:1", "5:10:0", "1:2:3:4", "3,,4"] {
            let e = parse_n_list(bad).unwrap_err().to_string();
            assert!(e.starts_with("--n = "), "{e}");
            assert!(e.contains("allowed"), "{e}");
        }
    }

    #[test]
    fn array_indices_compress() {
        assert_eq!(compress_indices(&[8, 0, 1, 2, 5, 7]), "0-2,5,7-8");
        assert_eq!(compress_indices(&[3]), "3");
    }

    #[test]
    fn merge_appends_and_keeps_indices() {
        let e = [EngineKind::Native];
        let mut a = SweepPlan::new("s".into(), "x".into(), vec![], &e, &[10, 20], &[1]);
        let b = SweepPlan::new("s".into(), "x".into(), vec![], &e, &[20, 30], &[1, 2]);
        assert_eq!(a.merge(&b, Path::new("d")).unwrap(), 3);
        let dirs: Vec<&str> = a.jobs.iter().map(|j| j.dir.as_str()).collect();
        assert_eq!(
            dirs,
            [
                "runs/native-n10-s1",
                "runs/native-n20-s1",
                "runs/native-n20-s2",
                "runs/native-n30-s1",
                "runs/native-n30-s2"
            ]
        );
        let c = SweepPlan::new("other".into(), "x".into(), vec![], &e, &[10], &[1]);
        assert!(a.merge(&c, Path::new("d")).unwrap_err().to_string().contains("the scene"));
    }
}
