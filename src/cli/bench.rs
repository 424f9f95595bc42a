//! `granclust bench`: the engine's speed on the standard cases, printed and saved as JSON.

use super::EXIT_OK;
use anyhow::Result;
use granclust::bench::{run_case, standard_cases};
use granclust::io::atomic;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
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
}

pub fn run(a: BenchArgs) -> Result<u8> {
    if !(a.scale > 0.0 && a.scale <= 100.0) {
        anyhow::bail!("--scale = {}: must be in (0, 100]", a.scale);
    }
    let mut results = vec![];
    for case in standard_cases(a.scale) {
        if a.only.as_ref().is_some_and(|o| !case.name.contains(o.as_str())) {
            continue;
        }
        eprintln!("granclust bench: {} ...", case.name);
        let r = run_case(&case)?;
        println!(
            "{:<36} {:>10.3e} collisions/s {:>10.3e} events/s {:>10.2} time units/s  (collisions {}, wall hits {}, cell crossings {}, stale {})",
            r.name,
            r.collisions_per_second,
            r.events_per_second,
            r.simulated_time_per_wall_second,
            r.events.pair_collisions,
            r.events.wall_hits,
            r.events.cell_crossings,
            r.events.stale_events
        );
        results.push(r);
    }
    if let Some(p) = a.out {
        atomic::write(&p, serde_json::to_string_pretty(&results)?.as_bytes())?;
    }
    Ok(EXIT_OK)
}
