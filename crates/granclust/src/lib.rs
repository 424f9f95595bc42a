//! granclust: event-driven simulation, observables, hydrostatic theory and LAMMPS
//! cross-validation for dense granular clusters of inelastic hard disks driven by a thermal
//! wall (Meerson, Díez-Minguito, Schwager & Pöschel, Granular Matter 2008).
//!
//! Everything the command line does is a library call. Run a scene and read the study's two
//! headline numbers with their error bars (the program `examples/run_and_report.rs`):
//!
//! ```
//! use granclust::run::{RunOptions, run_scene};
//! use granclust::scene::{Container, Scene};
//!
//! // The study's seed system (ε = 0.888, thermal wall), made small: N = 300 in R = 20 d.
//! let mut scene = Scene::default_scene();
//! scene.container = Container::Circle { radius: 20.0 };
//! scene.particles.n = 300;
//! scene.run.warmup = 200.0;
//! scene.run.production = 800.0;
//! scene.run.snapshot_interval = 5.0;
//! let scene = scene.validated()?;
//!
//! let out = tempfile::tempdir()?;
//! let report = run_scene(&scene, &RunOptions::new(out.path().join("run")))?;
//! let an = report.analysis.expect("a circle with snapshots is analysed");
//! println!(
//!     "n_max/n_c = {:.3} ± {:.3}, sigma/R = {:.4} ± {:.4}",
//!     an.n_max_over_nc_com_frame, an.n_max_over_nc_com_frame_error, an.com.sigma_over_r, an.com.sigma_over_r_error
//! );
//! assert!(an.n_max_over_nc_com_frame < 1.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The layers, from the bottom; a module imports only from those below it (no cycle: the
//! picture `farm-studio look` draws, or `cargo tree -p granclust` for the crates):
//!
//! 1. the engine crate [`granclust_engine`] (re-exported with the scene's constructors as
//!    [`edmd`]), and [`error`], [`interrupt`], [`pool`], [`progress`], [`io`] (atomic files,
//!    locks, the snapshot format, CSV tables);
//! 2. [`theory`] (hydrostatics and stability: no engine, no scene), then [`scene`], the only
//!    module that knows TOML (its `"auto"` neighbour rule reads the theory's profile);
//! 3. [`observe`] (statistics with error bars);
//! 4. [`record`]: every on-disk record as a typed read and write, verified on reading;
//! 5. [`plot`] and [`movie`] (figures), [`run`] (the native driver: engine, observers,
//!    checkpoints → a run directory), [`lammps`] (decks, runner, parsing → a run directory);
//! 6. [`compare`] (verdicts, model errors, wall pooling);
//! 7. [`plan`] (cost, the engine choice, the calibration it predicts from);
//! 8. [`crosscheck`] (request → runs → verdicts → report) and [`sweep`] (many runs, here or on
//!    Slurm);
//! 9. [`study`] (figures of sweeps, the trade-off, coverage, theory tables) and [`mod@bench`].
#![warn(missing_docs)]

pub mod bench;
pub mod compare;
pub mod cost;
pub mod crosscheck;
pub mod edmd;
pub mod error;
pub mod interrupt;
pub mod io;
pub mod lammps;
pub mod movie;
pub mod observe;
pub mod plan;
pub mod plot;
pub mod pool;
pub mod progress;
pub mod record;
pub mod run;
pub mod scene;
pub mod study;
pub mod sweep;
pub mod theory;
