//! LAMMPS decks from a scene: the input script (from the template in lammps_inputs/) and a
//! data file holding the same initial state as the native engine. Only what the scene
//! requires goes in: no wall in a periodic box, no thermostat without a thermal wall.

use super::params::{Contact, contact};
use crate::edmd;
use crate::error::EngineError;
use crate::scene::{Container, LammpsWall, RunControl, Scene, Wall};
use std::fmt::Write;

/// The template, embedded so that a deck can be written anywhere.
pub const TEMPLATE: &str = include_str!("../../../../lammps_inputs/in.granclust");

/// A generated deck.
#[derive(Debug, Clone)]
pub struct Deck {
    /// The input script.
    pub input: String,
    /// The data file.
    pub data: String,
    /// Contact parameters used.
    pub contact: Contact,
    /// Time step.
    pub dt: f64,
    /// Steps between time-series rows.
    pub series_every: u64,
    /// Steps between snapshots.
    pub snapshot_every: u64,
    /// Warm-up steps.
    pub warmup_steps: u64,
    /// Production steps.
    pub production_steps: u64,
    /// Steps between restart files (0: a restart only when granclust asks the run to stop).
    pub checkpoint_every: u64,
    /// Whether the deck has a thermostat (layer or exact wall).
    pub thermostat: bool,
    /// Whether the thermal wall is the exact one (fix python/invoke).
    pub exact_wall: bool,
    /// The thermal wall's temperature T0 (the particles' initial temperature without one).
    pub wall_temperature: f64,
    /// Plain-language warnings about the mapping's accuracy (soft disks, coarse steps).
    pub warnings: Vec<String>,
}

/// Steps between thermo lines, which are the run's progress on stderr (and its overlap
/// samples): every 100 series rows, but at least about 100 lines per run, so that a short run
/// shows progress before it ends (a 100-time-unit run showed 0 % until it finished).
pub fn thermo_every(series_every: u64, total_steps: u64) -> u64 {
    let rows = total_steps / series_every.max(1);
    series_every.max(1) * (rows / 100).clamp(1, 100)
}

/// Most time steps a deck may ask for: beyond this a run takes days (LAMMPS does about 10⁷
/// disk-steps per second on one core).
pub const MAX_STEPS: u64 = 1_000_000_000;

/// Departing velocities the exact wall samples per rank (`wall_departures.granclust.txt`).
pub const DEPARTURE_CAP: usize = 200_000;

/// Which part of a run a deck runs: segment 0 starts from the data file, segment k ≥ 1
/// continues an interrupted run from the restart file LAMMPS wrote at `restart_step`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// 0 for a fresh run, then 1, 2, … for each continuation.
    pub index: u32,
    /// The restart file's step (0 for a fresh run).
    pub restart_step: u64,
    /// Simulated time between restart files: `None` for the default (a twentieth of the run),
    /// 0 for none but the one written on a stop.
    pub checkpoint_interval: Option<f64>,
}

impl Segment {
    /// A fresh run with the default checkpoints.
    pub const FRESH: Segment = Segment { index: 0, restart_step: 0, checkpoint_interval: None };

    /// `base.granclust.txt` for segment 0, `base.granclust.K.txt` for segment K: LAMMPS's
    /// own output files (series, dump) of this segment.
    pub fn file(&self, base: &str) -> String {
        match self.index {
            0 => format!("{base}.granclust.txt"),
            k => format!("{base}.granclust.{k}.txt"),
        }
    }

    /// The input script of this segment (`in.granclust`, then `in.granclust.K`).
    pub fn input(&self) -> String {
        match self.index {
            0 => "in.granclust".into(),
            k => format!("in.granclust.{k}"),
        }
    }

    /// LAMMPS's log of this segment (`log.lammps`, then `log.K.lammps`).
    pub fn log(&self) -> String {
        match self.index {
            0 => "log.lammps".into(),
            k => format!("log.{k}.lammps"),
        }
    }
}

/// Failure to make a deck.
#[derive(Debug, thiserror::Error)]
pub enum DeckError {
    /// The scene asks for something the deck cannot express.
    #[error("{0}")]
    Unsupported(String),
    /// The initial placement failed.
    #[error(transparent)]
    Placement(#[from] EngineError),
}

/// Expands `@KEY@` placeholders and keeps `#@IF flag` … `#@END` blocks only when `flag` is set.
pub fn expand(template: &str, vars: &[(&str, String)], flags: &[&str]) -> String {
    let mut out = String::new();
    let mut keep = true;
    for line in template.lines() {
        if let Some(flag) = line.strip_prefix("#@IF ") {
            keep = flags.contains(&flag.trim());
            continue;
        }
        if line.trim() == "#@END" {
            keep = true;
            continue;
        }
        if keep {
            let mut l = line.to_string();
            for (k, v) in vars {
                l = l.replace(&format!("@{k}@"), v);
            }
            out.push_str(&l);
            out.push('\n');
        }
    }
    out
}

/// Where the deck's wall and thermostat come from: the circle's radius, the thermal wall's T0,
/// and whether the exact wall (fix python/invoke) stands in for it.
struct Walls {
    radius: Option<f64>,
    thermal: Option<f64>,
    exact: bool,
}

/// Refuses what a deck cannot express; says which wall the deck has.
fn check(scene: &Scene) -> Result<Walls, DeckError> {
    let p = &scene.particles;
    if p.diameter != 1.0 || p.mass != 1.0 {
        return Err(DeckError::Unsupported(format!(
            "scene keys `particles.diameter` = {}, `particles.mass` = {}: LAMMPS decks are written in units d = m = 1",
            p.diameter, p.mass
        )));
    }
    if scene.collisions.tc.is_some() {
        return Err(DeckError::Unsupported(
            "scene key `collisions.tc`: the TC model has no soft-disk counterpart (soft disks cannot collapse); remove it for a LAMMPS deck".into(),
        ));
    }
    let (radius, thermal) = match (scene.container, scene.wall) {
        (Container::Circle { radius }, Some(Wall::Thermal { temperature })) => (Some(radius), Some(temperature)),
        (Container::Circle { radius }, _) => (Some(radius), None),
        (Container::Periodic { .. }, _) => (None, None),
    };
    let exact = thermal.is_some() && scene.lammps.wall == LammpsWall::Exact;
    if let (Some(r), Some(_), false) = (radius, thermal, exact)
        && scene.lammps.layer_width >= r - p.diameter
    {
        return Err(DeckError::Unsupported(format!(
            "scene key `lammps.layer_width` = {}: the thermostat layer must be thinner than container.radius - particles.diameter = {}",
            scene.lammps.layer_width,
            r - p.diameter
        )));
    }
    Ok(Walls { radius, thermal, exact })
}

/// Integral steps per series row and per snapshot (dt shrinks slightly below t_c/n_c), and the
/// run's length in steps, refused above [`MAX_STEPS`].
struct Timing {
    dt: f64,
    series_every: u64,
    snapshot_every: u64,
    warmup_steps: u64,
    production_steps: u64,
    checkpoint_every: u64,
}

/// The time step a run takes from the contact's `contact_dt` (shrunk slightly, to a whole number
/// of steps per series row), with its steps per series row.
fn run_dt(rc: &RunControl, contact_dt: f64) -> (f64, u64) {
    let series_every = (rc.series_interval / contact_dt).ceil().max(1.0) as u64;
    (rc.series_interval / series_every as f64, series_every)
}

/// The time step of a run at the contact's `contact_dt` and the steps of its warm-up and of its
/// production, as its deck counts them (a deck is refused above [`MAX_STEPS`] of both together).
pub fn run_steps(rc: &RunControl, contact_dt: f64) -> (f64, u64, u64) {
    let (dt, _) = run_dt(rc, contact_dt);
    (dt, (rc.warmup / dt).round() as u64, (rc.production / dt).round() as u64)
}

fn timing(scene: &Scene, c: &Contact, seg: &Segment) -> Result<Timing, DeckError> {
    let rc = &scene.run;
    // Integral steps per series row and per snapshot: dt shrinks slightly below t_c/n_c.
    let (dt, series_every) = run_dt(rc, c.dt);
    let snapshot_every = ((rc.snapshot_interval / dt).round() as u64).max(1);
    let (_, warmup_steps, production_steps) = run_steps(rc, c.dt);
    if warmup_steps.saturating_add(production_steps) > MAX_STEPS {
        return Err(DeckError::Unsupported(format!(
            "scene keys `lammps.kn` = {}, `lammps.steps_per_contact` = {}, `run.warmup` + `run.production` = {}: \
             dt = {dt:.3e} needs {} steps, more than the {MAX_STEPS} allowed; lower lammps.kn or shorten the run",
            scene.lammps.kn,
            scene.lammps.steps_per_contact,
            rc.warmup + rc.production,
            warmup_steps.saturating_add(production_steps)
        )));
    }
    // Restart files at whole series rows (a row is written before the restart file of its
    // step, so the row after it proves the file complete): the interval asked for, or a
    // twentieth of the run, rounded to rows.
    let total = warmup_steps + production_steps;
    let checkpoint_every = match seg.checkpoint_interval {
        Some(t) if !(t.is_finite() && t >= 0.0) => {
            return Err(DeckError::Unsupported(format!(
                "--checkpoint-interval = {t}: allowed: simulated time units ≥ 0 (0 = a restart only on a stop)"
            )));
        }
        Some(0.0) => 0,
        Some(t) => ((t / dt / series_every as f64).round() as u64).max(1) * series_every,
        None => (total / 20 / series_every).max(1) * series_every,
    };
    Ok(Timing { dt, series_every, snapshot_every, warmup_steps, production_steps, checkpoint_every })
}

/// Warnings about soft or coarse contacts.
fn warnings(scene: &Scene, c: &Contact) -> Vec<String> {
    let mut warnings = vec![];
    if c.typical_overlap > 0.03 {
        warnings.push(format!(
            "lammps.kn = {}: typical overlaps of {:.1} % of d (1.33 √(T/kn)); soft disks this soft shift the \
             dense profile (see granclust tradeoff); kn ≥ 1e4 keeps them at 1.3 % or less",
            scene.lammps.kn,
            100.0 * c.typical_overlap
        ));
    }
    if scene.lammps.steps_per_contact < 20.0 {
        warnings.push(format!(
            "lammps.steps_per_contact = {}: a coarse contact (velocity Verlet is stable up to dt = t_c·2/π, \
             but the restitution error grows as dt²); 50 is the tested default",
            scene.lammps.steps_per_contact
        ));
    }
    warnings
}

/// The deck's one-line description of the scene.
fn describe(scene: &Scene, exact: bool) -> String {
    let (p, rc) = (&scene.particles, &scene.run);
    format!(
        "N = {}, {}, restitution {}, {}, seed {}",
        p.n,
        match scene.container {
            Container::Circle { radius } => format!("circle R = {radius}"),
            Container::Periodic { side } => format!("periodic L = {side}"),
        },
        scene.collisions.restitution,
        match scene.wall {
            Some(Wall::Thermal { temperature }) if exact => {
                format!("thermal wall T0 = {temperature} (velocities re-drawn at R - d/2 by fix python/invoke)")
            }
            Some(Wall::Thermal { temperature }) => {
                format!("thermal wall T0 = {temperature} (as a thermostatted layer)")
            }
            Some(Wall::Elastic) => "elastic wall".into(),
            None => "no wall".into(),
        },
        rc.seed
    )
}

/// The template's placeholders.
fn template_vars(
    scene: &Scene,
    w: &Walls,
    c: &Contact,
    t: &Timing,
    seg: &Segment,
    summary: String,
) -> Vec<(&'static str, String)> {
    let (p, rc) = (&scene.particles, &scene.run);
    let (radius, thermal, exact, dt) = (w.radius, w.thermal, w.exact, t.dt);
    let (series_every, snapshot_every, warmup_steps, production_steps) =
        (t.series_every, t.snapshot_every, t.warmup_steps, t.production_steps);
    let t_ref = thermal.unwrap_or(p.temperature);
    let g = |x: f64| format!("{x}");
    vec![
        ("SCENE", summary),
        ("KN", g(c.kn)),
        ("GAMMA_N", g(c.gamma_n)),
        ("EPS", g(scene.collisions.restitution)),
        ("TC", g(c.contact_time)),
        ("NC", g(scene.lammps.steps_per_contact)),
        ("DT", g(dt)),
        ("OVERLAP", format!("{:.4}", c.typical_overlap)),
        ("BOUNDARY", if radius.is_some() { "f f p".into() } else { "p p p".into() }),
        ("MASS", g(p.mass)),
        ("RADIUS", g(radius.unwrap_or(0.0))),
        ("LAYER_WIDTH", g(scene.lammps.layer_width)),
        ("LAYER_INNER", g(radius.unwrap_or(0.0) - scene.lammps.layer_width)),
        ("LAYER_DAMPING", g(scene.lammps.layer_damping)),
        ("T0", g(t_ref)),
        // Each segment draws new noise: the same seed again would replay the noise the
        // interrupted segment already used, correlating the two.
        ("LANGEVIN_SEED", ((rc.seed + 7919 * seg.index as u64) % 900_000_000 + 1).to_string()),
        (
            "WALL_SEED",
            match seg.index {
                0 => format!("{}, rank", rc.seed % 900_000_000 + 1),
                k => format!("{}, rank, {k}", rc.seed % 900_000_000 + 1),
            },
        ),
        ("SEGMENT", seg.index.to_string()),
        ("RESTART_STEP", seg.restart_step.to_string()),
        ("CHECKPOINT_EVERY", t.checkpoint_every.to_string()),
        ("SERIES_FILE", seg.file("series")),
        ("DUMP_FILE", seg.file("dump")),
        ("WALL_FILE", seg.file("wall")),
        ("DEPARTURES_FILE", seg.file("wall_departures")),
        ("DEPARTURE_CAP", DEPARTURE_CAP.to_string()),
        ("TOTAL_STEPS", (warmup_steps + production_steps).to_string()),
        ("SERIES_EVERY", series_every.to_string()),
        ("SERIES_INTERVAL", g(rc.series_interval)),
        (
            "THERMO_ENERGY",
            if exact {
                "v_wall_energy".into()
            } else if thermal.is_some() {
                "f_thermostat".into()
            } else {
                String::new()
            },
        ),
        ("WALL_RADIUS", g(radius.unwrap_or(0.0) - 0.5 * p.diameter)),
        // Python is called every k steps with k·dt·(3 thermal speeds) ≤ 0.01 d.
        (
            "WALL_EVERY",
            ((0.01 * p.diameter / (3.0 * (t_ref / p.mass).sqrt() * dt)).floor().max(1.0) as u64).to_string(),
        ),
        ("T_OVER_M", g(t_ref / p.mass)),
        ("THERMO_EVERY", thermo_every(series_every, warmup_steps + production_steps).to_string()),
        ("WARMUP", g(rc.warmup)),
        ("WARMUP_STEPS", warmup_steps.to_string()),
        ("PRODUCTION", g(rc.production)),
        ("SNAPSHOT_INTERVAL", g(rc.snapshot_interval)),
        ("SNAPSHOT_EVERY", snapshot_every.to_string()),
        ("PRODUCTION_STEPS", production_steps.to_string()),
    ]
}

/// The data file: positions and velocities of the state the scene starts from.
fn data_file(scene: &Scene, x: &[[f64; 2]], v: &[[f64; 2]], summary: &str) -> String {
    let p = &scene.particles;
    let (lo, hi) = match scene.container {
        Container::Circle { radius } => (-radius - p.diameter, radius + p.diameter),
        Container::Periodic { side } => (0.0, side),
    };
    let mut data = format!(
        "LAMMPS data file written by granclust: the native engine's initial state ({})\n\n{} atoms\n1 atom types\n\n{lo} {hi} xlo xhi\n{lo} {hi} ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n",
        summary, p.n
    );
    for (i, q) in x.iter().enumerate() {
        let _ = writeln!(data, "{} 1 {} 1.0 {:.17e} {:.17e} 0.0", i + 1, p.diameter, q[0], q[1]);
    }
    data.push_str("\nVelocities\n\n");
    for (i, u) in v.iter().enumerate() {
        let _ = writeln!(data, "{} {:.17e} {:.17e} 0.0 0.0 0.0 0.0", i + 1, u[0], u[1]);
    }
    data
}

/// Builds the deck for a scene: a fresh run with the default checkpoints.
pub fn build(scene: &Scene) -> Result<Deck, DeckError> {
    build_segment(scene, &Segment::FRESH)
}

/// Builds the deck of one segment of a run (see [`Segment`]).
pub fn build_segment(scene: &Scene, seg: &Segment) -> Result<Deck, DeckError> {
    let w = check(scene)?;
    let p = &scene.particles;
    let t_ref = w.thermal.unwrap_or(p.temperature);
    let c = contact(
        scene.lammps.kn,
        scene.collisions.restitution,
        p.mass,
        p.diameter,
        t_ref,
        scene.lammps.steps_per_contact,
    );
    let t = timing(scene, &c, seg)?;
    let warnings = warnings(scene, &c);
    let (radius, thermal, exact) = (w.radius, w.thermal, w.exact);
    let mut flags = vec![];
    if radius.is_some() && !exact {
        flags.push("elastic_wall");
    }
    if thermal.is_some() {
        flags.push(if exact { "exact" } else { "layer" });
    }
    flags.push(if seg.index == 0 { "fresh" } else { "resume" });
    if seg.restart_step < t.warmup_steps || seg.index == 0 {
        flags.push("warmup");
    }
    if t.checkpoint_every > 0 {
        flags.push("checkpoints");
    }
    let summary = describe(scene, exact);
    let input = expand(TEMPLATE, &template_vars(scene, &w, &c, &t, seg, summary.clone()), &flags);
    // The native engine's initial state, or the saved state the scene names (e.g. a native
    // run's final_state.bin, so both codes start from the same steady cluster).
    let ((x, v), _) = edmd::starting_state(scene)?;
    let data = data_file(scene, &x, &v, &summary);
    Ok(Deck {
        input,
        data,
        contact: c,
        dt: t.dt,
        series_every: t.series_every,
        snapshot_every: t.snapshot_every,
        warmup_steps: t.warmup_steps,
        production_steps: t.production_steps,
        checkpoint_every: t.checkpoint_every,
        thermostat: thermal.is_some(),
        exact_wall: exact,
        wall_temperature: thermal.unwrap_or(scene.particles.temperature),
        warnings,
    })
}
