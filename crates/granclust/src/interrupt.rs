//! SIGINT and SIGTERM for long work: once installed, a signal sets a flag that runs poll at
//! safe points (a native run writes a checkpoint and stops; a LAMMPS run is stopped and its
//! output kept) instead of the process dying mid-write. `ctrlc` (with its `termination`
//! feature) is the small, well-kept crate for this; std has no portable signal handling.

use std::sync::Once;
use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);
static HANDLER: Once = Once::new();

/// Installs the handler (once per process; later calls do nothing; nothing at all once
/// [`leave_signals_to_host`] was called).
pub fn install() {
    HANDLER.call_once(|| {
        let _ = ctrlc::set_handler(|| REQUESTED.store(true, Ordering::SeqCst));
    });
}

/// For a host that keeps its own signal handlers (the Python module, whose Ctrl-C must stay
/// Python's KeyboardInterrupt): [`install`] becomes a no-op, and the host passes a signal on
/// with [`request`].
pub fn leave_signals_to_host() {
    HANDLER.call_once(|| {});
}

/// Asks running work to stop at its next safe point, as SIGINT would.
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Clears a request once the work it stopped has returned, so later work runs (a host that
/// handles signals itself calls it; a process the CLI runs ends instead).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}

/// Whether SIGINT or SIGTERM arrived.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
