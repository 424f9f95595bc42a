//! Unit tests of the figures' helpers.

use super::fig3::theory_grid;

#[test]
fn the_theory_grid_stops_short_of_close_packing() {
    // Close packing at N = 1000; the log axis of data up to N = 950 runs to 950 × 1.3.
    let f = |n: usize| n as f64 / 1000.0;
    let g = theory_grid(100.0 / 1.3, 950.0 * 1.3, true, f);
    assert!(g.len() > 40 && g.len() < 60, "{}", g.len());
    assert!(g.iter().all(|&n| f(n as usize) < 0.98) && *g.last().unwrap() > 900.0, "{g:?}");
    // Far from close packing: all 60 points, up to the axis's end.
    let g = theory_grid(0.0, 500.0, false, f);
    assert_eq!((g.len(), g[59]), (60, 500.0));
}
