//! Performance benchmarks of the engine: collisions per second and simulated time per wall
//! second, events of every kind counted separately. Measured, never asserted.

use crate::edmd::{self, Calendar, Engine, EventCounts};
use crate::error::EngineError;
use crate::scene::Scene;
use serde::Serialize;
use std::time::Instant;

/// How a case is measured.
#[derive(Debug, Clone, Copy)]
pub enum Span {
    /// A number of pair collisions.
    Collisions(u64),
    /// A stretch of simulated time.
    Time(f64),
}

/// One benchmark case.
#[derive(Debug, Clone)]
pub struct Case {
    /// Short name.
    pub name: String,
    /// The scene simulated.
    pub scene: Scene,
    /// Warm-up before the clock starts.
    pub warmup: Span,
    /// What is timed.
    pub measure: Span,
    /// Start from this state's disks (built into the program: a formed cluster), not from the
    /// scene's placement.
    pub start: Option<BuiltInState>,
}

/// One benchmark result.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// Case name.
    pub name: String,
    /// Number of disks.
    pub n: usize,
    /// Area fraction.
    pub area_fraction: f64,
    /// How the engine found neighbours (`cells` or `lists`: an `auto` case's choice).
    pub neighbours: &'static str,
    /// Events in the timed stretch, by kind.
    pub events: EventCounts,
    /// Wall-clock seconds of the timed stretch.
    pub wall_seconds: f64,
    /// Simulated time of the timed stretch.
    pub simulated_time: f64,
    /// Pair collisions per wall-clock second.
    pub collisions_per_second: f64,
    /// Events of all kinds (list rebuilds included) per wall-clock second.
    pub events_per_second: f64,
    /// Simulated time per wall-clock second.
    pub simulated_time_per_wall_second: f64,
    /// Pair collisions of the warm-up (not timed).
    pub warmup_collisions: u64,
    /// Seconds spent in set-up and warm-up (not timed).
    pub warmup_seconds: f64,
    /// Bytes the engine holds per disk (particles, events, calendar, cells).
    pub bytes_per_disk: f64,
    /// Neighbour-list rebuilds of the timed stretch (list mode; events too, not in `events`).
    pub list_rebuilds: u64,
    /// Temperature at the end (kinetic energy per disk, k_B = 1): collision rates of two
    /// codes compare as rate/√T.
    pub temperature: f64,
    /// The build of the event loop that ran (`avx2` where the processor has it, else
    /// `portable`; `GRANCLUST_LOOP=portable` forces the portable one).
    pub loop_isa: &'static str,
}

fn periodic_scene(n: usize, phi: f64, seed: u64, neighbours: &str) -> Scene {
    let side = (n as f64 * std::f64::consts::PI / 4.0 / phi).sqrt();
    let text = format!(
        "[container]\nkind = \"periodic\"\nside = {side}\n[particles]\nn = {n}\nplacement = \"lattice\"\n\
         [collisions]\nrestitution = 1.0\n[run]\nseed = {seed}\nproduction = 1.0\n[engine]\nneighbours = \"{neighbours}\"\n"
    );
    Scene::parse(&text, &[]).expect("benchmark scene is valid")
}

/// A state file built into the program: its name in the repository and its bytes.
#[derive(Debug, Clone, Copy)]
pub struct BuiltInState {
    /// Where it is in the repository (named in errors).
    pub name: &'static str,
    /// The file's bytes (the state format of `final_state.bin`).
    pub bytes: &'static [u8],
}

/// A formed cluster of the seed system at N = 8000 (R = 100 d, ε = 0.888, thermal wall), the
/// clustered case's start: the final state of `granclust run --set particles.n=8000 --set
/// collisions.tc=1e-6 --set run.warmup=5000 --set run.production=100` (data/bench/README.md).
pub const FORMED_CLUSTER: BuiltInState = BuiltInState {
    name: "data/bench/clustered-n8000-state.bin",
    bytes: include_bytes!("../../../data/bench/clustered-n8000-state.bin"),
};

/// The ways of finding neighbours every standard case runs in: the engine's own choice and
/// both fixed modes, so that `auto` is measured against the better of the two.
pub const MODES: [&str; 3] = ["auto", "cells", "lists"];

/// The standard cases of the engine issue, each in every one of [`MODES`] (the name ends in
/// the mode); `scale` < 1 shortens them (for a quick look).
pub fn standard_cases(scale: f64) -> Vec<Case> {
    let c = |x: f64| ((x * scale) as u64).max(1000);
    let circle = |n: usize, mode: &str, name: String, warmup: f64, measure: Span| Case {
        name,
        scene: Scene::parse(
            crate::scene::DEFAULT_SCENE,
            &[format!("particles.n={n}"), format!("engine.neighbours={mode}")],
        )
        .expect("valid"),
        warmup: Span::Time(warmup),
        measure,
        start: None,
    };
    let periodic = |phi: f64, n: usize, mode: &str| Case {
        name: format!("periodic elastic phi={phi} N=1e{} {mode}", (n as f64).log10().round()),
        scene: periodic_scene(n, phi, 1, mode),
        warmup: Span::Collisions(c(if n > 10_000 { 1e7 } else { 2e6 })),
        measure: Span::Collisions(c(if n > 10_000 { 3e7 } else { 2e7 })),
        start: None,
    };
    let mut cases = Vec::new();
    for (phi, n) in [(0.5, 10_000), (0.7, 10_000), (0.85, 10_000), (0.7, 100_000)] {
        cases.extend(MODES.map(|m| periodic(phi, n, m)));
    }
    cases.extend(MODES.map(|m| {
        let name = format!("clustered seed scene N=8000 {m}");
        let mut case = circle(8000, m, name, 50.0 * scale.max(0.1), Span::Collisions(c(2e7)));
        case.start = Some(FORMED_CLUSTER);
        case
    }));
    cases.extend(MODES.map(|m| {
        let name = format!("seed scene N=2761 steady state {m}");
        circle(2761, m, name, 3000.0 * scale.max(0.1), Span::Time(5000.0 * scale.max(0.02)))
    }));
    cases
}

/// Height of the quasi-2D slab handed to a 3D hard-sphere code: every centre at z = 0.5 with
/// vz = 0, so the spheres collide as disks; 6 d leaves the peer three cell layers in z.
pub const PEER_SLAB_HEIGHT: f64 = 6.0;

/// The starting positions of a periodic case as a `.sph` configuration (the format of
/// Smallenburg's EDMD, EPJE 2022: `N`, box `Lx Ly Lz`, then `type x y z radius` per sphere),
/// for running the same system in that code side by side; None for a circular box.
pub fn peer_configuration(case: &Case) -> Result<Option<String>, EngineError> {
    let crate::scene::Container::Periodic { side } = case.scene.container else {
        return Ok(None);
    };
    let ((x, _), _) = edmd::starting_state(&case.scene)?;
    let d = case.scene.particles.diameter;
    let mut text = format!("{}\n{:.12} {:.12} {:.12}\n", x.len(), side / d, side / d, PEER_SLAB_HEIGHT);
    for p in &x {
        text.push_str(&format!("a {:.12} {:.12} 0.5 0.5\n", p[0] / d, p[1] / d));
    }
    Ok(Some(text))
}

fn advance(e: &mut Engine<Calendar>, span: Span) -> Result<(), EngineError> {
    match span {
        Span::Collisions(k) => e.advance_collisions(k),
        Span::Time(t) => {
            let target = e.now() + t;
            e.advance_to(target)
        }
    }
}

/// The timed stretch of a case, out of line under a name of its own, so that callgrind can
/// count exactly its instructions (`valgrind --tool=callgrind --collect-atstart=no
/// --toggle-collect='*timed_stretch*'`; `scripts/callgrind.sh`).
#[inline(never)]
pub fn timed_stretch(e: &mut Engine<Calendar>, span: Span) -> Result<(), EngineError> {
    advance(e, span)
}

/// The engine a case starts from: the disks of its built-in state, or the scene's placement.
pub fn start_engine(scene: &Scene, start: Option<BuiltInState>) -> Result<Engine<Calendar>, EngineError> {
    let Some(state) = start else { return edmd::build_fresh(scene) };
    let (h, f) = crate::io::snapshot::state_from_bytes(state.bytes, std::path::Path::new(state.name))
        .map_err(|e| EngineError::Placement(format!("the built-in state: {e}")))?;
    if h.n != scene.particles.n as u64 {
        return Err(EngineError::Placement(format!(
            "the built-in state {} holds {} disks, the scene {}",
            state.name, h.n, scene.particles.n
        )));
    }
    edmd::build(scene, &f.x, &f.v, edmd::rng_for(scene))
}

/// Runs one case.
pub fn run_case(case: &Case) -> Result<CaseResult, EngineError> {
    let t0 = Instant::now();
    let mut e = start_engine(&case.scene, case.start)?;
    advance(&mut e, case.warmup)?;
    let warmup_seconds = t0.elapsed().as_secs_f64();
    let before = e.counts();
    let rebuilds0 = e.list_rebuilds();
    let sim0 = e.now();
    let t1 = Instant::now();
    timed_stretch(&mut e, case.measure)?;
    let wall = t1.elapsed().as_secs_f64();
    let after = e.counts();
    let events = EventCounts {
        pair_collisions: after.pair_collisions - before.pair_collisions,
        wall_hits: after.wall_hits - before.wall_hits,
        cell_crossings: after.cell_crossings - before.cell_crossings,
        stale_events: after.stale_events - before.stale_events,
    };
    let sim = e.now() - sim0;
    Ok(CaseResult {
        name: case.name.clone(),
        neighbours: if e.uses_lists() { "lists" } else { "cells" },
        loop_isa: e.loop_isa().name(),
        n: case.scene.particles.n,
        area_fraction: case.scene.area_fraction(),
        events,
        wall_seconds: wall,
        simulated_time: sim,
        collisions_per_second: events.pair_collisions as f64 / wall,
        events_per_second: (events.total() + e.list_rebuilds() - rebuilds0) as f64 / wall,
        simulated_time_per_wall_second: sim / wall,
        warmup_collisions: before.pair_collisions,
        warmup_seconds,
        bytes_per_disk: e.memory_bytes() as f64 / e.len().max(1) as f64,
        list_rebuilds: e.list_rebuilds() - rebuilds0,
        temperature: e.kinetic_energy() / e.len().max(1) as f64,
    })
}

/// Outcome of a long run (`granclust bench --long EVENTS`): speed over ≥ 10⁹ events and the
/// invariants checked along the way.
#[derive(Debug, Clone, Serialize)]
pub struct LongResult {
    /// What was run: the default scene or a standard case's name.
    pub scene: String,
    /// Disks.
    pub n: usize,
    /// Events of all kinds executed.
    pub events: EventCounts,
    /// Simulated time reached.
    pub simulated_time: f64,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Events of all kinds per wall-clock second.
    pub events_per_second: f64,
    /// Pair collisions per wall-clock second.
    pub collisions_per_second: f64,
    /// Simulated time per wall-clock second.
    pub simulated_time_per_wall_second: f64,
    /// Invariant checks made (one per chunk of events).
    pub checks: u64,
    /// Largest overlap seen at any check, in d.
    pub max_overlap_over_d: f64,
    /// Largest distance beyond the wall at any check, in d.
    pub max_wall_excess_over_d: f64,
    /// Largest |ΔKE − injected + dissipated| relative to the largest energy involved.
    pub max_energy_budget_residual: f64,
    /// Pair collisions per wall-clock second over each tenth of the run (by events), first to
    /// last: the drift of the speed over a long run (disks wandering from their neighbours in
    /// memory would show as a falling rate at fixed physics).
    pub collisions_per_second_by_tenth: Vec<f64>,
}

/// Runs `scene` (from `start`, as [`start_engine`]) until at least `events` events, checking
/// overlaps, the wall and the energy budget about every `chunk` pair collisions; `progress`
/// gets the events done so far.
pub fn long_run(
    name: &str,
    scene: &Scene,
    start: Option<BuiltInState>,
    events: u64,
    chunk: u64,
    mut progress: impl FnMut(u64),
) -> Result<LongResult, EngineError> {
    let mut e = start_engine(scene, start)?;
    let ke0 = e.kinetic_energy();
    let (mut checks, mut overlap, mut wall, mut budget) = (0u64, 0.0f64, 0.0f64, 0.0f64);
    let t0 = Instant::now();
    // (events, pair collisions, seconds) at the end of every chunk, for the tenths.
    let mut marks: Vec<(u64, u64, f64)> = vec![(0, 0, 0.0)];
    while e.counts().total() < events {
        e.advance_collisions(chunk)?;
        let c = e.counts();
        marks.push((c.total(), c.pair_collisions, t0.elapsed().as_secs_f64()));
        let r = e.check();
        checks += 1;
        overlap = overlap.max(r.max_overlap);
        wall = wall.max(r.max_wall_excess);
        budget = budget.max(e.energy_budget_residual(ke0).abs());
        if r.non_finite > 0 || r.misplaced > 0 {
            return Err(EngineError::Invariant { time: e.now(), what: format!("{r:?}") });
        }
        progress(e.counts().total());
    }
    let wall_seconds = t0.elapsed().as_secs_f64();
    let c = e.counts();
    let mut tenths = vec![];
    let mut from = marks[0];
    for k in 1..=10u64 {
        let edge = c.total() * k / 10;
        // The first mark at or past this tenth's edge ends it (chunks are whole).
        if let Some(&to) = marks.iter().find(|m| m.0 >= edge && m.0 > from.0) {
            tenths.push((to.1 - from.1) as f64 / (to.2 - from.2).max(1e-9));
            from = to;
        }
    }
    Ok(LongResult {
        scene: name.to_string(),
        n: e.len(),
        events: c,
        simulated_time: e.now(),
        wall_seconds,
        events_per_second: c.total() as f64 / wall_seconds,
        collisions_per_second: c.pair_collisions as f64 / wall_seconds,
        simulated_time_per_wall_second: e.now() / wall_seconds,
        checks,
        max_overlap_over_d: overlap,
        max_wall_excess_over_d: wall,
        max_energy_budget_residual: budget,
        collisions_per_second_by_tenth: tenths,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Neighbours;

    #[test]
    fn the_clustered_case_starts_from_a_formed_cluster() {
        let case = standard_cases(1.0).into_iter().find(|c| c.name == "clustered seed scene N=8000 auto").unwrap();
        let e = start_engine(&case.scene, case.start).unwrap();
        let (x, _) = e.state();
        assert_eq!(x.len(), 8000);
        // A formed cluster: its core, within 15 d of the centre of mass, is close-packed
        // (area fraction above 0.85; hexagonal packing is 0.9069), where the mean over the
        // box is 0.2.
        let n = x.len() as f64;
        let c = x.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
        let r = 15.0;
        let inside = x.iter().filter(|p| (p[0] - c[0]).hypot(p[1] - c[1]) < r).count() as f64;
        let phi = inside * std::f64::consts::PI / 4.0 / (std::f64::consts::PI * r * r);
        assert!(phi > 0.85 && phi < 0.91, "core area fraction {phi}");
        assert!((case.scene.area_fraction() - 0.2).abs() < 1e-12);
        // "auto" takes lists for it (the theory's dense share is above one half).
        assert_eq!(case.scene.neighbours(), Neighbours::Lists);
    }
}
