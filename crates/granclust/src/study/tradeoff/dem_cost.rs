//! The soft-disk DEM's cost where the event-driven engine slows down: LAMMPS's nanoseconds per
//! atom-step and seconds per time unit at large N (default 6000 to 30 000 disks in the seed
//! scene's R = 100), at kn = 10⁴ and 10⁵, n_c = 25 and 50, on one rank and on two, timed from
//! formed clusters where finished native runs give them.

use super::{Ctx, Entry};
use crate::error::Result;
use crate::lammps::run::{LammpsRunOptions, run_lammps};
use crate::scene::{Container, Placement};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Simulated time of each timed run (a thirtieth in quick mode). A step from a formed cluster
/// costs 1.4 times one from the lattice, and runs of 2 time units overstate a run's cost by
/// about 1.5 times against 20 and 120 (docs/validation/dem-cost.md, "Against production runs").
const TIME: f64 = 10.0;

/// The grid: (kn, n_c) pairs and rank counts (quick: kn = 10⁵ at both n_c, one rank).
fn grid(quick: bool, mpirun: bool) -> (Vec<(f64, f64)>, Vec<u32>) {
    if quick {
        return (vec![(1e5, 25.0), (1e5, 50.0)], vec![1]);
    }
    let ranks = if mpirun { vec![1, 2] } else { vec![1] };
    (vec![(1e4, 25.0), (1e4, 50.0), (1e5, 25.0), (1e5, 50.0)], ranks)
}

/// The final states of the finished runs in `dirs` (each a run directory or one holding them,
/// three levels down) in `container`, by N; the first found in sorted order wins. A `dir` that
/// holds none is an error naming it.
pub(super) fn formed_clusters(dirs: &[PathBuf], container: &Container) -> Result<BTreeMap<usize, PathBuf>> {
    fn walk(d: &Path, depth: usize, container: &Container, found: &mut Vec<(usize, PathBuf)>) {
        let state = d.join("final_state.bin");
        if state.is_file()
            && let Ok(s) = crate::record::Summary::read(d)
            && s.status == crate::record::Status::Completed
            && &s.scene.container == container
        {
            found.push((s.n, state));
            return;
        }
        if depth == 0 {
            return;
        }
        let Ok(rd) = std::fs::read_dir(d) else { return };
        let mut subs: Vec<PathBuf> = rd.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.is_dir()).collect();
        subs.sort();
        for sub in subs {
            walk(&sub, depth - 1, container, found);
        }
    }
    let mut out = BTreeMap::new();
    for d in dirs {
        if !d.is_dir() {
            crate::fail!("{} {}: no such directory", crate::error::opt("dem_states"), d.display());
        }
        let mut found = vec![];
        walk(d, 3, container, &mut found);
        if found.is_empty() {
            crate::fail!(
                "{} {}: holds no finished run with a final_state.bin in the study's {} (allowed: run directories, or directories holding them)",
                crate::error::opt("dem_states"),
                d.display(),
                match container {
                    Container::Circle { radius } => format!("circle of radius {radius}"),
                    Container::Periodic { side } => format!("periodic box of side {side}"),
                }
            );
        }
        for (n, state) in found {
            out.entry(n).or_insert(state);
        }
    }
    Ok(out)
}

/// Times LAMMPS at every N of `ns` and every grid point, from the formed cluster of
/// `--dem-states` at that N, else from the seed scene's own start (the lattice cluster of the
/// default scene).
pub(super) fn dem_cost_study(cx: &Ctx, ns: &[usize]) -> Result<Vec<Entry>> {
    let lmp = cx.lmp.clone().ok_or_else(|| crate::err!("the dem-cost study needs LAMMPS"))?;
    let mpirun = crate::lammps::runner::on_path("mpirun").is_some();
    let (points, ranks) = grid(cx.quick, mpirun);
    let time = if cx.quick { TIME / 30.0 } else { TIME };
    let mut out = vec![];
    for &n in ns {
        let state = cx.dem_states.get(&n);
        let start = state.map_or_else(|| "lattice".to_string(), |p| p.display().to_string());
        for &(kn, nc) in &points {
            // A run of `time` in 10 series rows.
            let scene = cx.seed(|s| {
                s.particles.n = n;
                if let Some(p) = state {
                    s.particles.placement = Placement::File(p.clone());
                }
                s.lammps.kn = kn;
                s.lammps.steps_per_contact = nc;
                s.run.warmup = 0.0;
                s.run.production = time;
                s.run.series_interval = time / 10.0;
                s.run.snapshot_interval = time;
                s.run.snapshots = false;
            })?;
            for &np in &ranks {
                let dir = cx.out.join("runs").join(format!("dem-cost-n{n}-kn{kn:e}-nc{nc}-np{np}"));
                let mut lo = LammpsRunOptions::quiet(dir, lmp.clone());
                lo.np = Some(np);
                lo.checkpoint_interval = Some(0.0);
                lo.predicted_wall_clock_seconds = crate::plan::predict_lammps_seconds(&scene, lo.np);
                let o = run_lammps(&scene, &lo)?;
                let l = o.summary.lammps.as_ref().expect("a LAMMPS summary");
                let core_ns = l.core_ns_per_atom_step;
                let wall_ns = core_ns.map(|c| c / np as f64);
                let per_unit = o.loop_seconds.map(|s| s / o.simulated_time);
                cx.say(&format!(
                    "dem-cost N = {n} from {start}, kn = {kn:e}, n_c = {nc}, {np} rank(s): {} ns per atom-step, {} s per time unit",
                    wall_ns.map_or("?".into(), |v| format!("{v:.0}")),
                    per_unit.map_or("?".into(), |v| format!("{v:.3e}"))
                ));
                out.push(Entry {
                    study: "dem-cost",
                    label: format!("kn={kn:e} n_c={nc} np={np}"),
                    n: Some(n),
                    kn: Some(kn),
                    steps_per_contact: Some(nc),
                    production: Some(o.simulated_time),
                    steps_per_time_unit: Some(1.0 / o.deck_dt),
                    wall_seconds_per_time_unit: per_unit,
                    ranks: Some(np),
                    ns_per_atom_step: wall_ns,
                    core_ns_per_atom_step: core_ns,
                    max_overlap_over_d: Some(o.max_overlap),
                    lammps_start: Some(start.clone()),
                    ..Default::default()
                });
            }
        }
    }
    Ok(out)
}

/// The section of tradeoff.md.
pub(super) fn dem_cost_md(es: &[Entry]) -> String {
    let mut s = String::from(
        "\n## Soft-disk DEM at large N: LAMMPS's cost per atom-step\n\n\
         LAMMPS alone in the seed scene (R = 100, its thermal wall as `lammps.wall` says), runs of 10 time units \
         from a formed cluster where `--dem-states` gave one at that N (a step there costs 1.4 times one from the \
         lattice), else from the lattice, counting only its run loops \
         (\"Loop time\" in log.lammps). ns per atom-step is wall-clock time; core-ns multiplies by the ranks; \
         the efficiency of two ranks is t(1 rank) / (2 t(2 ranks)). s per time unit = ns per atom-step · N / dt.\n\n\
         | N | start | kn | n_c | ranks | ns per atom-step | core-ns per atom-step | s per time unit | efficiency |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    let f = |v: Option<f64>, p: usize| v.map_or("–".into(), |v| format!("{v:.p$}"));
    for e in es.iter().filter(|e| e.study == "dem-cost") {
        let one = es.iter().find(|o| {
            o.study == "dem-cost"
                && o.n == e.n
                && o.kn == e.kn
                && o.steps_per_contact == e.steps_per_contact
                && o.ranks == Some(1)
        });
        let eff = match (e.ranks, one.and_then(|o| o.ns_per_atom_step), e.ns_per_atom_step) {
            (Some(r), Some(t1), Some(tr)) if r > 1 => format!("{:.0} %", 100.0 * t1 / (r as f64 * tr)),
            _ => "–".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {:e} | {} | {} | {} | {} | {} | {eff} |",
            e.n.unwrap_or(0),
            match e.lammps_start.as_deref() {
                Some("lattice") | None => "lattice",
                Some(_) => "formed cluster",
            },
            e.kn.unwrap_or(f64::NAN),
            e.steps_per_contact.unwrap_or(f64::NAN),
            e.ranks.unwrap_or(1),
            f(e.ns_per_atom_step, 0),
            f(e.core_ns_per_atom_step, 0),
            e.wall_seconds_per_time_unit.map_or("–".into(), |v| format!("{v:.3e}")),
        );
    }
    s
}
