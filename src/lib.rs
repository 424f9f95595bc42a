//! granclust: event-driven simulation, observables, hydrostatic theory and LAMMPS
//! cross-validation for dense granular clusters of inelastic hard disks driven by a thermal
//! wall (Meerson, Díez-Minguito, Schwager & Pöschel, Granular Matter 2008).
#![warn(missing_docs)]

pub mod bench;
pub mod compare;
pub mod edmd;
pub mod error;
pub mod interrupt;
pub mod io;
pub mod lammps;
pub mod observe;
pub mod plot;
pub mod pool;
pub mod progress;
pub mod run;
pub mod scene;
pub mod study;
pub mod sweep;
pub mod theory;
