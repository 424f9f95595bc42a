//! A native run's checkpoint (`DIR/checkpoint.bin`): the scene it was started from, the run
//! loop's counters and invariant-check accumulators, the lengths of the output files so far,
//! and the engine's full dynamic state, inside the CRC-checked envelope of `io::checkpoint`.

use anyhow::{Result, anyhow, bail};
use granclust::io::bytes::{ByteReader, ByteWriter, ShortRead};
use granclust::io::checkpoint;
use granclust::scene::Scene;
use std::path::Path;

/// File name inside the run directory.
pub const FILE: &str = "checkpoint.bin";

/// Where a scene came from: its TOML text and the `--set` overrides applied to it.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneSource {
    /// The TOML text.
    pub text: String,
    /// The overrides.
    pub overrides: Vec<String>,
}

/// Invariant checks made during the run.
#[derive(Debug, Default, Clone, serde::Serialize)]
pub struct Checks {
    pub count: u64,
    pub max_overlap_over_d: f64,
    pub max_wall_excess_over_d: f64,
    pub max_energy_budget_residual: f64,
}

/// The run loop's state between two time-series rows.
#[derive(Debug, Clone, Default)]
pub struct LoopState {
    /// Next time-series row.
    pub k_series: u64,
    /// Next snapshot.
    pub k_snap: u64,
    /// Next invariant check.
    pub k_check: u64,
    /// Check accumulators.
    pub checks: Checks,
    /// Kinetic energy at t = 0.
    pub ke0: f64,
    /// Wall-clock seconds spent before this session.
    pub wall_before: f64,
}

/// Everything a checkpoint holds.
pub struct RunCheckpoint {
    /// The scene the run was started from.
    pub source: SceneSource,
    /// Loop state.
    pub state: LoopState,
    /// Bytes of timeseries.csv.partial covered.
    pub series_len: u64,
    /// Bytes and frames of snapshots.bin.partial covered (None without snapshots).
    pub snapshots: Option<(u64, u64)>,
    /// The engine's state (see `Engine::save_state`).
    pub engine: Vec<u8>,
}

impl RunCheckpoint {
    /// Encodes and writes the checkpoint atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let mut w = ByteWriter::default();
        w.str(&self.source.text);
        w.u64(self.source.overrides.len() as u64);
        for o in &self.source.overrides {
            w.str(o);
        }
        let s = &self.state;
        for k in [s.k_series, s.k_snap, s.k_check, s.checks.count] {
            w.u64(k);
        }
        for x in [
            s.checks.max_overlap_over_d,
            s.checks.max_wall_excess_over_d,
            s.checks.max_energy_budget_residual,
            s.ke0,
            s.wall_before,
        ] {
            w.f64(x);
        }
        w.u64(self.series_len);
        match self.snapshots {
            Some((len, frames)) => {
                w.u8(1);
                w.u64(len);
                w.u64(frames);
            }
            None => w.u8(0),
        }
        w.bytes(&self.engine);
        checkpoint::write(&dir.join(FILE), &w.buf)?;
        Ok(())
    }

    /// Reads and decodes `dir/checkpoint.bin`.
    pub fn read(dir: &Path) -> Result<RunCheckpoint> {
        let path = dir.join(FILE);
        if !path.exists() {
            if dir.join("summary.json").exists() {
                bail!("{} holds a finished run (summary.json) and no checkpoint: nothing to resume", dir.display());
            }
            bail!("{} has no {FILE}: nothing to resume (start a new run without --resume)", dir.display());
        }
        let payload = checkpoint::read(&path)?;
        let bad = |e: ShortRead| anyhow!("{}: damaged checkpoint: {}", path.display(), e.0);
        let mut r = ByteReader::new(&payload);
        let text = r.str("scene").map_err(bad)?;
        let n = r.len("overrides", 8).map_err(bad)?;
        let overrides = (0..n).map(|_| r.str("override")).collect::<Result<_, _>>().map_err(bad)?;
        let k: Vec<u64> = (0..4).map(|_| r.u64("loop counters")).collect::<Result<_, _>>().map_err(bad)?;
        let f: Vec<f64> = (0..5).map(|_| r.f64("loop sums")).collect::<Result<_, _>>().map_err(bad)?;
        let series_len = r.u64("series length").map_err(bad)?;
        let snapshots = match r.u8("snapshot flag").map_err(bad)? {
            1 => Some((r.u64("snapshot length").map_err(bad)?, r.u64("snapshot frames").map_err(bad)?)),
            _ => None,
        };
        let engine = r.bytes("engine").map_err(bad)?.to_vec();
        if !r.at_end() {
            bail!("{}: damaged checkpoint: bytes after the engine state", path.display());
        }
        Ok(RunCheckpoint {
            source: SceneSource { text, overrides },
            state: LoopState {
                k_series: k[0],
                k_snap: k[1],
                k_check: k[2],
                checks: Checks {
                    count: k[3],
                    max_overlap_over_d: f[0],
                    max_wall_excess_over_d: f[1],
                    max_energy_budget_residual: f[2],
                },
                ke0: f[3],
                wall_before: f[4],
            },
            series_len,
            snapshots,
            engine,
        })
    }

    /// The scene the checkpoint was written for.
    pub fn scene(&self) -> Result<Scene> {
        Scene::parse(&self.source.text, &self.source.overrides).map_err(|e| anyhow!("the checkpoint's scene: {e}"))
    }
}

/// The first scene key whose value differs between two scenes (dotted path), if any.
pub fn first_difference(a: &Scene, b: &Scene) -> Option<String> {
    fn walk(x: &serde_json::Value, y: &serde_json::Value, path: &str) -> Option<String> {
        match (x, y) {
            (serde_json::Value::Object(p), serde_json::Value::Object(q)) => {
                for (k, v) in p {
                    let sub = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                    match q.get(k) {
                        Some(w) => {
                            if let Some(d) = walk(v, w, &sub) {
                                return Some(d);
                            }
                        }
                        None => return Some(sub),
                    }
                }
                q.keys()
                    .find(|k| !p.contains_key(*k))
                    .map(|k| if path.is_empty() { k.clone() } else { format!("{path}.{k}") })
            }
            _ if x == y => None,
            _ => Some(format!("{path} ({x} in the checkpoint, {y} now)")),
        }
    }
    let x = serde_json::to_value(a).ok()?;
    let y = serde_json::to_value(b).ok()?;
    walk(&x, &y, "")
}
