//! Error bars that cover, tested: K = 32 independent seeds of a small cluster (N = 300 in
//! R = 20 d, production about 280 relaxation times) through the library's coverage study.
//! The coverage (spread over seeds / mean reported error) of a Gaussian estimate fluctuates by
//! about 1/√(2(K − 1)) = 0.127 at K = 32, so an honest error bar lies within 1 ± 2.5 × 0.127 =
//! [0.68, 1.32] with 99 % probability; the bars this replaced (h/k 13 times too small, σ 1.8
//! times) fail it.

use crate::common::tmp;
use granclust::scene::{Container, Scene};
use granclust::study::coverage::{CoverageOptions, coverage};

#[test]
fn error_bars_cover_the_spread_over_seeds() {
    let mut scene = Scene::default_scene();
    scene.container = Container::Circle { radius: 20.0 };
    scene.particles.n = 300;
    scene.run.warmup = 200.0;
    scene.run.production = 6000.0;
    scene.run.snapshot_interval = 5.0;
    let scene = scene.validated().unwrap();
    let out = tmp("coverage");
    let k = 32;
    let rows = coverage(&CoverageOptions {
        scene,
        seeds: k,
        out: out.to_path_buf(),
        jobs: 2,
        force: false,
        progress: false,
        pricing: granclust::cost::Pricing::Inside,
    })
    .unwrap();
    let half = 2.5 / (2.0 * (k as f64 - 1.0)).sqrt();
    let row = |q: &str| rows.iter().find(|r| r.quantity == q).unwrap_or_else(|| panic!("no row {q}"));
    for q in [
        "n_max_over_nc",
        "n_max_over_nc_com",
        "sigma_over_R",
        "relaxation_time",
        "kurtosis",
        "mean_temperature_over_T0",
        "energy_input_rate",
    ] {
        let r = row(q);
        assert_eq!(r.seeds, k, "{q}: every seed measured it");
        assert!(r.reliable_fraction >= 0.9, "{q}: runs this long call their bars reliable: {r:?}");
        assert!((r.coverage - 1.0).abs() <= half, "{q}: coverage {:.2} outside 1 ± {half:.2}: {r:?}", r.coverage);
    }
    // The profile's bins: most within the band K allows (a few of 100 may fall outside by chance).
    let bins: Vec<_> = rows.iter().filter(|r| r.quantity.starts_with("profile_") && r.seeds == k).collect();
    let outside = bins.iter().filter(|r| (r.coverage - 1.0).abs() > half).count();
    assert!(bins.len() >= 60 && outside * 20 <= bins.len(), "{outside} of {} bins outside 1 ± {half:.2}", bins.len());
    assert!(out.join("coverage.md").exists() && out.join("coverage.csv").exists());
}
