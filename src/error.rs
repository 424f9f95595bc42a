//! Typed errors of the library: scene validation, engine failures, file formats.

use std::path::PathBuf;

/// A scene that cannot be run, with the key, the offending value and what is allowed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SceneError {
    /// The TOML text itself does not parse.
    #[error("scene is not valid TOML: {0}")]
    Syntax(String),
    /// A key that no section knows.
    #[error("scene key `{key}` is unknown; allowed here: {allowed}")]
    UnknownKey {
        /// Full dotted key.
        key: String,
        /// Comma-separated list of the keys valid at that place.
        allowed: String,
    },
    /// A key is present but its value is not acceptable.
    #[error("scene key `{key}` = {value}: {allowed}")]
    BadValue {
        /// Full dotted key.
        key: String,
        /// The value as the user wrote it.
        value: String,
        /// What would be valid.
        allowed: String,
    },
    /// A required key is missing.
    #[error("scene key `{key}` is missing: {allowed}")]
    Missing {
        /// Full dotted key.
        key: String,
        /// What it should hold.
        allowed: String,
    },
    /// A `--set key=value` override that is not of that form.
    #[error("override `{0}` is not of the form key=value (e.g. particles.n=2761)")]
    BadOverride(String),
}

/// Failures of the event-driven engine.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// Simulated time stalls while events keep coming: inelastic collapse.
    #[error(
        "inelastic collapse at t = {time}: {events} events advanced simulated time by only {advance:e} \
         (< {threshold:e}); enable the TC model (e.g. --set collisions.tc=1e-4) or raise collisions.restitution"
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
    /// An invariant check failed.
    #[error("invariant violated at t = {time}: {what}")]
    Invariant {
        /// Simulated time.
        time: f64,
        /// Description.
        what: String,
    },
}

/// Failures reading or writing the crate's own file formats.
#[derive(Debug, thiserror::Error)]
pub enum FormatError {
    /// Underlying I/O failure.
    #[error("{path}: {error}")]
    Io {
        /// File concerned.
        path: PathBuf,
        /// The I/O error (shown in the message, so deliberately not a `source`: error chains
        /// would print it twice).
        error: std::io::Error,
    },
    /// The file is not of the expected format or is damaged.
    #[error("{path}: {what}")]
    Corrupt {
        /// File concerned.
        path: PathBuf,
        /// Description.
        what: String,
    },
}

/// Failures of the steady-state analysis.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// Not enough data after the transient.
    #[error("too little data to analyse: {0}")]
    TooShort(String),
    /// The input directory is not a finished run.
    #[error("{0}")]
    NotARun(String),
}

/// Failures of the theory solvers.
#[derive(Debug, thiserror::Error)]
pub enum TheoryError {
    /// Inputs outside what the theory accepts.
    #[error("{0}")]
    Input(String),
    /// A solver did not converge.
    #[error("theory solver failed: {0}")]
    Numerics(String),
}
