//! The standard observers of a run besides the time series: snapshots, invariant checks,
//! progress, and the trigger that asks for checkpoints (by wall-clock interval, on a signal,
//! at a requested stop time).

use super::observer::{Control, Observer, RunObserver, words};
use crate::edmd::Engine;
use crate::error::{EngineError, Error, Result};
use crate::io::snapshot::{Header, SnapshotWriter};
use crate::progress::Progress;
use crate::record::Summary;
use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::record::identity::SNAPSHOTS_FILE;
use crate::record::summary::Checks;

/// Snapshots at `warmup + k·interval`, k = 0 … ⌊production/interval⌋, as f32 records.
pub struct SnapshotObserver {
    path: PathBuf,
    header: Header,
    warmup: f64,
    interval: f64,
    count: u64,
    next: u64,
    writer: Option<SnapshotWriter>,
}

impl SnapshotObserver {
    /// Snapshots of a run with this header into `dir/snapshots.bin`.
    pub fn new(dir: &Path, header: Header, warmup: f64, production: f64, interval: f64) -> SnapshotObserver {
        SnapshotObserver {
            path: dir.join(SNAPSHOTS_FILE),
            header,
            warmup,
            interval,
            count: (production / interval).floor() as u64 + 1,
            next: 0,
            writer: None,
        }
    }
}

impl Observer<Error> for SnapshotObserver {
    fn name(&self) -> &'static str {
        "snapshots"
    }

    fn next_time(&self) -> f64 {
        if self.next < self.count { self.warmup + self.next as f64 * self.interval } else { f64::INFINITY }
    }

    fn start(&mut self, _e: &Engine) -> Result<()> {
        self.writer = Some(SnapshotWriter::create(&self.path, self.header)?);
        Ok(())
    }

    fn observe(&mut self, e: &Engine) -> Result<Control> {
        let (x, v) = e.state();
        let t = e.now();
        let w = self.writer.as_mut().ok_or_else(|| crate::failed!("snapshots were not started"))?;
        w.push(t, &x, &v)?;
        self.next += 1;
        Ok(Control::Continue)
    }

    fn save(&mut self) -> Result<Vec<u8>> {
        let w = self.writer.as_mut().ok_or_else(|| crate::failed!("snapshots were not started"))?;
        let len = w.sync()?;
        Ok([self.next, len, w.frames()].iter().flat_map(|x| x.to_le_bytes()).collect())
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let [next, len, frames] = words::<3>(bytes, "snapshots")?;
        self.next = next;
        self.writer = Some(SnapshotWriter::resume(&self.path, self.header, len, frames)?);
        Ok(())
    }
}

impl RunObserver for SnapshotObserver {
    fn finish(&mut self, _e: &Engine, summary: &mut Summary) -> Result<()> {
        if let Some(w) = self.writer.take() {
            summary.snapshots_written = w.frames();
            w.commit()?;
        }
        Ok(())
    }
}

/// Overlaps, wall excursions, cell membership, finiteness and the energy budget, every
/// `interval` (k·interval, k ≥ 1); a violation beyond 1e-9 stops the run.
pub struct CheckObserver {
    interval: f64,
    next: u64,
    ke0: f64,
    checks: Checks,
}

/// Tolerance of the invariant checks, in d (overlaps, wall) and relative (energy budget).
pub const CHECK_TOLERANCE: f64 = 1e-9;

impl CheckObserver {
    /// Checks every `interval` of a run whose kinetic energy at t = 0 was `ke0`.
    pub fn new(interval: f64, ke0: f64) -> CheckObserver {
        CheckObserver { interval, next: 1, ke0, checks: Checks::default() }
    }
}

/// The energy budget's violation as the check reports it: the residual, and per collision, so
/// that a slow drift over billions of collisions reads as what it is. In a dense core each
/// contact's geometry is rounded one way, the more the smaller the gaps in ulps: measured from
/// 10⁻²¹ of the energy per collision (N = 8000, t_c = 10⁻⁶) to 2·10⁻¹⁹ (N = 25 000, 10⁻⁶) and
/// 6·10⁻¹⁸ (N = 25 000, 10⁻⁷, where the precision watch warns); docs/validation/close-packed.md.
fn budget_violation(residual: f64, collisions: u64) -> String {
    let per =
        if collisions > 0 { format!(" ({:.1e} per collision)", residual / collisions as f64) } else { String::new() };
    format!(
        "energy budget residual {residual:e} > {CHECK_TOLERANCE:e} after {collisions} collisions{per}; a drift of \
         1e-21 to 1e-17 per collision is f64 round-off at the contacts of a dense core (larger collisions.tc, or no \
         --check and summary.json's energy_budget_residual), a jump is a bookkeeping fault"
    )
}

impl Observer<Error> for CheckObserver {
    fn name(&self) -> &'static str {
        "checks"
    }

    fn next_time(&self) -> f64 {
        self.next as f64 * self.interval
    }

    fn observe(&mut self, e: &Engine) -> Result<Control> {
        let r = e.check();
        let acc = &mut self.checks;
        acc.count += 1;
        acc.max_overlap_over_d = acc.max_overlap_over_d.max(r.max_overlap);
        acc.max_wall_excess_over_d = acc.max_wall_excess_over_d.max(r.max_wall_excess);
        let res = e.energy_budget_residual(self.ke0).abs();
        acc.max_energy_budget_residual = acc.max_energy_budget_residual.max(res);
        self.next += 1;
        if !r.ok(CHECK_TOLERANCE) {
            return Err(EngineError::Invariant { time: r.time, what: format!("{r:?}") }.into());
        }
        if res > CHECK_TOLERANCE {
            return Err(EngineError::Invariant {
                time: r.time,
                what: budget_violation(res, e.counts().pair_collisions),
            }
            .into());
        }
        Ok(Control::Continue)
    }

    fn save(&mut self) -> Result<Vec<u8>> {
        let c = &self.checks;
        let mut b: Vec<u8> = [self.next, c.count].iter().flat_map(|x| x.to_le_bytes()).collect();
        for x in [c.max_overlap_over_d, c.max_wall_excess_over_d, c.max_energy_budget_residual] {
            b.extend_from_slice(&x.to_bits().to_le_bytes());
        }
        Ok(b)
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let [next, count, a, b, c] = words::<5>(bytes, "checks")?;
        self.next = next;
        self.checks = Checks {
            count,
            max_overlap_over_d: f64::from_bits(a),
            max_wall_excess_over_d: f64::from_bits(b),
            max_energy_budget_residual: f64::from_bits(c),
        };
        Ok(())
    }
}

impl RunObserver for CheckObserver {
    fn finish(&mut self, _e: &Engine, summary: &mut Summary) -> Result<()> {
        summary.checks = Some(self.checks);
        Ok(())
    }
}

/// Progress on stderr at every time-series row (a bar on a terminal, plain lines in logs), or
/// a callback with the simulated time for a run inside a larger job.
pub struct ProgressObserver {
    interval: f64,
    next: u64,
    show: Option<Progress>,
    report: Option<super::Report>,
    started: Instant,
    collisions_at_start: Option<u64>,
}

impl ProgressObserver {
    /// Progress of a run to `total`, reported every `interval`: drawn when `report` is None,
    /// else passed to it.
    pub fn new(interval: f64, total: f64, report: Option<super::Report>) -> ProgressObserver {
        let show = report.is_none().then(|| Progress::new("granclust run", "t", total));
        ProgressObserver { interval, next: 0, show, report, started: Instant::now(), collisions_at_start: None }
    }
}

impl Observer<Error> for ProgressObserver {
    fn name(&self) -> &'static str {
        "progress"
    }

    fn next_time(&self) -> f64 {
        self.next as f64 * self.interval
    }

    fn observe(&mut self, e: &Engine) -> Result<Control> {
        let t = e.now();
        self.next += 1;
        if let Some(r) = &self.report {
            r(t);
        }
        if let Some(pb) = &self.show {
            let c = e.counts().pair_collisions;
            let c0 = *self.collisions_at_start.get_or_insert(c);
            let wall = self.started.elapsed().as_secs_f64().max(1e-9);
            pb.set(t, || format!("{c} collisions, {:.2e} collisions/s", (c - c0) as f64 / wall));
        }
        Ok(Control::Continue)
    }

    fn save(&mut self) -> Result<Vec<u8>> {
        Ok(self.next.to_le_bytes().to_vec())
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let [next] = words::<1>(bytes, "progress")?;
        self.next = next;
        Ok(())
    }
}

impl RunObserver for ProgressObserver {
    fn finish(&mut self, _e: &Engine, _summary: &mut Summary) -> Result<()> {
        if let Some(pb) = &self.show {
            pb.finish();
        }
        Ok(())
    }
}

/// Asks for a checkpoint every `interval` wall-clock seconds (0: never by time), and for a
/// checkpoint and a stop when SIGINT/SIGTERM arrived or the requested stop time is reached;
/// looked at on the time-series schedule, so checkpoints fall between two whole rows.
pub struct CheckpointTrigger {
    series_interval: f64,
    next: u64,
    interval: f64,
    stop_at: Option<f64>,
    last: Instant,
}

impl CheckpointTrigger {
    /// A trigger on the schedule of a time series every `series_interval`.
    pub fn new(series_interval: f64, interval: f64, stop_at: Option<f64>) -> CheckpointTrigger {
        crate::interrupt::install();
        CheckpointTrigger { series_interval, next: 0, interval, stop_at, last: Instant::now() }
    }
}

impl Observer<Error> for CheckpointTrigger {
    fn name(&self) -> &'static str {
        "checkpoint"
    }

    fn next_time(&self) -> f64 {
        self.next as f64 * self.series_interval
    }

    fn observe(&mut self, e: &Engine) -> Result<Control> {
        self.next += 1;
        let stop = crate::interrupt::requested() || self.stop_at.is_some_and(|s| e.now() >= s);
        if stop {
            return Ok(Control::Stop);
        }
        if self.interval > 0.0 && self.last.elapsed().as_secs_f64() >= self.interval {
            self.last = Instant::now();
            return Ok(Control::Checkpoint);
        }
        Ok(Control::Continue)
    }

    fn save(&mut self) -> Result<Vec<u8>> {
        Ok(self.next.to_le_bytes().to_vec())
    }

    fn restore(&mut self, bytes: &[u8]) -> Result<()> {
        let [next] = words::<1>(bytes, "checkpoint")?;
        self.next = next;
        self.last = Instant::now();
        Ok(())
    }
}

impl RunObserver for CheckpointTrigger {}

#[cfg(test)]
mod tests {
    use super::budget_violation;

    #[test]
    fn a_budget_violation_names_its_drift_per_collision() {
        let m = budget_violation(1.0094e-9, 2_349_550_939);
        assert!(
            m.starts_with(
                "energy budget residual 1.0094e-9 > 1e-9 after 2349550939 collisions (4.3e-19 per collision)"
            ),
            "{m}"
        );
        assert!(m.contains("larger collisions.tc"), "{m}");
        assert!(budget_violation(2e-9, 0).contains("after 0 collisions;"));
    }
}
