//! The time series of a run: centre of mass, kinetic energy and event counts at fixed times.

use crate::edmd::{Engine, EventQueue};
use std::fmt::Write;

/// CSV header of `timeseries.csv`. Columns: simulated time; centre of mass x and y (origin at
/// the circle's centre; for the periodic box the plain mean of wrapped positions); total
/// kinetic energy; cumulative pair collisions, wall hits and cell crossings; cumulative energy
/// injected by the wall and dissipated by collisions.
pub const HEADER: &str =
    "time,com_x,com_y,kinetic_energy,collisions,wall_hits,cell_crossings,energy_injected,energy_dissipated\n";

/// Appends one CSV row for the engine's current time.
pub fn row<Q: EventQueue>(e: &Engine<Q>, out: &mut String) {
    let n = e.len().max(1) as f64;
    let mut com = [0.0, 0.0];
    for i in 0..e.len() {
        let x = e.position(i);
        com[0] += x[0];
        com[1] += x[1];
    }
    let c = e.counts();
    // `{}` prints the shortest representation that round-trips: exact and deterministic.
    let _ = writeln!(
        out,
        "{},{},{},{},{},{},{},{},{}",
        e.now(),
        com[0] / n,
        com[1] / n,
        e.kinetic_energy(),
        c.pair_collisions,
        c.wall_hits,
        c.cell_crossings,
        e.energy_injected(),
        e.energy_dissipated()
    );
}
