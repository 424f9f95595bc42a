//! A finished run directory read back: its typed summary, time series and snapshots, in the
//! shape the analysis takes (native and LAMMPS runs alike).

use super::Summary;
use super::identity::SNAPSHOTS_FILE;
use super::series::{self, Series};
use crate::edmd::State;
use crate::error::{AnalysisError, Result};
use crate::io::snapshot;
use crate::observe::analysis;
use crate::scene::{Container, Wall};
use std::path::{Path, PathBuf};

/// A finished run loaded from its directory.
#[derive(Debug, Clone)]
pub struct RunDir {
    /// The directory.
    pub dir: PathBuf,
    /// `summary.json`.
    pub summary: Summary,
    /// Circle radius R.
    pub radius: f64,
    /// Disk diameter.
    pub diameter: f64,
    /// Disk mass.
    pub mass: f64,
    /// Temperature unit: the thermal wall's T0, else the initial temperature.
    pub t0: f64,
    /// The scene's warm-up.
    pub warmup: f64,
    /// Snapshot times.
    pub frame_times: Vec<f64>,
    /// Snapshots (positions, velocities).
    pub frames: Vec<State>,
    /// The time series.
    pub series: Series,
    /// `snapshots.bin` ended inside a frame (an interrupted writer); that frame was dropped.
    pub truncated: bool,
}

fn not_a_run(what: String) -> crate::error::Error {
    AnalysisError::NotARun(what).into()
}

impl RunDir {
    /// Loads a finished run; says plainly when the directory is not one (missing, interrupted,
    /// unfinished, foreign, not a circle, no snapshots).
    pub fn load(dir: &Path) -> Result<RunDir> {
        let summary = RunDir::finished_summary(dir)?;
        if !matches!(summary.scene.container, Container::Circle { .. }) {
            crate::fail!("{}: radial analysis needs a circular container, this run is periodic", dir.display());
        }
        let snaps_path = dir.join(SNAPSHOTS_FILE);
        if !snaps_path.exists() {
            crate::fail!("{}: no snapshots.bin (run with run.snapshots = true to analyse profiles)", dir.display());
        }
        let snaps = snapshot::read(&snaps_path)?;
        let series = series::read(&dir.join(series::FILE))?;
        RunDir::from_parts(dir, summary, snaps, series)
    }

    /// The `summary.json` of a finished run whose data files are the ones it records (sizes
    /// and CRC-32s checked), reading nothing else: the checks of [`RunDir::load`] without
    /// loading the frames (the Python module's `RunDir` memory-maps them instead).
    pub fn finished_summary(dir: &Path) -> Result<Summary> {
        if !dir.is_dir() {
            return Err(not_a_run(format!("{} does not exist or is not a directory", dir.display())));
        }
        crate::io::lock::refuse_in_progress(
            dir,
            &format!(", or look at what it has written so far with `granclust analyze --live {}`", dir.display()),
        )?;
        let summary_path = dir.join(super::summary::FILE);
        if !summary_path.exists() && dir.join(super::checkpoint::FILE).exists() {
            return Err(not_a_run(format!(
                "{} holds an interrupted run (checkpoint.bin, no summary.json): finish it with {}",
                dir.display(),
                crate::error::resume_run_hint(&dir.display().to_string())
            )));
        }
        if !summary_path.exists() {
            let partial = std::fs::read_dir(dir)
                .map(|d| d.filter_map(|e| e.ok()).any(|e| e.file_name().to_string_lossy().ends_with(".partial")))
                .unwrap_or(false);
            return Err(not_a_run(if partial {
                format!(
                    "{} holds an unfinished run (only *.partial files, no summary.json): wait for it or rerun",
                    dir.display()
                )
            } else {
                format!("{} is not a granclust run directory (no summary.json)", dir.display())
            }));
        }
        let summary = Summary::read(dir)?;
        super::identity::verify(dir, summary.run_id.as_deref(), &summary.files)?;
        Ok(summary)
    }

    /// The `snapshots.bin` of a finished run, after the checks of [`RunDir::finished_summary`]
    /// (not in progress, finished, every data file the one the run recorded): what `export`,
    /// `movie` and `snapshot` read, so a damaged or mixed file is refused as `analyze`
    /// refuses it.
    pub fn verified_snapshots(dir: &Path) -> Result<PathBuf> {
        crate::io::lock::refuse_in_progress(dir, "")?;
        let s = dir.join(SNAPSHOTS_FILE);
        if !s.is_file() {
            crate::fail!("{}: no snapshots.bin (a run with run.snapshots = true writes it)", dir.display());
        }
        RunDir::finished_summary(dir)?;
        Ok(s)
    }

    /// What a run still in progress (or killed) has written so far: the scene from its lock's
    /// record, the complete rows of `timeseries.csv.partial` and the complete frames of
    /// `snapshots.bin.partial` (their final names once committed). Reads only; a native run.
    pub fn load_live(dir: &Path) -> Result<RunDir> {
        #[derive(serde::Deserialize)]
        struct Live {
            engine: crate::record::EngineKind,
            scene: crate::scene::Scene,
        }
        let live: Live = crate::io::lock::record(dir)
            .and_then(|h| h.run)
            .and_then(|v| serde_json::from_value(v).ok())
            .ok_or_else(|| {
                not_a_run(format!(
                    "{}: no native run in progress here (its lock records none): `granclust analyze {}` reads a finished run",
                    dir.display(),
                    dir.display()
                ))
            })?;
        let newest = |name: &str| {
            let partial = dir.join(format!("{name}.partial"));
            if partial.is_file() { partial } else { dir.join(name) }
        };
        let series_path = newest(series::FILE);
        let text = std::fs::read_to_string(&series_path).map_err(|e| crate::err!("{}: {e}", series_path.display()))?;
        // The writer may be inside a row: only complete lines count.
        let complete = &text[..text.rfind('\n').map_or(0, |k| k + 1)];
        if complete.lines().nth(1).is_none() {
            crate::fail!(
                "{}: the run has written no complete row yet (rows reach the file every few seconds): try again shortly",
                dir.display()
            );
        }
        let series = series::Series::from_rows(crate::io::table::from_text(&series_path, complete)?);
        let snaps_path = newest(SNAPSHOTS_FILE);
        if std::fs::metadata(&snaps_path).map_or(true, |m| m.len() < snapshot::HEADER_LEN as u64) {
            crate::fail!(
                "{}: no snapshot frame written yet (the first is at the end of the warm-up, t = {}): try again later",
                dir.display(),
                live.scene.run.warmup
            );
        }
        let snaps = snapshot::read(&snaps_path)?;
        let scene = live.scene;
        let summary =
            Summary::new(live.engine, &scene, super::Status::Failed, Some("in progress (a live look)".into()));
        RunDir::from_parts(dir, summary, snaps, series)
    }

    fn from_parts(dir: &Path, summary: Summary, snaps: snapshot::Snapshots, series: Series) -> Result<RunDir> {
        let scene = &summary.scene;
        let Container::Circle { radius } = scene.container else {
            crate::fail!("{}: radial analysis needs a circular container, this run is periodic", dir.display());
        };
        let t0 = match scene.wall {
            Some(Wall::Thermal { temperature }) => temperature,
            _ => scene.particles.temperature,
        };
        let frame_times: Vec<f64> = snaps.frames.iter().map(|f| f.time).collect();
        let frames: Vec<State> = snaps.frames.into_iter().map(|f| (f.x, f.v)).collect();
        Ok(RunDir {
            dir: dir.to_path_buf(),
            radius,
            diameter: scene.particles.diameter,
            mass: scene.particles.mass,
            t0,
            warmup: scene.run.warmup,
            summary,
            frame_times,
            frames,
            series,
            truncated: snaps.truncated,
        })
    }

    /// The analysis input using only what was recorded up to time `until` (∞: everything).
    pub fn input(&self, bins: usize, until: f64) -> analysis::Input<'_> {
        let nf = self.frame_times.partition_point(|&t| t <= until);
        let ns = self.series.times.partition_point(|&t| t <= until);
        analysis::Input {
            radius: self.radius,
            diameter: self.diameter,
            mass: self.mass,
            t0: self.t0,
            warmup: self.warmup,
            frame_times: &self.frame_times[..nf],
            frames: &self.frames[..nf],
            series_times: &self.series.times[..ns],
            series_com: &self.series.com[..ns],
            series_ke: &self.series.kinetic_energy[..ns],
            series_injected: &self.series.energy_injected[..ns],
            profile_bins: bins,
        }
    }
}
