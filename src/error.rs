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

/// Any failure of the library's higher layers (runs, run directories, LAMMPS runs, sweeps,
/// studies): the typed errors of the layers below, a run stopped by a signal, or a one-line
/// message that names what was wrong (built with [`fail!`](crate::fail) and
/// [`err!`](crate::err)). Every variant's message is complete on its own: context added with
/// [`ResultExt::context`] is prefixed to it, and no variant exposes a `source`, so printing an
/// error never repeats a cause.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scene that cannot be run.
    #[error(transparent)]
    Scene(#[from] SceneError),
    /// The engine failed.
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// A file of the crate's own formats.
    #[error(transparent)]
    Format(#[from] FormatError),
    /// The steady-state analysis.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The theory solvers.
    #[error(transparent)]
    Theory(#[from] TheoryError),
    /// A figure.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// A LAMMPS run.
    #[error(transparent)]
    Lammps(#[from] crate::lammps::runner::RunError),
    /// A sweep's files.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    /// A run stopped by SIGINT/SIGTERM (or a requested stop time) after its checkpoint was written.
    #[error(
        "interrupted at t = {time}: checkpoint written to {path}; continue with `granclust run --resume --out {dir}`"
    )]
    Interrupted {
        /// Simulated time reached.
        time: f64,
        /// The checkpoint.
        path: String,
        /// The run directory.
        dir: String,
    },
    /// A LAMMPS run stopped by SIGINT/SIGTERM after LAMMPS wrote a restart file.
    #[error(
        "LAMMPS interrupted at t = {time}: restart file at t = {restart_time} in {dir}; continue with `granclust lammps-run --resume --out {dir}`"
    )]
    LammpsInterrupted {
        /// Simulated time of the last row written.
        time: f64,
        /// Simulated time of the restart file a resume continues from.
        restart_time: f64,
        /// The run directory.
        dir: String,
    },
    /// Another process writes the output directory (its lock, `.granclust.lock`, says who).
    #[error("{dir} is in use by {holder}{hint}")]
    InUse {
        /// The directory.
        dir: String,
        /// Who holds it: `granclust pid N on HOST since T`.
        holder: String,
        /// What to do about it, if anything (starts with a space or is empty).
        hint: String,
    },
    /// A reader met a directory that another process is still writing.
    #[error("{dir} is in progress ({holder} is writing it): wait for it to finish{hint}")]
    InProgress {
        /// The directory.
        dir: String,
        /// Who writes it.
        holder: String,
        /// How to look at it anyway, if there is a way (starts with `, ` or is empty).
        hint: String,
    },
    /// A one-line message naming what was wrong.
    #[error("{0}")]
    Message(String),
    /// Context (a file, a run) in front of an error.
    #[error("{what}: {inner}")]
    Context {
        /// What was being done or read.
        what: String,
        /// The error (its message follows the context).
        inner: Box<Error>,
    },
}

impl Error {
    /// The error under any context prefixes.
    pub fn root(&self) -> &Error {
        match self {
            Error::Context { inner, .. } => inner.root(),
            e => e,
        }
    }

    /// Whether a signal (or a requested stop) ended the work after a checkpoint.
    pub fn is_interrupted(&self) -> bool {
        matches!(self.root(), Error::Interrupted { .. } | Error::LammpsInterrupted { .. })
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Error {
        Error::Message(e.to_string())
    }
}

impl From<serde_json::Error> for Error {
    fn from(e: serde_json::Error) -> Error {
        Error::Message(format!("JSON: {e}"))
    }
}

impl From<csv::Error> for Error {
    fn from(e: csv::Error) -> Error {
        Error::Message(format!("CSV: {e}"))
    }
}

/// `Result` with the library's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Adds context (what was being done, which file) in front of an error.
pub trait ResultExt<T> {
    /// Prefixes `what: ` to the error.
    fn context(self, what: impl std::fmt::Display) -> Result<T>;
    /// Prefixes the lazily built `what: ` to the error.
    fn with_context<S: std::fmt::Display>(self, what: impl FnOnce() -> S) -> Result<T>;
}

impl<T, E: Into<Error>> ResultExt<T> for std::result::Result<T, E> {
    fn context(self, what: impl std::fmt::Display) -> Result<T> {
        self.map_err(|e| Error::Context { what: what.to_string(), inner: Box::new(e.into()) })
    }
    fn with_context<S: std::fmt::Display>(self, what: impl FnOnce() -> S) -> Result<T> {
        self.map_err(|e| Error::Context { what: what().to_string(), inner: Box::new(e.into()) })
    }
}

/// Returns early with an [`Error::Message`] built like `format!`.
#[macro_export]
macro_rules! fail {
    ($($arg:tt)*) => {
        return Err($crate::error::Error::Message(format!($($arg)*)))
    };
}

/// An [`Error::Message`] built like `format!`.
#[macro_export]
macro_rules! err {
    ($($arg:tt)*) => {
        $crate::error::Error::Message(format!($($arg)*))
    };
}
