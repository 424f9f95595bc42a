//! The scene file: typed structs, validation, defaults and the embedded default scene.
//! This is the only module that knows TOML.

mod reader;
mod sections;

use crate::error::SceneError;
use reader::{apply_override, check_sections, drop_inapplicable};
use sections::{read_collisions, read_container, read_engine, read_lammps, read_particles, read_run, read_wall};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use toml::Table;

/// The embedded default scene (the study's seed system at a modest N).
pub const DEFAULT_SCENE: &str = include_str!("default.toml");

/// The embedded scene of `granclust tradeoff`'s LAMMPS studies (N = 150, R = 20, ε = 0.95).
pub const TRADEOFF_SCENE: &str = include_str!("tradeoff.toml");

/// Every section of a scene file and the keys it may hold (the reference,
/// docs/reference/scene.md, documents each; a test holds it to this list).
pub const KEYS: [(&str, &[&str]); 7] = [
    ("container", &["kind", "radius", "side"]),
    ("particles", &["n", "diameter", "mass", "temperature", "placement", "state"]),
    ("collisions", &["restitution", "tc"]),
    ("wall", &["kind", "temperature"]),
    ("run", &["seed", "warmup", "production", "snapshot_interval", "series_interval", "snapshots"]),
    ("engine", &["cell_size", "check_interval", "collapse_window", "collapse_min_advance", "neighbours", "shell"]),
    ("lammps", &["kn", "steps_per_contact", "wall", "layer_width", "layer_damping"]),
];

/// The keys section `section` may hold.
fn keys(section: &str) -> &'static [&'static str] {
    KEYS.iter().find(|(s, _)| *s == section).map_or(&[], |(_, k)| k)
}

/// Everything a run needs, validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// The container.
    pub container: Container,
    /// The disks.
    pub particles: Particles,
    /// The collision rule.
    pub collisions: Collisions,
    /// The wall (circle only).
    pub wall: Option<Wall>,
    /// Run control.
    pub run: RunControl,
    /// Engine tuning.
    pub engine: EngineOptions,
    /// How the scene maps onto a LAMMPS soft-disk deck.
    pub lammps: LammpsOptions,
}

/// How the thermal wall is represented in LAMMPS.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LammpsWall {
    /// A Langevin-thermostatted annulus R − w < r < R inside an elastic wall.
    Layer,
    /// Re-drawn velocities at R − d/2 via fix python/invoke (needs the LAMMPS Python module).
    Exact,
}

/// LAMMPS mapping: stiff Hookean disks standing in for hard ones (docs/physics.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LammpsOptions {
    /// Normal stiffness kn (force per length, units m T0 / d²).
    pub kn: f64,
    /// Time steps per binary contact, n_c: dt = t_c / n_c.
    pub steps_per_contact: f64,
    /// Thermal wall representation.
    pub wall: LammpsWall,
    /// Width w of the thermostatted annulus (layer mode), in d.
    pub layer_width: f64,
    /// Langevin damping time of the layer.
    pub layer_damping: f64,
}

impl LammpsWall {
    /// The value of the scene key `lammps.wall` that selects this wall.
    pub fn key(self) -> &'static str {
        match self {
            LammpsWall::Layer => "layer",
            LammpsWall::Exact => "exact",
        }
    }
}

impl LammpsOptions {
    /// The thermal wall as the trade-off's wall study labels it (its `lammps_wall` column):
    /// `exact`, or `layer w=W damping=G`.
    pub fn wall_name(&self) -> String {
        match self.wall {
            LammpsWall::Exact => "exact".into(),
            LammpsWall::Layer => format!("layer w={} damping={}", self.layer_width, self.layer_damping),
        }
    }
}

pub use granclust_engine::Container;

/// How the initial positions are made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Placement {
    /// Random insertion when dilute, lattice when dense.
    Auto,
    /// Random sequential insertion.
    Random,
    /// A random subset of a triangular lattice.
    Lattice,
    /// Loaded from a saved state file.
    File(PathBuf),
}

/// The disks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    /// N.
    pub n: usize,
    /// d.
    pub diameter: f64,
    /// m.
    pub mass: f64,
    /// Initial temperature (Maxwellian velocities).
    pub temperature: f64,
    /// Placement rule.
    pub placement: Placement,
}

/// The collision rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Collisions {
    /// Constant normal restitution ε in (0, 1].
    pub restitution: f64,
    /// TC model duration t_c (Luding & McNamara 1998); None = off.
    pub tc: Option<f64>,
}

/// The circular wall.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Wall {
    /// Re-draws the velocity of a disk that hits it from the flux-weighted Maxwellian at T0.
    Thermal {
        /// T0.
        temperature: f64,
    },
    /// Specular elastic reflection.
    Elastic,
}

/// Run control.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunControl {
    /// RNG seed.
    pub seed: u64,
    /// Warm-up time (not sampled by snapshots).
    pub warmup: f64,
    /// Production time.
    pub production: f64,
    /// Snapshot interval during production.
    pub snapshot_interval: f64,
    /// Time-series interval over the whole run.
    pub series_interval: f64,
    /// Whether to write snapshots.
    pub snapshots: bool,
}

/// Engine tuning knobs (defaults are measured choices).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EngineOptions {
    /// Minimum cell width in units of d (≥ 1).
    pub cell_size: f64,
    /// Simulated time between invariant checks (0 = never).
    pub check_interval: f64,
    /// Events per collapse-detection window (0 = automatic).
    pub collapse_window: u64,
    /// Minimum simulated time a window must advance.
    pub collapse_min_advance: f64,
    /// How a disk finds its collision candidates: scans of its 3×3 cells, a Verlet neighbour
    /// list, or (`auto`, the default) whichever the scene's area fraction favours
    /// ([`Scene::neighbours`]; measured in docs/validation/performance.md).
    #[serde(default)]
    pub neighbours: Neighbours,
    /// Shell half-width δ of the neighbour lists, in d: a disk rebuilds its list after moving
    /// δ from where it was last built. The default 0.35 keeps the list's reach d + 2δ = 1.7 d
    /// inside the second neighbour shell of the triangular lattice even at close packing
    /// (√3 d ≈ 1.73 d), so a dense disk lists its ~6 touching neighbours and few more; the
    /// measurements that chose it are in docs/validation/performance.md.
    #[serde(default = "default_shell")]
    pub shell: f64,
}

/// The area fraction from which `engine.neighbours = "auto"` takes Verlet lists: measured
/// between φ = 0.5 (cells fewer instructions per collision) and φ = 0.7 (lists fewer), in
/// docs/validation/performance.md.
pub const AUTO_LISTS_FROM: f64 = 0.6;

/// The share of a cluster's disks at an area fraction of at least [`AUTO_LISTS_FROM`]
/// ([`Scene::dense_share`]) from which `engine.neighbours = "auto"` takes Verlet lists in a
/// circle with a thermal wall: measured on formed clusters of the seed system (cells faster at
/// N = 2761, share 0.29; even at 4300, 0.48; lists faster from 6000, 0.59), in
/// docs/validation/performance.md.
pub const AUTO_LISTS_DENSE_SHARE: f64 = 0.5;

fn default_shell() -> f64 {
    0.35
}

/// `engine.neighbours`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Neighbours {
    /// Chosen per scene ([`Scene::neighbours`]).
    #[default]
    Auto,
    /// Cell scans with cell-crossing events.
    Cells,
    /// Verlet lists with shell-exit events.
    Lists,
}

/// Where a scene came from: its TOML text and the `key=value` overrides applied to it (what
/// checkpoints and sweep plans store, so a scene can be rebuilt exactly).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneSource {
    /// The TOML text.
    pub text: String,
    /// The overrides, in order.
    pub overrides: Vec<String>,
}

impl SceneSource {
    /// The embedded default scene with overrides.
    pub fn default_with(overrides: &[String]) -> SceneSource {
        SceneSource { text: DEFAULT_SCENE.to_string(), overrides: overrides.to_vec() }
    }

    /// The source of a scene built in Rust: its TOML form, no overrides.
    pub fn of(scene: &Scene) -> SceneSource {
        SceneSource { text: scene.to_toml(), overrides: vec![] }
    }

    /// The scene, validated.
    pub fn parse(&self) -> Result<Scene, SceneError> {
        Scene::parse(&self.text, &self.overrides)
    }
}

impl Scene {
    /// The scene as TOML text in the input format: `Scene::parse(&s.to_toml(), &[])` gives
    /// back `s` for every valid scene.
    pub fn to_toml(&self) -> String {
        use toml::Value;
        let mut root = Table::new();
        let table = |pairs: Vec<(&str, Value)>| -> Value {
            Value::Table(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect())
        };
        let f = Value::Float;
        let int = |x: u64| Value::Integer(i64::try_from(x).unwrap_or(i64::MAX));
        let s = |x: &str| Value::String(x.to_string());
        root.insert(
            "container".into(),
            match self.container {
                Container::Circle { radius } => table(vec![("kind", s("circle")), ("radius", f(radius))]),
                Container::Periodic { side } => table(vec![("kind", s("periodic")), ("side", f(side))]),
            },
        );
        let p = &self.particles;
        let mut particles = vec![
            ("n", int(p.n as u64)),
            ("diameter", f(p.diameter)),
            ("mass", f(p.mass)),
            ("temperature", f(p.temperature)),
        ];
        match &p.placement {
            Placement::Auto => particles.push(("placement", s("auto"))),
            Placement::Random => particles.push(("placement", s("random"))),
            Placement::Lattice => particles.push(("placement", s("lattice"))),
            Placement::File(path) => {
                particles.push(("placement", s("file")));
                particles.push(("state", s(&path.display().to_string())));
            }
        }
        root.insert("particles".into(), table(particles));
        let mut collisions = vec![("restitution", f(self.collisions.restitution))];
        if let Some(tc) = self.collisions.tc {
            collisions.push(("tc", f(tc)));
        }
        root.insert("collisions".into(), table(collisions));
        match self.wall {
            Some(Wall::Thermal { temperature }) => {
                root.insert("wall".into(), table(vec![("kind", s("thermal")), ("temperature", f(temperature))]));
            }
            Some(Wall::Elastic) => {
                root.insert("wall".into(), table(vec![("kind", s("elastic"))]));
            }
            None => {}
        }
        let r = &self.run;
        root.insert(
            "run".into(),
            table(vec![
                ("seed", int(r.seed)),
                ("warmup", f(r.warmup)),
                ("production", f(r.production)),
                ("snapshot_interval", f(r.snapshot_interval)),
                ("series_interval", f(r.series_interval)),
                ("snapshots", Value::Boolean(r.snapshots)),
            ]),
        );
        let e = &self.engine;
        root.insert(
            "engine".into(),
            table(vec![
                ("cell_size", f(e.cell_size)),
                ("check_interval", f(e.check_interval)),
                ("collapse_window", int(e.collapse_window)),
                ("collapse_min_advance", f(e.collapse_min_advance)),
                (
                    "neighbours",
                    s(match e.neighbours {
                        Neighbours::Auto => "auto",
                        Neighbours::Cells => "cells",
                        Neighbours::Lists => "lists",
                    }),
                ),
                ("shell", f(e.shell)),
            ]),
        );
        let l = &self.lammps;
        root.insert(
            "lammps".into(),
            table(vec![
                ("kn", f(l.kn)),
                ("steps_per_contact", f(l.steps_per_contact)),
                ("wall", s(l.wall.key())),
                ("layer_width", f(l.layer_width)),
                ("layer_damping", f(l.layer_damping)),
            ]),
        );
        toml::to_string(&root).unwrap_or_default()
    }

    /// Validates a scene built or changed in Rust with the same rules (and messages) as a scene
    /// file: `let mut s = Scene::default_scene(); s.particles.n = 1716; let s = s.validated()?;`.
    pub fn validated(self) -> Result<Scene, SceneError> {
        if self.run.seed > i64::MAX as u64 || self.engine.collapse_window > i64::MAX as u64 {
            return Err(SceneError::BadValue {
                key: if self.run.seed > i64::MAX as u64 { "run.seed" } else { "engine.collapse_window" }.into(),
                value: self.run.seed.max(self.engine.collapse_window).to_string(),
                allowed: "must be at most 2^63 - 1".into(),
            });
        }
        Scene::parse(&self.to_toml(), &[])
    }

    /// Parses the embedded scene of `granclust tradeoff`'s LAMMPS studies (N = 150, R = 20,
    /// ε = 0.95).
    pub fn tradeoff_scene() -> Scene {
        Scene::parse(TRADEOFF_SCENE, &[]).expect("the embedded trade-off scene is valid")
    }

    /// Parses the embedded default scene.
    pub fn default_scene() -> Scene {
        Scene::parse(DEFAULT_SCENE, &[]).expect("the embedded default scene is valid")
    }

    /// Parses TOML text, applies `key=value` overrides, validates.
    pub fn parse(text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        Scene::parse_noted(text, overrides).map(|(s, _)| s)
    }

    /// Like [`Scene::parse`], also returning a note for every key of the text that an override
    /// made inapplicable and that was therefore dropped (e.g. `wall.temperature` after
    /// `--set wall.kind="elastic"`).
    pub fn parse_noted(text: &str, overrides: &[String]) -> Result<(Scene, Vec<String>), SceneError> {
        let mut root: Table = text.parse::<Table>().map_err(|e| SceneError::Syntax(e.message().replace('\n', " ")))?;
        let mut keys = vec![];
        for o in overrides {
            keys.push(apply_override(&mut root, o)?);
        }
        let notes = drop_inapplicable(&mut root, &keys);
        Ok((Scene::from_table(&root)?, notes))
    }

    fn from_table(root: &Table) -> Result<Scene, SceneError> {
        check_sections(root, &KEYS.map(|(s, _)| s))?;
        let container = read_container(root)?;
        let particles = read_particles(root)?;
        let collisions = read_collisions(root)?;
        let wall = read_wall(root, &container)?;
        let run = read_run(root)?;
        let engine = read_engine(root)?;
        let lammps = read_lammps(root, &particles)?;
        let scene = Scene { container, particles, collisions, wall, run, engine, lammps };
        scene.check_geometry()?;
        Ok(scene)
    }

    /// Checks that the disks and cells fit in the container.
    fn check_geometry(&self) -> Result<(), SceneError> {
        let d = self.particles.diameter;
        // Lengths are bounded so that lattice counts and cell grids stay finite work.
        let (key, size) = match self.container {
            Container::Circle { radius } => ("container.radius", radius),
            Container::Periodic { side } => ("container.side", side),
        };
        if size > 1e6 * d {
            return Err(SceneError::BadValue {
                key: key.into(),
                value: show_f64(size),
                allowed: format!("must be at most 1e6 diameters (particles.diameter = {d})"),
            });
        }
        match self.container {
            Container::Circle { radius } => {
                if radius < d {
                    return Err(SceneError::BadValue {
                        key: "container.radius".into(),
                        value: radius.to_string(),
                        allowed: format!("must be at least one diameter (particles.diameter = {d})"),
                    });
                }
            }
            Container::Periodic { side } => {
                // (`auto` never picks lists for a box too small for them.)
                let lists = self.engine.neighbours == Neighbours::Lists;
                let cell = if lists {
                    self.engine.cell_size.max(1.0 + 2.0 * self.engine.shell)
                } else {
                    self.engine.cell_size
                };
                let min = 3.0 * d * cell * (1.0 + 1e-8);
                // The bound as a person types it, rounded up (a side of exactly 3 cells is
                // a hair short of the margin).
                let shown = (min * 1e4).ceil() / 1e4;
                if side < min && lists {
                    return Err(SceneError::BadValue {
                        key: "container.side".into(),
                        value: side.to_string(),
                        allowed: format!(
                            "with engine.neighbours = \"lists\" must be at least 3 cells of (1 + 2 engine.shell) diameters: >= {shown}; or use engine.neighbours = \"cells\""
                        ),
                    });
                }
                if side < min {
                    return Err(SceneError::BadValue {
                        key: "container.side".into(),
                        value: side.to_string(),
                        allowed: format!(
                            "must be at least 3 cells wide: >= {shown} (3 x engine.cell_size x particles.diameter)"
                        ),
                    });
                }
            }
        }
        let max = granclust_engine::placement::max_disks(&self.container, d);
        if self.particles.n > max {
            return Err(SceneError::BadValue {
                key: "particles.n".into(),
                value: self.particles.n.to_string(),
                allowed: format!("at most {max} disks of diameter {d} fit in this container (triangular packing)"),
            });
        }
        Ok(())
    }

    /// How the engine finds collision candidates for this scene: `engine.neighbours` when it
    /// names a mode; for `auto`, Verlet lists where most collisions are in a dense phase (so
    /// a list is scanned many times per rebuild): in a cluster when the theory's
    /// [`Scene::dense_share`] is at least [`AUTO_LISTS_DENSE_SHARE`], in any other scene from
    /// a mean area fraction of [`AUTO_LISTS_FROM`] on; cell scans otherwise (a gas, and a
    /// small cluster whose gas holds many disks that leave their shells often), and in a
    /// periodic box under 3 list cells wide, which cannot hold lists.
    pub fn neighbours(&self) -> Neighbours {
        match self.engine.neighbours {
            Neighbours::Auto => {
                let fits = match self.container {
                    Container::Periodic { side } => {
                        let cell = self.engine.cell_size.max(1.0 + 2.0 * self.engine.shell);
                        side >= 3.0 * self.particles.diameter * cell * (1.0 + 1e-8)
                    }
                    Container::Circle { .. } => true,
                };
                let dense = match self.dense_share() {
                    Some(share) => share >= AUTO_LISTS_DENSE_SHARE,
                    None => self.area_fraction() >= AUTO_LISTS_FROM,
                };
                if fits && dense { Neighbours::Lists } else { Neighbours::Cells }
            }
            fixed => fixed,
        }
    }

    /// For a cluster (a circle with a thermal wall and ε < 1): the share of the disks the
    /// hydrostatic theory (Grossman, Zhou & Ben-Naim, PRE 55, 4200 (1997) relations; docs/physics.md §3)
    /// puts where the area fraction is at least [`AUTO_LISTS_FROM`], the density from which
    /// lists beat cells in a uniform box. None for any other scene, or where the theory has no
    /// solution (the mean area fraction decides there).
    pub fn dense_share(&self) -> Option<f64> {
        use crate::theory::{constitutive::Grossman, hydrostatic};
        let Container::Circle { radius } = self.container else { return None };
        let thermal = matches!(self.wall, Some(Wall::Thermal { .. }));
        if !thermal || self.collisions.restitution >= 1.0 {
            return None;
        }
        let d = self.particles.diameter;
        let f = crate::theory::mean_density_over_close_packing(self.particles.n, radius, d);
        let c = Grossman::from_system(radius / d, self.collisions.restitution);
        let p = hydrostatic::shoot(&c, f, &hydrostatic::default_grid(400)).ok()?;
        // n/n_c at area fraction φ: n_c = 2/(√3 d²) covers φ_c = π/(2√3) (hexagonal packing).
        let dense_from = AUTO_LISTS_FROM / (std::f64::consts::PI / (2.0 * 3f64.sqrt()));
        let (mut all, mut dense) = (0.0, 0.0);
        for k in 1..p.r.len() {
            // Disks in the ring [r_{k-1}, r_k]: n 2πr dr, by the midpoint rule.
            let n = 0.5 * (p.density[k - 1] + p.density[k]);
            let w = n * 0.5 * (p.r[k - 1] + p.r[k]) * (p.r[k] - p.r[k - 1]);
            all += w;
            if n >= dense_from {
                dense += w;
            }
        }
        (all > 0.0).then(|| dense / all)
    }

    /// Area fraction covered by the disks (for the circle: of the area open to disk centres
    /// plus the d/2 rim, i.e. of πR²).
    pub fn area_fraction(&self) -> f64 {
        let d = self.particles.diameter;
        let a_disks = self.particles.n as f64 * std::f64::consts::PI * d * d / 4.0;
        match self.container {
            Container::Circle { radius } => a_disks / (std::f64::consts::PI * radius * radius),
            Container::Periodic { side } => a_disks / (side * side),
        }
    }
}

/// A number as a person reads it: plain when moderate, scientific when huge or tiny.
fn show_f64(x: f64) -> String {
    if x != 0.0 && !(1e-6..1e15).contains(&x.abs()) { format!("{x:e}") } else { x.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(overrides: &[&str]) -> String {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        Scene::parse(DEFAULT_SCENE, &o).unwrap_err().to_string()
    }

    #[test]
    fn default_scene_is_the_seed_system() {
        let s = Scene::default_scene();
        assert_eq!(s.container, Container::Circle { radius: 100.0 });
        assert_eq!(s.collisions.restitution, 0.888);
        assert_eq!(s.wall, Some(Wall::Thermal { temperature: 1.0 }));
    }

    #[test]
    fn auto_neighbours_in_a_cluster_follow_the_share_of_disks_in_its_dense_core() {
        let at = |sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            Scene::parse(DEFAULT_SCENE, &sets).unwrap()
        };
        // The seed system (R = 100 d, ε = 0.888): the theory's share of disks at φ ≥ 0.6
        // rises with N through the measured crossover (cells faster at 2761, lists from 6000).
        let share = |n: usize| at(&[&format!("particles.n={n}")]).dense_share().unwrap();
        let (s2761, s4300, s6000) = (share(2761), share(4300), share(6000));
        assert!((0.25..0.33).contains(&s2761) && (0.45..0.5).contains(&s4300) && (0.55..0.65).contains(&s6000));
        assert_eq!(at(&["particles.n=2761"]).neighbours(), Neighbours::Cells);
        assert_eq!(at(&["particles.n=6000"]).neighbours(), Neighbours::Lists);
        // Mean area fraction 0.15 at 6000: without the cluster's core the gas rule takes cells.
        assert_eq!(at(&["particles.n=6000", "collisions.restitution=1"]).dense_share(), None);
        assert_eq!(at(&["particles.n=6000", "collisions.restitution=1"]).neighbours(), Neighbours::Cells);
        assert_eq!(at(&["particles.n=6000", "wall.kind=elastic"]).neighbours(), Neighbours::Cells);
        // A fixed mode is kept.
        assert_eq!(at(&["particles.n=6000", "engine.neighbours=cells"]).neighbours(), Neighbours::Cells);
    }

    #[test]
    fn override_sets_a_key() {
        let s = Scene::parse(DEFAULT_SCENE, &["particles.n=2761".into()]).unwrap();
        assert_eq!(s.particles.n, 2761);
    }

    fn periodic_text(n: usize, side: f64, mode: &str) -> String {
        format!(
            "[container]\nkind = \"periodic\"\nside = {side}\n[particles]\nn = {n}\n[collisions]\nrestitution = 1.0\n\
             [run]\nproduction = 1.0\n[engine]\nneighbours = \"{mode}\"\n"
        )
    }

    fn periodic(n: usize, side: f64, mode: &str) -> Scene {
        Scene::parse(&periodic_text(n, side, mode), &[]).unwrap()
    }

    #[test]
    fn auto_neighbours_take_lists_from_the_threshold_area_fraction() {
        // φ = N π/4 / L²: L = 100 holds φ = 0.5 at N = 6366 and φ = 0.7 at N = 8913.
        let gas = periodic(6366, 100.0, "auto");
        let dense = periodic(8913, 100.0, "auto");
        assert!((gas.area_fraction() - 0.5).abs() < 1e-4 && (dense.area_fraction() - 0.7).abs() < 1e-4);
        assert_eq!(Scene::default_scene().engine.neighbours, Neighbours::Auto);
        assert_eq!(gas.neighbours(), Neighbours::Cells);
        assert_eq!(dense.neighbours(), Neighbours::Lists);
        // A fixed mode is kept whatever the density.
        assert_eq!(periodic(8913, 100.0, "cells").neighbours(), Neighbours::Cells);
        assert_eq!(periodic(6366, 100.0, "lists").neighbours(), Neighbours::Lists);
        // The seed system's default scene is a gas in a mostly empty circle: cells.
        assert_eq!(Scene::default_scene().neighbours(), Neighbours::Cells);
        // A dense box under 3 list cells (3 × 1.5 d) wide cannot hold lists: auto takes cells
        // where an explicit "lists" is refused.
        assert_eq!(periodic(14, 4.4, "auto").neighbours(), Neighbours::Cells);
        // A periodic box has no cluster: the mean area fraction decides.
        assert_eq!(periodic(8913, 100.0, "auto").dense_share(), None);
        let refused = Scene::parse(&periodic_text(14, 4.4, "lists"), &[]).unwrap_err().to_string();
        assert!(refused.contains("container.side"), "{refused}");
        // Written back as it was given.
        assert!(Scene::default_scene().to_toml().contains("neighbours = \"auto\""));
    }

    #[test]
    fn bad_values_name_key_value_and_allowed() {
        assert_eq!(err(&["collisions.restitution=0"]), "scene key `collisions.restitution` = 0: must be in (0, 1]");
        assert_eq!(err(&["collisions.restitution=1.5"]), "scene key `collisions.restitution` = 1.5: must be in (0, 1]");
        assert!(err(&["particles.foo=1"]).starts_with("scene key `particles.foo` is unknown"));
        assert!(err(&["particles.n=100000000"]).contains("at most"));
        assert!(err(&["container.radius=nan"]).contains("container.radius"));
        assert!(err(&["run.production=-1"]).contains("run.production"));
        assert!(err(&["collisions.restitution=1", "collisions.tc=1e-3"]).contains("collisions.tc"));
        assert!(
            err(&["container.kind=\"periodic\"", "container.side=20", "container.radius=5"])
                .contains("container.radius")
        );
        assert!(err(&["particles.n=1.5"]).contains("must be an integer"));
    }

    #[test]
    fn scenes_built_in_rust_validate_like_files() {
        let mut s = Scene::default_scene();
        s.particles.n = 1716;
        s.collisions.tc = Some(1e-4);
        s.lammps.wall = LammpsWall::Exact;
        let v = s.clone().validated().unwrap();
        assert_eq!(v, s);
        // The TOML form round-trips for other kinds too.
        for o in [
            vec!["container.kind=periodic", "container.side=60", "particles.n=500"],
            vec!["wall.kind=elastic", "particles.placement=lattice"],
        ] {
            let o: Vec<String> = o.iter().map(|x| x.to_string()).collect();
            let s = Scene::parse(DEFAULT_SCENE, &o).unwrap();
            assert_eq!(Scene::parse(&s.to_toml(), &[]).unwrap(), s);
        }
        // A bad value built in Rust gets the file's message.
        let mut bad = Scene::default_scene();
        bad.collisions.restitution = 1.5;
        assert_eq!(
            bad.validated().unwrap_err().to_string(),
            "scene key `collisions.restitution` = 1.5: must be in (0, 1]"
        );
    }

    #[test]
    fn an_integer_may_be_written_as_an_exact_float() {
        let s = Scene::parse(DEFAULT_SCENE, &["particles.n=1e3".into(), "run.seed=7.0".into()]).unwrap();
        assert_eq!((s.particles.n, s.run.seed), (1000, 7));
    }

    #[test]
    fn switching_a_kind_drops_the_other_kinds_keys_with_a_note() {
        let parse = |o: &[&str]| {
            let o: Vec<String> = o.iter().map(|s| s.to_string()).collect();
            Scene::parse_noted(DEFAULT_SCENE, &o).unwrap()
        };
        let (s, notes) = parse(&["wall.kind=elastic"]);
        assert_eq!(s.wall, Some(Wall::Elastic));
        assert_eq!(notes, ["scene key `wall.temperature` = 1.0 dropped: an elastic wall has no temperature"]);
        let (s, notes) = parse(&["container.kind=periodic", "container.side=60", "particles.n=500"]);
        assert_eq!((s.container, s.wall), (Container::Periodic { side: 60.0 }, None));
        assert_eq!(notes.len(), 2, "{notes:?}");
        assert!(notes[0].contains("container.radius") && notes[1].contains("[wall]"), "{notes:?}");
        // A contradiction typed on the command line is still refused.
        assert!(err(&["wall.kind=elastic", "wall.temperature=2"]).contains("an elastic wall has no temperature"));
        // Without a switch nothing is dropped.
        assert!(parse(&["particles.n=100"]).1.is_empty());
    }
}
