//! The event-driven engine ([`granclust_engine`]) as a scene builds it: the engine's own types
//! re-exported, and the one place that turns a [`Scene`] into an engine configuration, an
//! initial state (placed, or loaded from a state file) and an engine.

pub use granclust_engine::*;

use crate::scene::{Neighbours, Placement, Scene, Wall};
use granclust_engine::wall::WallRule;

/// The engine parts a scene declares.
pub fn config(s: &Scene) -> EngineConfig {
    EngineConfig {
        container: s.container,
        diameter: s.particles.diameter,
        mass: s.particles.mass,
        restitution: s.collisions.restitution,
        tc: s.collisions.tc,
        wall: s.wall.map(|w| match w {
            Wall::Thermal { temperature } => WallRule::Thermal { t_over_m: temperature / s.particles.mass },
            Wall::Elastic => WallRule::Elastic,
        }),
        cell_size: s.engine.cell_size,
        neighbour_shell: (s.neighbours() == Neighbours::Lists).then_some(s.engine.shell),
        collapse_window: s.engine.collapse_window,
        collapse_min_advance: s.engine.collapse_min_advance,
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
                "{} must be loaded with granclust::io::snapshot::read_state",
                p.display()
            )));
        }
    };
    let t_over_m = scene.particles.temperature / scene.particles.mass;
    let periodic = matches!(scene.container, Container::Periodic { .. });
    let v = maxwellian_velocities(n, t_over_m, periodic, rng);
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
    Engine::new(&config(scene), x, v, rng)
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
    let (periodic, size) = scene.container.periodic_and_size();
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
