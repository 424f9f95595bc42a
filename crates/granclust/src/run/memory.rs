//! A run recorded in memory instead of a directory: the centre of mass and kinetic energy at
//! every series time, and snapshots after the warm-up, gathered by observers on the same
//! schedule a written run uses. For scripts and tests that analyse a trajectory directly.

use super::Run;
use super::observer::{Control, Observer, RunObserver};
use crate::edmd::{Engine, State};
use crate::error::{Error, Result};
use crate::observe::analysis::{self, Analysis};
use std::cell::RefCell;
use std::rc::Rc;

/// A trajectory gathered in memory.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Snapshot times.
    pub frame_times: Vec<f64>,
    /// Snapshots.
    pub frames: Vec<State>,
    /// Series times.
    pub series_times: Vec<f64>,
    /// Centre of mass at the series times.
    pub com: Vec<[f64; 2]>,
    /// Kinetic energy at the series times.
    pub kinetic_energy: Vec<f64>,
    /// Cumulative energy injected by the wall at the series times.
    pub energy_injected: Vec<f64>,
}

impl Trajectory {
    /// Analyses it as a run of a circle of `radius` (disks of diameter and mass 1, T0 = 1).
    pub fn analyse(&self, radius: f64, warmup: f64, bins: usize) -> Result<Analysis> {
        Ok(analysis::analyse(&analysis::Input {
            radius,
            diameter: 1.0,
            mass: 1.0,
            t0: 1.0,
            warmup,
            frame_times: &self.frame_times,
            frames: &self.frames,
            series_times: &self.series_times,
            series_com: &self.com,
            series_ke: &self.kinetic_energy,
            series_injected: &self.energy_injected,
            profile_bins: bins,
        })?)
    }
}

struct SeriesRecorder {
    into: Rc<RefCell<Trajectory>>,
    interval: f64,
    next: u64,
}

impl Observer<Error> for SeriesRecorder {
    fn name(&self) -> &'static str {
        "memory series"
    }
    fn next_time(&self) -> f64 {
        self.next as f64 * self.interval
    }
    fn observe(&mut self, e: &Engine) -> Result<Control> {
        let row = crate::record::series::SeriesRow::of(e);
        let mut t = self.into.borrow_mut();
        t.series_times.push(row.time);
        t.com.push([row.com_x, row.com_y]);
        t.kinetic_energy.push(row.kinetic_energy);
        t.energy_injected.push(row.energy_injected);
        self.next += 1;
        Ok(Control::Continue)
    }
}

impl RunObserver for SeriesRecorder {}

struct FrameRecorder {
    into: Rc<RefCell<Trajectory>>,
    warmup: f64,
    interval: f64,
    next: u64,
}

impl Observer<Error> for FrameRecorder {
    fn name(&self) -> &'static str {
        "memory frames"
    }
    fn next_time(&self) -> f64 {
        self.warmup + self.next as f64 * self.interval
    }
    fn observe(&mut self, e: &Engine) -> Result<Control> {
        let mut t = self.into.borrow_mut();
        t.frame_times.push(e.now());
        t.frames.push(e.state());
        self.next += 1;
        Ok(Control::Continue)
    }
}

impl RunObserver for FrameRecorder {}

/// Runs `engine` to `warmup + production`, recording the series every `series_dt` from t = 0
/// and a snapshot every `snap_dt` from `warmup` on.
pub fn record(engine: Engine, warmup: f64, production: f64, snap_dt: f64, series_dt: f64) -> Result<Trajectory> {
    let into = Rc::new(RefCell::new(Trajectory::default()));
    let mut run = Run::new(engine, warmup + production)
        .with(SeriesRecorder { into: Rc::clone(&into), interval: series_dt, next: 0 })
        .with(FrameRecorder { into: Rc::clone(&into), warmup, interval: snap_dt, next: 0 });
    run.start()?;
    run.advance()?;
    drop(run);
    Ok(Rc::try_unwrap(into).map(RefCell::into_inner).unwrap_or_else(|rc| rc.borrow().clone()))
}
