//! The engine's example runs as a test: elastic disks behind a thermal wall equilibrate at T0.

#[path = "../examples/thermal_gas.rs"]
mod thermal_gas;

#[test]
fn elastic_disks_behind_a_thermal_wall_equilibrate_at_t0() {
    // 400 disks in R = 20 (area fraction 0.25) from T = 0.2: the wall heats them to T0 within
    // ~50 time units. Over the second half of 400 the kinetic energy per disk (2 · T/2) is T0;
    // with ~200 samples correlated over ~5 time units its mean scatters by ~1 %, the 4 %
    // tolerance is four of those.
    let e = thermal_gas::mean_energy_per_disk(400, 20.0, 400.0).unwrap();
    assert!((e - 1.0).abs() < 0.04, "kinetic energy per disk {e} T0, expected 1");
}
