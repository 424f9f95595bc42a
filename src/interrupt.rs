//! SIGINT and SIGTERM for long work: once installed, a signal sets a flag that runs poll at
//! safe points (a native run writes a checkpoint and stops; a LAMMPS run is stopped and its
//! output kept) instead of the process dying mid-write. `ctrlc` (with its `termination`
//! feature) is the small, well-kept crate for this; std has no portable signal handling.

use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

/// Installs the handler (once per process; later calls do nothing).
pub fn install() {
    HANDLER.call_once(|| {
        let _ = ctrlc::set_handler(|| REQUESTED.store(true, Ordering::SeqCst));
    });
}

/// Whether SIGINT or SIGTERM arrived.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
