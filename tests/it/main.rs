//! The one integration-test binary: engine physics, runs and their outputs, scene files.

mod common;
mod engine_physics;
