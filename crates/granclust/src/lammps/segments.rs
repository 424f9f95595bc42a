//! A LAMMPS run in segments: the record of where each segment started
//! (`lammps_segments.json`), the restart files LAMMPS leaves, which of them is complete, and
//! the stitching of the segments' series and dumps into one run without a duplicated or
//! missing row.
//!
//! Segment 0 starts from the data file at step 0; segment k ≥ 1 continues from the restart
//! file written at step s_k. Segment k's rows with s_k < step ≤ s_(k+1) are kept (segment 0
//! also keeps step 0): what a segment wrote after the step the next one continued from was
//! redone by the next one.

use super::parse::{self, DumpFrame, SeriesRow};
use crate::error::{Result, ResultExt};
use crate::io::atomic;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The record of a run's segments, in its directory.
pub const FILE: &str = "lammps_segments.json";

/// Prefix of LAMMPS's restart files: `restart.granclust.STEP`.
pub const RESTART_PREFIX: &str = "restart.granclust.";

/// Written by the deck after the restart file of a stop: holds that file's step.
pub const DONE_FILE: &str = "restart.granclust.done";

/// One segment of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SegmentRecord {
    /// 0, 1, 2, …
    pub index: u32,
    /// The step of the restart file it continued from (0 for segment 0).
    pub restart_step: u64,
    /// Wall-clock seconds it ran.
    pub wall_seconds: f64,
}

/// The segments of a run and the scene they run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentLog {
    /// The scene (a continuation must run the same one).
    pub scene: Scene,
    /// The segments, in order.
    pub segments: Vec<SegmentRecord>,
}

impl SegmentLog {
    /// A fresh run: segment 0 alone.
    pub fn fresh(scene: &Scene) -> SegmentLog {
        SegmentLog {
            scene: scene.clone(),
            segments: vec![SegmentRecord { index: 0, restart_step: 0, wall_seconds: 0.0 }],
        }
    }

    /// Reads `dir/lammps_segments.json`.
    pub fn read(dir: &Path) -> Result<SegmentLog> {
        let path = dir.join(FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|_| crate::err!("{} has no interrupted LAMMPS run ({FILE}): nothing to resume", dir.display()))?;
        let log: SegmentLog =
            serde_json::from_str(&text).with_context(|| format!("{}: damaged segment record", path.display()))?;
        if log.segments.is_empty() {
            return Err(crate::damaged!("{}: damaged segment record: no segments", path.display()));
        }
        Ok(log)
    }

    /// Writes it atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        atomic::write(&dir.join(FILE), serde_json::to_string_pretty(self)?.as_bytes())?;
        Ok(())
    }

    /// Wall-clock seconds over all segments.
    pub fn wall_seconds(&self) -> f64 {
        self.segments.iter().map(|s| s.wall_seconds).sum()
    }

    /// The range of steps each segment contributes: (after, up to and including).
    fn bounds(&self) -> Vec<(Option<u64>, Option<u64>)> {
        let s = &self.segments;
        (0..s.len())
            .map(|k| {
                let lo = (k > 0).then(|| s[k].restart_step);
                let hi = s.get(k + 1).map(|n| n.restart_step);
                (lo, hi)
            })
            .collect()
    }

    /// The series of all segments stitched into one (see the module's rule); each segment's
    /// injected energy, which starts again from 0, is offset by the total at its start.
    pub fn series(&self, dir: &Path) -> Result<Vec<SeriesRow>> {
        let mut rows: Vec<SeriesRow> = vec![];
        for (seg, (lo, hi)) in self.segments.iter().zip(self.bounds()) {
            let path = dir.join(segment_of(seg).file("series"));
            if !path.exists() {
                continue;
            }
            let offset = rows.last().map_or(0.0, |r| r.injected);
            for mut r in parse::read_series(&path)? {
                if lo.is_some_and(|l| r.step <= l) || hi.is_some_and(|h| r.step > h) {
                    continue;
                }
                r.injected += offset;
                rows.push(r);
            }
        }
        Ok(rows)
    }

    /// The dump frames of all segments stitched into one, and whether the last segment's dump
    /// ended in a truncated frame.
    pub fn frames(&self, dir: &Path) -> Result<(Vec<DumpFrame>, bool)> {
        let mut frames = vec![];
        let mut truncated = false;
        let n = self.segments.len();
        for (k, (seg, (lo, hi))) in self.segments.iter().zip(self.bounds()).enumerate() {
            let path = dir.join(segment_of(seg).file("dump"));
            if !path.exists() {
                continue;
            }
            let (f, t) = parse::read_dump(&path)?;
            if k + 1 == n {
                truncated = t;
            }
            frames
                .extend(f.into_iter().filter(|f| !(lo.is_some_and(|l| f.step <= l) || hi.is_some_and(|h| f.step > h))));
        }
        Ok((frames, truncated))
    }

    /// The newest restart file known to be complete: one a segment already continued from,
    /// the one a stop wrote (named by [`DONE_FILE`]), or one followed by a later row of the
    /// stitched series (LAMMPS writes a row before the restart file of the same step and goes
    /// on only once the file is written; a run killed while writing leaves no later row).
    pub fn newest_complete_restart(&self, dir: &Path) -> Result<Option<u64>> {
        let last_row = self.series(dir)?.last().map(|r| r.step);
        let done = std::fs::read_to_string(dir.join(DONE_FILE)).ok().and_then(|t| t.trim().parse::<u64>().ok());
        let mut steps = restart_steps(dir);
        steps.sort_unstable_by(|a, b| b.cmp(a));
        Ok(steps.into_iter().find(|&s| {
            done == Some(s)
                || last_row.is_some_and(|r| r > s)
                || self.segments.iter().any(|g| g.index > 0 && g.restart_step == s)
        }))
    }
}

/// The deck's view of a recorded segment (its file names).
pub fn segment_of(r: &SegmentRecord) -> super::deck::Segment {
    super::deck::Segment { index: r.index, restart_step: r.restart_step, checkpoint_interval: None }
}

/// The steps of the restart files in `dir`.
pub fn restart_steps(dir: &Path) -> Vec<u64> {
    let Ok(entries) = std::fs::read_dir(dir) else { return vec![] };
    entries
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().to_str()?.strip_prefix(RESTART_PREFIX)?.parse::<u64>().ok())
        .collect()
}

/// Deletes all restart files but the newest `keep` (the newest may be half-written when
/// LAMMPS is killed; the one before it is then the one to continue from).
pub fn prune_restarts(dir: &Path, keep: usize) {
    let mut steps = restart_steps(dir);
    steps.sort_unstable_by(|a, b| b.cmp(a));
    for s in steps.into_iter().skip(keep) {
        let _ = std::fs::remove_file(dir.join(format!("{RESTART_PREFIX}{s}")));
    }
}

/// Deletes the restart files after step `after` (all with `None`) and the stop's record.
pub fn remove_restarts(dir: &Path, after: Option<u64>) {
    for s in restart_steps(dir) {
        if after.is_none_or(|a| s > a) {
            let _ = std::fs::remove_file(dir.join(format!("{RESTART_PREFIX}{s}")));
        }
    }
    let _ = std::fs::remove_file(dir.join(DONE_FILE));
}

/// Deletes what earlier LAMMPS runs in `dir` left (segments, restart files, their series,
/// dumps, decks and logs), before a fresh run.
pub fn clear(dir: &Path) {
    remove_restarts(dir, None);
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.filter_map(|e| e.ok()) {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let segment_file = |base: &str, ext: &str| {
            name.strip_prefix(base)
                .and_then(|r| r.strip_suffix(ext))
                .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
        };
        if name == FILE
            || segment_file("series.granclust.", ".txt")
            || segment_file("dump.granclust.", ".txt")
            || segment_file("wall.granclust.", ".txt")
            || name == "wall.granclust.txt"
            || segment_file("in.granclust.", "")
            || segment_file("log.", ".lammps")
        {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(rows: &[(u64, f64)]) -> String {
        let mut s = "# header\n# cols\n".to_string();
        for (step, inj) in rows {
            s += &format!("{step} {} 0 0 10 1e20 {}\n", *step as f64 * 0.01, -inj);
        }
        s
    }

    #[test]
    fn stitching_keeps_each_step_once_and_offsets_the_injected_energy() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        // Segment 0 ran to step 500 with a checkpoint at 300; segment 1 continued from 300
        // and was killed after its row at 600.
        std::fs::write(
            dir.join("series.granclust.txt"),
            series(&[(0, 0.0), (100, 1.0), (200, 2.0), (300, 3.0), (400, 4.0), (500, 5.0)]),
        )
        .unwrap();
        std::fs::write(dir.join("series.granclust.1.txt"), series(&[(300, 0.0), (400, 0.5), (500, 1.5), (600, 2.5)]))
            .unwrap();
        let mut log = SegmentLog::fresh(&Scene::default_scene());
        log.segments.push(SegmentRecord { index: 1, restart_step: 300, wall_seconds: 1.0 });
        let rows = log.series(dir).unwrap();
        let steps: Vec<u64> = rows.iter().map(|r| r.step).collect();
        assert_eq!(steps, vec![0, 100, 200, 300, 400, 500, 600]);
        let injected: Vec<f64> = rows.iter().map(|r| r.injected).collect();
        assert_eq!(injected, vec![0.0, 1.0, 2.0, 3.0, 3.5, 4.5, 5.5]);
        // Restart files at 300 (continued from), 500 (a later row: complete) and 600 (no
        // later row: maybe half-written).
        for s in [300, 500, 600] {
            std::fs::write(dir.join(format!("{RESTART_PREFIX}{s}")), b"x").unwrap();
        }
        assert_eq!(log.newest_complete_restart(dir).unwrap(), Some(500));
        // A stop's restart file is complete though no row follows it.
        std::fs::write(dir.join(DONE_FILE), b"600\n").unwrap();
        assert_eq!(log.newest_complete_restart(dir).unwrap(), Some(600));
        remove_restarts(dir, Some(300));
        assert_eq!(restart_steps(dir), vec![300]);
        assert_eq!(log.newest_complete_restart(dir).unwrap(), Some(300));
        prune_restarts(dir, 0);
        assert!(restart_steps(dir).is_empty());
        assert_eq!(log.newest_complete_restart(dir).unwrap(), None);
    }

    #[test]
    fn clearing_removes_segment_files_and_nothing_else() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let keep = ["series.granclust.txt", "dump.granclust.txt", "in.granclust", "log.lammps", "notes.txt"];
        let gone = [
            "series.granclust.2.txt",
            "dump.granclust.1.txt",
            "in.granclust.3",
            "log.1.lammps",
            FILE,
            DONE_FILE,
            "restart.granclust.400",
        ];
        for f in keep.iter().chain(gone.iter()) {
            std::fs::write(dir.join(f), b"x").unwrap();
        }
        clear(dir);
        for f in keep {
            assert!(dir.join(f).exists(), "{f} kept");
        }
        for f in gone {
            assert!(!dir.join(f).exists(), "{f} removed");
        }
    }
}
