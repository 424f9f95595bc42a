//! The scene file's sections read and checked, one function per section (`[container]`,
//! `[particles]`, `[collisions]`, `[wall]`, `[run]`, `[engine]`, `[lammps]`): each names the
//! key, the value and what is allowed when it refuses one.

use super::keys;
use super::reader::Section;
use super::{
    Collisions, Container, EngineOptions, LammpsOptions, LammpsWall, Neighbours, Particles, Placement, RunControl,
    Wall, default_shell,
};
use crate::error::SceneError;
use std::path::PathBuf;
use toml::Table;

/// `[container]`: a circle with a radius or a periodic square with a side.
pub(super) fn read_container(root: &Table) -> Result<Container, SceneError> {
    let c = Section::open(root, "container", keys("container"))?;
    let kind = c.choice("kind", &["circle", "periodic"], Some("circle"))?;
    let container = if kind == "circle" {
        if c.raw("side").is_some() {
            return Err(c.bad("side", "only a periodic container has a side; a circle has a radius"));
        }
        Container::Circle { radius: c.positive("radius", None, false)? }
    } else {
        if c.raw("radius").is_some() {
            return Err(c.bad("radius", "only a circle has a radius; a periodic box has a side"));
        }
        Container::Periodic { side: c.positive("side", None, false)? }
    };
    Ok(container)
}

/// `[particles]`: N, d, m, the initial temperature and the placement.
pub(super) fn read_particles(root: &Table) -> Result<Particles, SceneError> {
    let p = Section::open(root, "particles", keys("particles"))?;
    let n = p.u64("n", None, 1)?;
    if n > u32::MAX as u64 / 2 {
        return Err(p.bad("n", format!("must be at most {}", u32::MAX / 2)));
    }
    let diameter = p.positive("diameter", Some(1.0), false)?;
    let mass = p.positive("mass", Some(1.0), false)?;
    let temperature = p.positive("temperature", Some(1.0), false)?;
    let placement = match p.choice("placement", &["auto", "random", "lattice", "file"], Some("auto"))?.as_str() {
        "auto" => Placement::Auto,
        "random" => Placement::Random,
        "lattice" => Placement::Lattice,
        _ => Placement::File(PathBuf::from(p.string_opt("state")?.ok_or_else(|| {
            p.missing("state", "placement = \"file\" needs the path of a saved state (e.g. final_state.bin)")
        })?)),
    };
    if p.raw("state").is_some() && !matches!(placement, Placement::File(_)) {
        return Err(p.bad("state", "is only read with particles.placement = \"file\""));
    }
    let particles = Particles { n: n as usize, diameter, mass, temperature, placement };
    Ok(particles)
}

/// `[collisions]`: the restitution and the optional TC model.
pub(super) fn read_collisions(root: &Table) -> Result<Collisions, SceneError> {
    let k = Section::open(root, "collisions", keys("collisions"))?;
    let restitution = k.f64_opt("restitution")?.ok_or_else(|| k.missing("restitution", "must be in (0, 1]"))?;
    if !(restitution > 0.0 && restitution <= 1.0) {
        return Err(k.bad("restitution", "must be in (0, 1]"));
    }
    let tc = match k.f64_opt("tc").map_err(|_| k.bad("tc", "must be a finite number >= 0 (0 = TC model off)"))? {
        None => None,
        Some(0.0) => None,
        Some(x) if x > 0.0 => Some(x),
        Some(_) => return Err(k.bad("tc", "must be a finite number >= 0 (0 = TC model off)")),
    };
    if tc.is_some() && restitution == 1.0 {
        return Err(
            k.bad("tc", "the TC model only acts on inelastic collisions; with collisions.restitution = 1 remove it")
        );
    }
    let collisions = Collisions { restitution, tc };
    Ok(collisions)
}

/// `[wall]`: thermal or elastic (circle only; refused in a periodic box).
pub(super) fn read_wall(root: &Table, container: &Container) -> Result<Option<Wall>, SceneError> {
    let w = Section::open(root, "wall", keys("wall"))?;
    let wall = match container {
        Container::Periodic { .. } => {
            if w.present() {
                return Err(SceneError::BadValue {
                    key: "wall".into(),
                    value: "[wall]".into(),
                    allowed: "a periodic box has no wall; remove the [wall] section or use container.kind = \"circle\""
                        .into(),
                });
            }
            None
        }
        Container::Circle { .. } => match w.choice("kind", &["thermal", "elastic"], Some("thermal"))?.as_str() {
            "thermal" => Some(Wall::Thermal { temperature: w.positive("temperature", Some(1.0), false)? }),
            _ => {
                if w.raw("temperature").is_some() {
                    return Err(w.bad(
                        "temperature",
                        "an elastic wall has no temperature; remove it or use wall.kind = \"thermal\"",
                    ));
                }
                Some(Wall::Elastic)
            }
        },
    };
    Ok(wall)
}

/// `[run]`: seed, warm-up, production and output intervals.
pub(super) fn read_run(root: &Table) -> Result<RunControl, SceneError> {
    let r = Section::open(root, "run", keys("run"))?;
    let run = RunControl {
        seed: r.u64("seed", Some(1), 0)?,
        warmup: r.positive("warmup", Some(0.0), true)?,
        production: r.positive("production", None, false)?,
        snapshot_interval: r.positive("snapshot_interval", Some(10.0), false)?,
        series_interval: r.positive("series_interval", Some(1.0), false)?,
        snapshots: r.bool("snapshots", true)?,
    };
    if run.warmup + run.production > 1e15 {
        return Err(r.bad("production", "run.warmup + run.production must be below 1e15 time units"));
    }
    Ok(run)
}

/// `[engine]`: tuning knobs.
pub(super) fn read_engine(root: &Table) -> Result<EngineOptions, SceneError> {
    let e = Section::open(root, "engine", keys("engine"))?;
    let cell_size = e.positive("cell_size", Some(1.0), false)?;
    if cell_size < 1.0 {
        return Err(e.bad("cell_size", "must be >= 1 (cells narrower than a diameter miss collisions)"));
    }
    let engine = EngineOptions {
        cell_size,
        check_interval: e.positive("check_interval", Some(0.0), true)?,
        collapse_window: e.u64("collapse_window", Some(0), 0)?,
        collapse_min_advance: e.positive("collapse_min_advance", Some(1e-9), false)?,
        neighbours: match e.choice("neighbours", &["auto", "cells", "lists"], Some("auto"))?.as_str() {
            "lists" => Neighbours::Lists,
            "cells" => Neighbours::Cells,
            _ => Neighbours::Auto,
        },
        shell: e.positive("shell", Some(default_shell()), false)?,
    };
    if engine.shell > 0.45 {
        // Below d/2, with a margin: a disk then stays nearer its build centre than the
        // minimum-image rule and the bound on a list's length assume (engine::LIST_CAP).
        return Err(e.bad("shell", "must be in (0, 0.45] diameters"));
    }
    Ok(engine)
}

/// `[lammps]`: how the scene maps onto a soft-disk deck.
pub(super) fn read_lammps(root: &Table, particles: &Particles) -> Result<LammpsOptions, SceneError> {
    let l = Section::open(root, "lammps", keys("lammps"))?;
    let kn = l.positive("kn", Some(1e5), false)?;
    if !(1e2..=1e8).contains(&kn) {
        return Err(l.bad(
            "kn",
            "must be in [1e2, 1e8] (softer disks overlap by more than 10 %, stiffer ones need prohibitive time steps)",
        ));
    }
    let steps_per_contact = l.positive("steps_per_contact", Some(50.0), false)?;
    if steps_per_contact < 10.0 {
        return Err(l.bad(
            "steps_per_contact",
            "must be >= 10: fewer steps per contact miss the target restitution by more than 1 % and approach the Verlet stability limit (2 steps per contact period)",
        ));
    }
    let lwall = match l.choice("wall", &["layer", "exact"], Some("layer"))?.as_str() {
        "layer" => LammpsWall::Layer,
        _ => LammpsWall::Exact,
    };
    let layer_width = l.positive("layer_width", Some(2.0), false)?;
    if layer_width < particles.diameter {
        return Err(l.bad(
            "layer_width",
            format!(
                "must be at least one diameter ({}): a thermostat layer thinner than a disk cannot hold it",
                particles.diameter
            ),
        ));
    }
    let layer_damping = l.positive("layer_damping", Some(1.0), false)?;
    let lammps = LammpsOptions { kn, steps_per_contact, wall: lwall, layer_width, layer_damping };
    Ok(lammps)
}
