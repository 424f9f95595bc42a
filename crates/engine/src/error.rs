//! The engine's failures: inelastic collapse, a non-finite state, a placement that cannot be
//! made, a checkpoint that does not fit, a violated invariant.

/// Failures of the event-driven engine.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// Simulated time stalls while events keep coming: inelastic collapse.
    #[error(
        "inelastic collapse at t = {time}: {events} events advanced simulated time by only {advance:e} \
         (< {threshold:e}); enable the TC model (scene key collisions.tc, e.g. 1e-4) or raise collisions.restitution"
    )]
    Collapse {
        /// Simulated time at detection.
        time: f64,
        /// Events in the detection window.
        events: u64,
        /// Simulated time advanced over the window.
        advance: f64,
        /// The threshold it fell below.
        threshold: f64,
    },
    /// A NaN or infinity appeared in a particle's state.
    #[error("non-finite state of particle {particle} at t = {time}: {what}")]
    NonFinite {
        /// Particle index.
        particle: usize,
        /// Simulated time.
        time: f64,
        /// Description.
        what: String,
    },
    /// The initial placement could not be made.
    #[error("initial placement failed: {0}")]
    Placement(String),
    /// A checkpoint's engine state does not fit the scene or is inconsistent.
    #[error("checkpoint cannot be restored: {0}")]
    Checkpoint(String),
    /// A checkpoint written in the other way of finding neighbours than the scene's (a scene
    /// whose `engine.neighbours = "auto"` resolves differently in another version).
    #[error(
        "checkpoint cannot be restored: it was written with {} and the scene uses {} (engine.neighbours)",
        if *lists_in_checkpoint { "neighbour lists" } else { "cells" },
        if *lists_in_checkpoint { "cells" } else { "neighbour lists" }
    )]
    NeighbourMode {
        /// Whether the checkpoint holds neighbour lists.
        lists_in_checkpoint: bool,
    },
    /// An invariant check failed.
    #[error("invariant violated at t = {time}: {what}")]
    Invariant {
        /// Simulated time.
        time: f64,
        /// Description.
        what: String,
    },
}
