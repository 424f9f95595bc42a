//! The LAMMPS harness: parameter mapping, decks from scenes, running `lmp`, parsing its output.

pub mod checks;
pub mod deck;
pub mod params;
pub mod parse;
pub mod run;
pub mod runner;
pub mod segments;
