//! Every record granclust keeps on disk, as a serde type with its read and write: a run's
//! summary, time series, checkpoint, identity and README, a finished run directory read back
//! with its checksums verified, and the engine kind every record names. Readers here refuse a
//! damaged or mixed file the same way for every caller (analysis, export, movie, snapshot,
//! cross-check, Python). Nothing here runs an engine or plans a run.

pub mod calibration;
pub mod checkpoint;
pub mod crosscheck;
pub mod identity;
pub mod model_errors;
pub mod readme;
pub mod run_dir;
pub mod series;
pub mod summary;
pub mod tradeoff;
pub mod verdict;
pub mod wall_runs;

pub use checkpoint::RunCheckpoint;
pub use run_dir::RunDir;
pub use summary::{Status, Summary};

use serde::{Deserialize, Serialize};
use std::fmt;

/// Which simulator a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EngineKind {
    /// The native event-driven engine.
    #[default]
    Native,
    /// LAMMPS (soft Hookean disks).
    Lammps,
}

impl fmt::Display for EngineKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            EngineKind::Native => "native",
            EngineKind::Lammps => "lammps",
        })
    }
}
