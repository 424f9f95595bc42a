//! Small LAMMPS runs that check the mapping itself: a two-disk collision for the restitution
//! and a one-disk bounce for the wall.

use super::deck::expand;
use super::params::contact;
use super::runner::{Invocation, run_input};
use crate::error::LammpsError;
use std::path::Path;

/// The two-disk input (lammps_inputs/in.two_disk).
pub const TWO_DISK: &str = include_str!("../../../../lammps_inputs/in.two_disk");
/// The wall-bounce input (lammps_inputs/in.wall_bounce).
pub const WALL_BOUNCE: &str = include_str!("../../../../lammps_inputs/in.wall_bounce");

fn result(lines: &[String]) -> Result<(f64, f64), LammpsError> {
    let bad =
        || LammpsError::Failed { status: "ok".into(), last_error: "no GRANCLUST_RESULT line in the output".into() };
    let l = lines.last().ok_or_else(bad)?;
    let v: Vec<f64> = l.split_whitespace().skip(1).filter_map(|w| w.parse().ok()).collect();
    if v.len() != 2 {
        return Err(bad());
    }
    Ok((v[0], v[1]))
}

/// Writes `template` expanded with `vars` as `dir/name`, runs it, and returns the two numbers
/// of its `GRANCLUST_RESULT` line.
fn run_check(
    lmp: &Path,
    dir: &Path,
    name: &str,
    template: &str,
    vars: &[(&str, String)],
) -> Result<(f64, f64), LammpsError> {
    let io = |e| LammpsError::Spawn(dir.display().to_string(), e);
    std::fs::create_dir_all(dir).map_err(io)?;
    std::fs::write(dir.join(name), expand(template, vars, &[])).map_err(io)?;
    let (_, lines) = run_input(
        lmp,
        dir,
        &Invocation { input: name, log: "log.lammps", np: None, time_limit: Some(120.0), stoppable: false },
        |_| {},
    )?;
    result(&lines)
}

/// Restitution measured by LAMMPS for a head-on pair with the deck's mapping: −Δv'/Δv.
pub fn two_disk_restitution(
    lmp: &Path,
    dir: &Path,
    kn: f64,
    eps: f64,
    steps_per_contact: f64,
) -> Result<f64, LammpsError> {
    let c = contact(kn, eps, 1.0, 1.0, 1.0, steps_per_contact);
    // Contact at t = 0.5; run to 0.5 + 2 t_c.
    let steps = ((0.5 + 2.0 * c.contact_time) / c.dt).ceil() as u64;
    let g = |x: f64| format!("{x}");
    let vars = vec![
        ("KN", g(kn)),
        ("GAMMA_N", g(c.gamma_n)),
        ("EPS", g(eps)),
        ("NC", g(steps_per_contact)),
        ("DT", g(c.dt)),
        ("STEPS", steps.to_string()),
    ];
    let (v1, v2) = run_check(lmp, dir, "in.two_disk", TWO_DISK, &vars)?;
    Ok(-(v1 - v2) / 2.0)
}

/// One disk bounced off the elastic zcylinder wall: (speed after / speed before, largest
/// centre distance reached, in d beyond R − d/2).
pub fn wall_bounce(lmp: &Path, dir: &Path, kn: f64, radius: f64) -> Result<(f64, f64), LammpsError> {
    let c = contact(kn, 1.0, 1.0, 1.0, 1.0, 50.0);
    // Out to the wall and back past the centre: 2R at unit speed.
    let steps = ((2.0 * radius) / c.dt).ceil() as u64;
    let g = |x: f64| format!("{x}");
    let vars = vec![
        ("KN", g(kn)),
        ("DT", g(c.dt)),
        ("RADIUS", g(radius)),
        ("BOX", g(radius + 1.0)),
        ("STEPS", steps.to_string()),
    ];
    let (speed, _) = run_check(lmp, dir, "in.wall_bounce", WALL_BOUNCE, &vars)?;
    let text = std::fs::read_to_string(dir.join("wall_r.txt")).unwrap_or_default();
    let rmax = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.split_whitespace().nth(1).and_then(|w| w.parse::<f64>().ok()))
        .fold(0.0, f64::max);
    Ok((speed, rmax - (radius - 0.5)))
}
