//! Load a finished run directory and compute an observable granclust does not: the mean
//! coordination number of the disks (neighbours closer than 1.1 d) in each snapshot, which
//! rises towards 6 as the cluster's core approaches hexagonal close packing.
//!
//! `cargo run --release --example custom_observable -- DIR` (a `granclust run` output).

use granclust::record::RunDir;

/// Neighbours closer than `cutoff` (in d) per disk, averaged over the disks, for each snapshot
/// of the run in `dir`: (snapshot time, mean coordination number).
pub fn coordination(dir: &std::path::Path, cutoff: f64) -> Result<Vec<(f64, f64)>, granclust::error::Error> {
    let run = RunDir::load(dir)?;
    let c2 = (cutoff * run.diameter).powi(2);
    let mut out = vec![];
    for (t, (x, _v)) in run.frame_times.iter().zip(&run.frames) {
        // A cell list of width `cutoff` makes this O(N) per snapshot.
        let w = cutoff * run.diameter;
        let m = ((2.0 * run.radius / w).floor() as usize).max(1);
        let cell = |p: &[f64; 2]| {
            let cx = (((p[0] + run.radius) / w) as usize).min(m - 1);
            let cy = (((p[1] + run.radius) / w) as usize).min(m - 1);
            (cx, cy)
        };
        let mut cells: Vec<Vec<usize>> = vec![vec![]; m * m];
        for (i, p) in x.iter().enumerate() {
            let (cx, cy) = cell(p);
            cells[cy * m + cx].push(i);
        }
        let mut contacts = 0usize;
        for (i, p) in x.iter().enumerate() {
            let (cx, cy) = cell(p);
            for ny in cy.saturating_sub(1)..=(cy + 1).min(m - 1) {
                for nx in cx.saturating_sub(1)..=(cx + 1).min(m - 1) {
                    for &j in &cells[ny * m + nx] {
                        let q = &x[j];
                        if j != i && (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) < c2 {
                            contacts += 1;
                        }
                    }
                }
            }
        }
        out.push((*t, contacts as f64 / x.len() as f64));
    }
    Ok(out)
}

#[allow(dead_code)]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args().nth(1).ok_or("usage: custom_observable DIR (a granclust run directory)")?;
    let z = coordination(std::path::Path::new(&dir), 1.1)?;
    let mean = z.iter().map(|p| p.1).sum::<f64>() / z.len() as f64;
    for (t, c) in z.iter().step_by((z.len() / 10).max(1)) {
        println!("t = {t:8.1}: mean coordination {c:.3}");
    }
    println!("mean over {} snapshots: {mean:.3} neighbours within 1.1 d", z.len());
    Ok(())
}
