//! A native run's checkpoint (`DIR/checkpoint.bin`): the scene it was started from, the run's
//! own sums, every observer's saved state (output lengths, counters, accumulators) and the
//! engine's full dynamic state, inside the CRC-checked envelope of `io::checkpoint`. The
//! payload has its own format version, so a patch release resumes a run its predecessor
//! started; only a change of this layout is refused.

use crate::error::{Result, ResultExt};
use crate::io::bytes::{ByteReader, ByteWriter, ShortRead};
use crate::io::checkpoint;
use crate::scene::{Scene, SceneSource};
use std::path::Path;

/// File name inside the run directory.
pub const FILE: &str = "checkpoint.bin";

/// Everything a checkpoint holds.
#[derive(Debug, Clone)]
pub struct RunCheckpoint {
    /// The scene the run was started from.
    pub source: SceneSource,
    /// Kinetic energy at t = 0.
    pub ke0: f64,
    /// Wall-clock seconds spent before the session that wrote the checkpoint ended.
    pub wall_before: f64,
    /// Each observer's saved state, by name.
    pub observers: Vec<(String, Vec<u8>)>,
    /// The engine's state (see `Engine::save_state`).
    pub engine: Vec<u8>,
}

impl RunCheckpoint {
    /// Encodes and writes the checkpoint atomically into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let mut w = ByteWriter::default();
        w.str(&self.source.text);
        w.u64(self.source.overrides.len() as u64);
        for o in &self.source.overrides {
            w.str(o);
        }
        w.f64(self.ke0);
        w.f64(self.wall_before);
        w.u64(self.observers.len() as u64);
        for (name, bytes) in &self.observers {
            w.str(name);
            w.bytes(bytes);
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
                crate::fail!(
                    "{} holds a finished run (summary.json) and no checkpoint: nothing to resume",
                    dir.display()
                );
            }
            crate::fail!(
                "{} has no {FILE}: nothing to resume (start a new run without {})",
                dir.display(),
                crate::error::switch("resume")
            );
        }
        let payload = checkpoint::read(&path)?;
        decode(&payload).with_context(|| format!("{}: damaged checkpoint", path.display()))
    }

    /// The scene the checkpoint was written for.
    pub fn scene(&self) -> Result<Scene> {
        Scene::parse(&self.source.text, &self.source.overrides).context("the checkpoint's scene")
    }

    /// Refuses to resume when `given` (the scene the user named on resuming) differs from the
    /// checkpoint's `scene`; the message names the first differing key.
    pub fn check_scene(&self, scene: &Scene, given: &Scene, dir: &Path) -> Result<()> {
        if let Some(d) = first_difference(scene, given) {
            crate::fail!(
                "{}: the checkpoint was written for another scene (scene key `{d}`); resume without a scene or {}, or start afresh with {}",
                dir.display(),
                crate::error::opt("set"),
                crate::error::switch("force")
            );
        }
        Ok(())
    }

    /// The saved state of observer `name`.
    pub fn observer(&self, name: &str) -> Option<&[u8]> {
        self.observers.iter().find(|(n, _)| n == name).map(|(_, b)| b.as_slice())
    }
}

fn decode(payload: &[u8]) -> Result<RunCheckpoint> {
    let bad = |e: ShortRead| crate::err!("{}", e.0);
    let mut r = ByteReader::new(payload);
    let text = r.str("scene").map_err(bad)?;
    let n = r.len("overrides", 8).map_err(bad)?;
    let overrides = (0..n).map(|_| r.str("override")).collect::<Result<_, _>>().map_err(bad)?;
    let ke0 = r.f64("initial kinetic energy").map_err(bad)?;
    let wall_before = r.f64("wall-clock seconds").map_err(bad)?;
    let k = r.len("observers", 16).map_err(bad)?;
    let mut observers = Vec::with_capacity(k);
    for _ in 0..k {
        let name = r.str("observer name").map_err(bad)?;
        let bytes = r.bytes("observer state").map_err(bad)?.to_vec();
        observers.push((name, bytes));
    }
    let engine = r.bytes("engine").map_err(bad)?.to_vec();
    if !r.at_end() {
        crate::fail!("bytes after the engine state");
    }
    Ok(RunCheckpoint { source: SceneSource { text, overrides }, ke0, wall_before, observers, engine })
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
