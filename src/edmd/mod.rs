//! The event-driven engine for hard disks: particles, events, calendar, cells, collision
//! and wall rules, the event loop, initial placement and construction from a scene.

pub mod cells;
pub mod collide;
pub mod engine;
pub mod event;
pub mod placement;
pub mod queue;
pub mod wall;

pub use engine::{CheckReport, Engine, EngineConfig, Particle};
pub use event::{EventCounts, Executed};
pub use queue::{Calendar, EventQueue, QuadTree, ReferenceQueue, TournamentTree};

use crate::error::EngineError;
use crate::scene::{Container, Placement, Scene};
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

/// Initial positions and velocities for a scene (not from a file), drawn from `rng`.
/// Velocities are Maxwellian at the scene's temperature; in the periodic box the total
/// momentum is removed.
pub fn initial_state(scene: &Scene, rng: &mut RunRng) -> Result<State, EngineError> {
    let n = scene.particles.n;
    let d = scene.particles.diameter;
    let dense = scene.area_fraction() >= placement::RANDOM_BELOW;
    let x = match &scene.particles.placement {
        Placement::Random => placement::random(&scene.container, n, d, rng)?,
        Placement::Lattice => placement::lattice(&scene.container, n, d, rng)?,
        Placement::Auto if dense => placement::lattice(&scene.container, n, d, rng)?,
        Placement::Auto => placement::random(&scene.container, n, d, rng)
            .or_else(|_| placement::lattice(&scene.container, n, d, rng))?,
        Placement::File(p) => {
            return Err(EngineError::Placement(format!(
                "{} must be loaded with crate::io::snapshot::read_state",
                p.display()
            )));
        }
    };
    let s = (scene.particles.temperature / scene.particles.mass).sqrt();
    let normal = Normal::new(0.0, s).expect("validated temperature and mass are positive and finite");
    let mut v: Vec<[f64; 2]> = (0..n).map(|_| [normal.sample(rng), normal.sample(rng)]).collect();
    if matches!(scene.container, Container::Periodic { .. }) && n > 1 {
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
    Ok((x, v))
}

/// The run's RNG: one stream seeded from the scene's seed.
pub fn rng_for(scene: &Scene) -> RunRng {
    RunRng::from_seed(scene.run.seed)
}

/// Builds the engine for a scene from given initial state.
pub fn build<Q: EventQueue>(
    scene: &Scene,
    x: &[[f64; 2]],
    v: &[[f64; 2]],
    rng: RunRng,
) -> Result<Engine<Q>, EngineError> {
    Engine::new(&EngineConfig::from_scene(scene), x, v, rng)
}

/// Builds the engine for a scene with freshly placed particles.
pub fn build_fresh<Q: EventQueue>(scene: &Scene) -> Result<Engine<Q>, EngineError> {
    let mut rng = rng_for(scene);
    let (x, v) = initial_state(scene, &mut rng)?;
    build(scene, &x, &v, rng)
}

/// The state a scene starts from, and the RNG positioned after drawing it: freshly placed
/// disks, or the saved state `particles.state` names (`final_state.bin`, `collapse_state.bin`),
/// which must hold the scene's N disks in the scene's container. The one place that loads a
/// state file for a scene (native runs and LAMMPS decks).
pub fn starting_state(scene: &Scene) -> Result<(State, RunRng), EngineError> {
    let mut rng = rng_for(scene);
    let Placement::File(path) = &scene.particles.placement else {
        let s = initial_state(scene, &mut rng)?;
        return Ok((s, rng));
    };
    let key = format!("scene key `particles.state` = {:?}", path.display().to_string());
    let (h, f) = crate::io::snapshot::read_state(path).map_err(|e| EngineError::Placement(format!("{key}: {e}")))?;
    let (periodic, size) = match scene.container {
        Container::Circle { radius } => (false, radius),
        Container::Periodic { side } => (true, side),
    };
    if h.n != scene.particles.n as u64 {
        return Err(EngineError::Placement(format!(
            "{key}: holds {} disks but particles.n = {}",
            h.n, scene.particles.n
        )));
    }
    if h.periodic != periodic || h.size != size || h.diameter != scene.particles.diameter {
        return Err(EngineError::Placement(format!(
            "{key}: saved for another container or diameter (periodic {}, size {}, d {}) than the scene's \
             (periodic {periodic}, size {size}, d {})",
            h.periodic, h.size, h.diameter, scene.particles.diameter
        )));
    }
    Ok(((f.x, f.v), rng))
}

/// Builds the engine a scene starts from (see [`starting_state`]).
pub fn from_scene<Q: EventQueue>(scene: &Scene) -> Result<Engine<Q>, EngineError> {
    let ((x, v), rng) = starting_state(scene)?;
    build(scene, &x, &v, rng)
}
