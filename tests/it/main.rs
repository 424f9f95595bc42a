//! The one integration-test binary: engine physics, runs and their outputs, scene files.

mod checkpoint;
mod cli_run;
mod cli_theory;
mod common;
mod engine_physics;
mod fuzz_scene;
mod lammps;
mod observables;
mod scenes;
mod sweep;
mod tradeoff;
