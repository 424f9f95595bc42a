//! The one integration-test binary: engine physics, runs and their outputs, scene files.

mod checkpoint;
mod cli_run;
mod cli_theory;
mod common;
mod coverage;
mod crosscheck_finished;
mod engine_physics;
mod examples;
mod export;
mod extremes;
mod figures;
mod fuzz_scene;
mod inputs;
mod lammps;
mod lammps_mpi;
mod lammps_restart;
mod locks;
mod neighbour_lists;
mod observables;
mod outputs;
mod plan;
mod run_dir;
mod scenes;
mod sweep;
mod tradeoff;
mod usability;
