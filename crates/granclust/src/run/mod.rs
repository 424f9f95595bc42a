//! The native driver: a [`Run`] owns an engine and a schedule of [`RunObserver`]s (the time
//! series, snapshots, invariant checks, progress, the checkpoint trigger), advances the engine
//! from one wanted time to the next, and writes checkpoints from which it continues byte for
//! byte. [`run_scene`] is what `granclust run`, sweeps and the studies call; what it writes is
//! the engine-neutral run directory of [`crate::record`] ([`Summary`],
//! [`series`](crate::record::series), [`RunDir`](crate::record::RunDir)), which LAMMPS runs
//! write too.
//!
//! ```no_run
//! use granclust::run::{RunOptions, run_scene};
//! use granclust::scene::Scene;
//! let mut scene = Scene::default_scene();
//! scene.particles.n = 700;
//! scene.run.production = 2000.0;
//! let report = run_scene(&scene.validated()?, &RunOptions::new("out"))?;
//! println!("{} collisions", report.summary.collisions.unwrap_or(0));
//! # Ok::<(), granclust::error::Error>(())
//! ```

pub mod analyze;
mod figures;
pub mod memory;
mod native;
pub mod observer;
pub mod observers;
pub mod precision;
pub mod series;

pub use analyze::{DEFAULT_PROFILE_BINS, analyze_and_record, analyze_read_only};
pub use native::{Checkpointing, DEFAULT_CHECKPOINT_INTERVAL, RunOptions, RunReport, run_scene};
pub use observer::{Control, Observer, RunObserver};

use crate::edmd::{Engine, Schedule};
use crate::error::{Error, Result};
use crate::record::{RunCheckpoint, Summary, checkpoint};
use crate::scene::SceneSource;
use std::path::PathBuf;
use std::time::Instant;

/// Progress callback of a run inside a larger job: receives the run's simulated time.
pub type Report = std::sync::Arc<dyn Fn(f64) + Send + Sync>;

/// Where a run writes its checkpoints, and the scene source they record.
struct CheckpointTarget {
    dir: PathBuf,
    source: SceneSource,
}

/// An engine and its observers, advanced to an end time.
pub struct Run {
    engine: Engine,
    observers: Schedule<dyn RunObserver>,
    end: f64,
    ke0: f64,
    wall_before: f64,
    started: Instant,
    checkpoints: Option<CheckpointTarget>,
}

impl Run {
    /// A run of `engine` to simulated time `end`, with no observers yet.
    pub fn new(engine: Engine, end: f64) -> Run {
        let ke0 = engine.kinetic_energy();
        Run {
            engine,
            observers: Schedule::new(),
            end,
            ke0,
            wall_before: 0.0,
            started: Instant::now(),
            checkpoints: None,
        }
    }

    /// Adds an observer; observers due at the same time are called in the order added.
    pub fn with(mut self, o: impl RunObserver + 'static) -> Run {
        self.observers.push(Box::new(o));
        self
    }

    /// Checkpoints (when an observer asks for one) go to `dir/checkpoint.bin` and record
    /// the scene source.
    pub fn checkpoint_to(mut self, dir: PathBuf, source: SceneSource) -> Run {
        self.checkpoints = Some(CheckpointTarget { dir, source });
        self
    }

    /// The engine.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// Kinetic energy at t = 0 (carried through checkpoints).
    pub fn initial_kinetic_energy(&self) -> f64 {
        self.ke0
    }

    /// Wall-clock seconds of the simulation so far, over all sessions.
    pub fn wall_seconds(&self) -> f64 {
        self.wall_before + self.started.elapsed().as_secs_f64()
    }

    /// Starts a fresh run: every observer creates its outputs.
    pub fn start(&mut self) -> Result<()> {
        for o in self.observers.observers_mut() {
            o.start(&self.engine)?;
        }
        Ok(())
    }

    /// Continues from a checkpoint: the engine's state and every observer's.
    pub fn resume(&mut self, c: &RunCheckpoint) -> Result<()> {
        self.engine.restore(&c.engine)?;
        self.resume_around_engine(c)
    }

    /// [`Run::resume`] for an engine that already holds the checkpoint's state: the run's own
    /// sums and the observers' states only.
    pub fn resume_around_engine(&mut self, c: &RunCheckpoint) -> Result<()> {
        self.ke0 = c.ke0;
        self.wall_before = c.wall_before;
        for o in self.observers.observers_mut() {
            let bytes = c.observer(o.name()).ok_or_else(|| {
                crate::damaged!(
                    "damaged checkpoint: no state of the {} observer (written for another run setup)",
                    o.name()
                )
            })?;
            o.restore(bytes)?;
        }
        Ok(())
    }

    /// Advances to the end, serving every observer at its times. Returns
    /// [`Error::Interrupted`] after writing a checkpoint when an observer asked to stop.
    pub fn advance(&mut self) -> Result<()> {
        while let Some(control) = self.observers.advance::<Error>(&mut self.engine, self.end)? {
            let path = self.write_checkpoint()?;
            if control == Control::Stop {
                let dir = self.checkpoints.as_ref().map(|c| c.dir.display().to_string()).unwrap_or_default();
                return Err(Error::Interrupted { time: self.engine.now(), path, dir });
            }
        }
        Ok(())
    }

    /// Writes a checkpoint now; returns its path.
    pub fn write_checkpoint(&mut self) -> Result<String> {
        let Some(target) = &self.checkpoints else {
            return Err(crate::failed!("a checkpoint was asked for, but this run has no checkpoint directory"));
        };
        let mut observers = vec![];
        for o in self.observers.observers_mut() {
            observers.push((o.name().to_string(), o.save()?));
        }
        RunCheckpoint {
            source: target.source.clone(),
            ke0: self.ke0,
            wall_before: self.wall_before + self.started.elapsed().as_secs_f64(),
            observers,
            engine: self.engine.save(),
        }
        .write(&target.dir)?;
        Ok(target.dir.join(checkpoint::FILE).display().to_string())
    }

    /// Lets every observer finish its outputs and record its results in `summary`.
    pub fn finish(&mut self, summary: &mut Summary) -> Result<()> {
        let mut first_error = None;
        for o in self.observers.observers_mut() {
            if let Err(e) = o.finish(&self.engine, summary) {
                first_error.get_or_insert(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    }
}
