//! `granclust bench`: the engine's speed on the standard cases, printed and saved as JSON.

use super::EXIT_OK;
use anyhow::Result;
use granclust::bench::{run_case, standard_cases};
use granclust::io::atomic;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct BenchArgs {
    /// Shorten every case (fraction of the standard lengths, e.g. 0.1 for a quick look).
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// Only cases whose name contains this text.
    #[arg(long)]
    only: Option<String>,
    /// Write the results here as JSON.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Instead of the standard cases: the default scene (or, with --only, the first standard
    /// case whose name matches, from its start) for at least this many events (e.g. 1e9),
    /// checking overlaps, the wall and the energy budget every 10⁷ collisions, and reporting
    /// the speed over each tenth of the run.
    #[arg(long, value_name = "EVENTS")]
    long: Option<f64>,
    /// Instead of running: write each selected periodic case's starting positions into this
    /// folder as `<case>.sph` (Smallenburg's EDMD format, quasi-2D), for
    /// `scripts/bench-compare.sh`.
    #[arg(long, value_name = "DIR")]
    peer_config: Option<PathBuf>,
    /// Instead of running: print the standard cases' names, one per line (for scripts such as
    /// `scripts/callgrind.sh`).
    #[arg(long)]
    list: bool,
}

pub fn run(a: BenchArgs) -> Result<u8> {
    if !(a.scale > 0.0 && a.scale <= 100.0) {
        anyhow::bail!("--scale = {}: must be in (0, 100]", a.scale);
    }
    if a.list {
        for case in standard_cases(a.scale) {
            println!("{}", case.name);
        }
        return Ok(EXIT_OK);
    }
    if let Some(events) = a.long {
        if !(events.is_finite() && (1e3..=1e13).contains(&events)) {
            anyhow::bail!("--long = {events}: allowed: 1e3 to 1e13 events");
        }
        let (name, scene, start) = match &a.only {
            None => ("default scene".to_string(), granclust::scene::Scene::default_scene(), None),
            Some(o) => {
                let all = standard_cases(1.0);
                let names: Vec<String> = all.iter().map(|c| c.name.clone()).collect();
                let case = all.into_iter().find(|c| c.name.contains(o.as_str())).ok_or_else(|| {
                    anyhow::anyhow!("--only = {o:?}: no standard case matches; allowed: {}", names.join(", "))
                })?;
                (case.name, case.scene, case.start)
            }
        };
        let target = events as u64;
        let progress = granclust::progress::Progress::new("granclust bench --long", "events", target as f64);
        let r = granclust::bench::long_run(&name, &scene, start, target, 10_000_000, |k| {
            progress.set(k.min(target) as f64, String::new)
        })?;
        progress.finish();
        println!(
            "long run, {} N = {}: {} events ({} collisions) over {:.4e} time units in {:.1} s: {:.3e} events/s, {:.3e} collisions/s, {:.1} time units/s; {} checks: max overlap {:.2e} d, max wall excess {:.2e} d, max energy budget residual {:.2e}; collisions/s by tenth of the run: {}",
            r.scene,
            r.n,
            r.events.total(),
            r.events.pair_collisions,
            r.simulated_time,
            r.wall_seconds,
            r.events_per_second,
            r.collisions_per_second,
            r.simulated_time_per_wall_second,
            r.checks,
            r.max_overlap_over_d,
            r.max_wall_excess_over_d,
            r.max_energy_budget_residual,
            r.collisions_per_second_by_tenth.iter().map(|x| format!("{x:.3e}")).collect::<Vec<_>>().join(" ")
        );
        if let Some(p) = a.out {
            atomic::write(&p, serde_json::to_string_pretty(&r)?.as_bytes())?;
        }
        return Ok(EXIT_OK);
    }
    if let Some(dir) = a.peer_config {
        std::fs::create_dir_all(&dir).map_err(|e| anyhow::anyhow!("--peer-config {}: {e}", dir.display()))?;
        for case in standard_cases(a.scale) {
            if a.only.as_ref().is_some_and(|o| !case.name.contains(o.as_str())) {
                continue;
            }
            if let Some(text) = granclust::bench::peer_configuration(&case)? {
                let slug: String =
                    case.name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' { c } else { '_' }).collect();
                let path = dir.join(format!("{slug}.sph"));
                atomic::write(&path, text.as_bytes())?;
                println!("{}\t{}\t{}", case.name, case.scene.particles.n, path.display());
            }
        }
        return Ok(EXIT_OK);
    }
    let mut results = vec![];
    for case in standard_cases(a.scale) {
        if a.only.as_ref().is_some_and(|o| !case.name.contains(o.as_str())) {
            continue;
        }
        eprintln!("granclust bench: {} ...", case.name);
        let r = run_case(&case)?;
        println!(
            "{:<40} {:>10.3e} collisions/s {:>10.3e} events/s {:>10.2} time units/s {:>6.0} B/disk  (collisions {}, wall hits {}, cell crossings {}, list rebuilds {}, stale {})",
            r.name,
            r.collisions_per_second,
            r.events_per_second,
            r.simulated_time_per_wall_second,
            r.bytes_per_disk,
            r.events.pair_collisions,
            r.events.wall_hits,
            r.events.cell_crossings,
            r.list_rebuilds,
            r.events.stale_events
        );
        results.push(r);
    }
    if let Some(p) = a.out {
        atomic::write(&p, serde_json::to_string_pretty(&results)?.as_bytes())?;
    }
    Ok(EXIT_OK)
}
