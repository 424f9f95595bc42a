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
pub use queue::{EventQueue, ReferenceQueue, TournamentTree};

use crate::error::EngineError;
use crate::scene::{Container, Placement, Scene};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Positions and velocities of all disks.
pub type State = (Vec<[f64; 2]>, Vec<[f64; 2]>);

/// Initial positions and velocities for a scene (not from a file), drawn from `rng`.
/// Velocities are Maxwellian at the scene's temperature; in the periodic box the total
/// momentum is removed.
pub fn initial_state(scene: &Scene, rng: &mut ChaCha8Rng) -> Result<State, EngineError> {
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

/// The run's RNG: one ChaCha8 stream seeded from the scene's seed.
pub fn rng_for(scene: &Scene) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(scene.run.seed)
}

/// Builds the engine for a scene from given initial state.
pub fn build<Q: EventQueue>(
    scene: &Scene,
    x: &[[f64; 2]],
    v: &[[f64; 2]],
    rng: ChaCha8Rng,
) -> Result<Engine<Q>, EngineError> {
    Engine::new(&EngineConfig::from_scene(scene), x, v, rng)
}

/// Builds the engine for a scene with freshly placed particles.
pub fn build_fresh<Q: EventQueue>(scene: &Scene) -> Result<Engine<Q>, EngineError> {
    let mut rng = rng_for(scene);
    let (x, v) = initial_state(scene, &mut rng)?;
    build(scene, &x, &v, rng)
}
