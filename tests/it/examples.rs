//! The programs in `crates/granclust/examples/` run as part of the suite (their sources are compiled in here),
//! and their numbers are checked against independent facts.

#[path = "../../crates/granclust/examples/run_and_report.rs"]
mod run_and_report;

#[path = "../../crates/granclust/examples/custom_observable.rs"]
mod custom_observable;

use crate::common::tmp;

#[test]
fn examples_run_a_scene_and_compute_a_custom_observable() {
    let out = tmp("example-run");
    let (nmax, nmax_err, sigma, sigma_err) = run_and_report::run(700, &out).unwrap();
    // A dense, cold cluster below close packing, and a wandering wider than independent disks'
    // (R_w/R)/√(2N) = 0.026 (the study's finding); both with finite error bars.
    assert!(nmax > 0.6 && nmax < 1.0 && nmax_err > 0.0, "{nmax} ± {nmax_err}");
    assert!(sigma > 0.026 && sigma_err > 0.0 && sigma_err < sigma, "{sigma} ± {sigma_err}");
    let z = custom_observable::coordination(&out, 1.1).unwrap();
    assert_eq!(z.len(), 601, "one value per snapshot");
    // Every disk has at most 6 neighbours within 1.1 d in a hard-disk packing (7 cannot fit:
    // 7 disks around one need a ring of radius 1/sin(π/7) = 1.15 d), so the mean is in [0, 6].
    assert!(z.iter().all(|&(_, c)| (0.0..=6.0).contains(&c)), "{z:?}");
    let mean = z.iter().map(|p| p.1).sum::<f64>() / z.len() as f64;
    assert!(mean > 1.5, "a cluster: many disks touch their neighbours, mean {mean}");
    // Cross-check against a brute-force O(N²) count on the last snapshot.
    let d = granclust::record::RunDir::load(&out).unwrap();
    let x = &d.frames.last().unwrap().0;
    let brute = (0..x.len())
        .map(|i| (0..x.len()).filter(|&j| j != i && (x[i][0] - x[j][0]).hypot(x[i][1] - x[j][1]) < 1.1).count())
        .sum::<usize>() as f64
        / x.len() as f64;
    assert_eq!(z.last().unwrap().1, brute);
}
