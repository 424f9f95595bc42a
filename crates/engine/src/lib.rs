//! granclust-engine: event-driven molecular dynamics of inelastic hard disks (particles,
//! events, calendar, cells and neighbour lists, collision and wall rules, the event loop,
//! initial placement, observers on a schedule, checkpoints), with no knowledge of scene files,
//! run directories or the harness around it.

pub mod bytes;
pub mod cells;
pub mod collide;
mod container;
pub mod engine;
mod error;
pub mod event;
pub mod observer;
pub mod placement;
pub mod queue;
pub mod wall;

pub use container::Container;
pub use error::EngineError;
pub use observer::{Control, Observer, Schedule};

pub use engine::{CheckReport, Engine, EngineConfig, LoopIsa, Particle};
pub use event::{EventCounts, Executed};
pub use queue::{BucketCalendar, Calendar, EventQueue, QuadTree, ReferenceQueue, TournamentTree};

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Positions and velocities of all disks (one type for engine states, snapshots and the
/// analysis's frames).
pub type State = (Vec<[f64; 2]>, Vec<[f64; 2]>);

/// A run's one random stream, seeded from `run.seed`: the placement, the initial velocities
/// and the thermal wall's draws come from it, in that order, so the same seed gives the same
/// trajectory. (ChaCha8 inside: its stream is fixed across versions and its position can be
/// saved and restored exactly.)
pub struct RunRng(pub(crate) ChaCha8Rng);

impl RunRng {
    /// The stream of seed `seed`, at its start.
    pub fn from_seed(seed: u64) -> RunRng {
        RunRng(ChaCha8Rng::seed_from_u64(seed))
    }
}

impl RngCore for RunRng {
    fn next_u32(&mut self) -> u32 {
        self.0.next_u32()
    }
    fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    fn fill_bytes(&mut self, dest: &mut [u8]) {
        self.0.fill_bytes(dest)
    }
    fn try_fill_bytes(&mut self, dest: &mut [u8]) -> Result<(), rand::Error> {
        self.0.try_fill_bytes(dest)
    }
}

/// Maxwellian velocities of `n` disks at temperature/mass `t_over_m`, drawn from `rng` (two
/// normal draws per disk, x then y); in the periodic box (`remove_drift`) the mean velocity is
/// subtracted so the total momentum is zero.
pub fn maxwellian_velocities(n: usize, t_over_m: f64, remove_drift: bool, rng: &mut RunRng) -> Vec<[f64; 2]> {
    let normal = Normal::new(0.0, t_over_m.sqrt()).expect("a positive, finite temperature over mass");
    let mut v: Vec<[f64; 2]> = (0..n).map(|_| [normal.sample(rng), normal.sample(rng)]).collect();
    if remove_drift && n > 1 {
        let mut mean = [0.0, 0.0];
        for vi in &v {
            mean[0] += vi[0] / n as f64;
            mean[1] += vi[1] / n as f64;
        }
        for vi in &mut v {
            vi[0] -= mean[0];
            vi[1] -= mean[1];
        }
    }
    v
}

/// The README's example, compiled and run as a doctest so it cannot rot.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
