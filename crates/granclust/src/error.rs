//! Typed errors of the library, each of one [`ErrorKind`] (bad input, I/O, damaged data, the
//! engine, LAMMPS missing or failing, an interrupt, a directory in use, a failed tool or
//! solver), carried through every layer without being flattened to text, so that a sweep, a
//! script or the Python module can tell a refused input from a full disk or a LAMMPS crash.
//!
//! Messages name what was wrong (the key or option, the value, what is allowed). Options of a
//! library call are named through [`opt`] and [`switch`], which render them as the front end
//! in use spells them (`--seeds 8` and `--force` on the command line, `seeds=8` and
//! `force=True` in Python; [`set_frontend`]).

use std::path::PathBuf;
use std::sync::atomic::{AtomicU8, Ordering};

pub use granclust_engine::EngineError;

/// What kind of failure an [`Error`] is: what a caller can do about it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorKind {
    /// A scene key, an option or a combination of them that cannot be run: fix the input.
    Input,
    /// A file or directory that cannot be read or written (missing, permissions, a full disk).
    Io,
    /// Data on disk that is damaged, incomplete, of another run or not of the format expected.
    Damaged,
    /// The engine failed: inelastic collapse, a non-finite state, a violated invariant.
    Engine,
    /// LAMMPS is not installed, or the binary named does not run.
    LammpsMissing,
    /// LAMMPS ran and failed (or stopped at its time limit).
    Lammps,
    /// A signal, or a requested stop, ended the work after its checkpoint was written.
    Interrupted,
    /// Another process holds the directory, or is still writing it.
    InUse,
    /// A numerical solver, or an outside tool (ffmpeg, sbatch), failed.
    Failed,
}

impl ErrorKind {
    /// The kind's name as the Python module's exception classes and JSON reports spell it.
    pub fn name(&self) -> &'static str {
        match self {
            ErrorKind::Input => "input",
            ErrorKind::Io => "io",
            ErrorKind::Damaged => "damaged",
            ErrorKind::Engine => "engine",
            ErrorKind::LammpsMissing => "lammps_missing",
            ErrorKind::Lammps => "lammps",
            ErrorKind::Interrupted => "interrupted",
            ErrorKind::InUse => "in_use",
            ErrorKind::Failed => "failed",
        }
    }
}

/// Who is calling the library: how its messages spell options.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Frontend {
    /// The `granclust` command line: `--seeds 8`, `--force`.
    Cli,
    /// The Python module: `seeds=8`, `force=True`.
    Python,
}

static FRONTEND: AtomicU8 = AtomicU8::new(0);

/// Sets how the process's messages spell options (the command line unless told otherwise;
/// the Python module sets [`Frontend::Python`] when it is imported).
pub fn set_frontend(f: Frontend) {
    FRONTEND.store(f as u8, Ordering::Relaxed);
}

/// The front end messages are rendered for.
pub fn frontend() -> Frontend {
    if FRONTEND.load(Ordering::Relaxed) == Frontend::Python as u8 { Frontend::Python } else { Frontend::Cli }
}

/// An option that takes a value (`name` in snake_case), as the front end spells it:
/// `--name` on the command line, `name` in Python. `opt("seeds")` in a message reads
/// "--seeds = 3: allowed …" or "seeds = 3: allowed …".
pub fn opt(name: &str) -> String {
    opt_for(frontend(), name)
}

/// A yes/no option as the front end turns it on: `--force` on the command line, `force=True`
/// in Python.
pub fn switch(name: &str) -> String {
    switch_for(frontend(), name)
}

/// How to continue an interrupted native run in `dir`, as the front end says it.
pub fn resume_run_hint(dir: &str) -> String {
    match frontend() {
        Frontend::Cli => format!("`granclust run --resume --out {dir}`"),
        Frontend::Python => format!("`granclust.resume({dir:?})`"),
    }
}

/// How to continue an interrupted LAMMPS run in `dir`.
pub fn resume_lammps_hint(dir: &str) -> String {
    match frontend() {
        Frontend::Cli => format!("`granclust lammps-run --resume --out {dir}`"),
        Frontend::Python => format!("`granclust.lammps_run(out={dir:?}, resume=True)`"),
    }
}

fn opt_for(f: Frontend, name: &str) -> String {
    match f {
        Frontend::Cli => format!("--{}", name.replace('_', "-")),
        Frontend::Python => name.replace('-', "_"),
    }
}

fn switch_for(f: Frontend, name: &str) -> String {
    match f {
        Frontend::Cli => format!("--{}", name.replace('_', "-")),
        Frontend::Python => format!("{}=True", name.replace('-', "_")),
    }
}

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

/// A figure that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("figure {path}: {what}")]
pub struct PlotError {
    /// Output file.
    pub path: String,
    /// What went wrong.
    pub what: String,
}

/// Errors of a sweep plan.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A command-line value is outside what is allowed.
    #[error("{flag} = {value:?}: {allowed}")]
    BadFlag {
        /// The flag.
        flag: &'static str,
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The directory holds a sweep of another scene.
    #[error(
        "{dir} holds a sweep of another scene (its sweep.json differs in {what}); choose another {} or pass {} to start afresh",
        opt("out"),
        switch("force")
    )]
    OtherScene {
        /// The directory.
        dir: String,
        /// What differs.
        what: String,
    },
    /// sweep.json is unreadable.
    #[error("{path}: not a granclust sweep plan: {why}")]
    BadPlan {
        /// The file.
        path: String,
        /// Why.
        why: String,
    },
    /// File system.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The error (in the message, so not a `source`).
        error: std::io::Error,
    },
    /// A run's summary.json is unreadable.
    #[error("{path}: not a granclust run summary: {why}")]
    BadSummary {
        /// The file.
        path: String,
        /// Why.
        why: String,
    },
}

/// Why a LAMMPS run did not finish.
#[derive(Debug, thiserror::Error)]
pub enum LammpsError {
    /// No binary.
    #[error("LAMMPS not found: no `{name}` on PATH (install Debian's `lammps` package or pass {lmp} PATH)", name = .0, lmp = opt("lmp"))]
    NotFound(String),
    /// The binary the user named is missing or does not run.
    #[error("LAMMPS not found: {lmp} {path}: {why}", lmp = opt("lmp"), path = .0, why = .1)]
    Explicit(String, String),
    /// `--np` above 1 without an MPI launcher.
    #[error(
        "{np} {k}: no `mpirun` on PATH (Debian: openmpi-bin, which the `lammps` package brings); use {np} 1 for a serial run",
        np = opt("np"),
        k = .0
    )]
    NoMpirun(u32),
    /// Could not start it.
    #[error("cannot start {0}: {1}")]
    Spawn(String, std::io::Error),
    /// It failed.
    #[error("LAMMPS exited with {status}: {last_error}")]
    Failed {
        /// Exit status.
        status: String,
        /// The last `ERROR` line it printed, or its last line.
        last_error: String,
    },
    /// It ran out of time. With `restart` set, it stopped itself and wrote a restart file.
    #[error("LAMMPS stopped after the time limit of {limit} s{}", if *.restart { " and wrote a restart file" } else { "; its partial output is kept" })]
    TimeLimit {
        /// The limit, in wall-clock seconds.
        limit: f64,
        /// Whether LAMMPS wrote a restart file on stopping (exit status 3 of the deck).
        restart: bool,
    },
    /// The user pressed Ctrl-C (or SIGTERM arrived).
    #[error("LAMMPS interrupted (Ctrl-C or SIGTERM){}", if *.restart { " and wrote a restart file" } else { "; its partial output is kept" })]
    Interrupted {
        /// Whether LAMMPS wrote a restart file on stopping.
        restart: bool,
    },
}

/// Any failure of the library's higher layers (runs, run directories, LAMMPS runs, sweeps,
/// studies): the typed errors of the layers below, a run stopped by a signal, or a one-line
/// message of one kind. Every variant's message is complete on its own: context added with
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
    Plot(#[from] PlotError),
    /// A LAMMPS run.
    #[error(transparent)]
    Lammps(#[from] LammpsError),
    /// A sweep's files.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A run stopped by SIGINT/SIGTERM (or a requested stop time) after its checkpoint was written.
    #[error("interrupted at t = {time}: checkpoint written to {path}; continue with {}", resume_run_hint(dir))]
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
        "LAMMPS interrupted at t = {time}: restart file at t = {restart_time} in {dir}; continue with {}",
        resume_lammps_hint(dir)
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
    /// An input the library refuses, in one line naming the key or option, the value and what
    /// is allowed (built with [`fail!`](crate::fail) and [`err!`](crate::err)).
    #[error("{0}")]
    Input(String),
    /// Data on disk that is damaged, incomplete, of another run or of another format (built with
    /// [`damaged!`](crate::damaged)).
    #[error("{0}")]
    Damaged(String),
    /// A file-system failure without a path of the crate's own formats to name.
    #[error("{0}")]
    Io(std::io::Error),
    /// An outside tool or a numerical method failed (built with [`failed!`](crate::failed)).
    #[error("{0}")]
    Failed(String),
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
        self.kind() == ErrorKind::Interrupted
    }

    /// What kind of failure it is (of the error under any context).
    pub fn kind(&self) -> ErrorKind {
        match self.root() {
            Error::Scene(_) | Error::Input(_) => ErrorKind::Input,
            Error::Engine(_) => ErrorKind::Engine,
            Error::Format(FormatError::Io { .. }) | Error::Io(_) | Error::Plot(_) => ErrorKind::Io,
            Error::Format(FormatError::Corrupt { .. }) | Error::Damaged(_) => ErrorKind::Damaged,
            Error::Analysis(_) => ErrorKind::Input,
            Error::Theory(TheoryError::Input(_)) => ErrorKind::Input,
            Error::Theory(TheoryError::Numerics(_)) | Error::Failed(_) => ErrorKind::Failed,
            Error::Lammps(LammpsError::NotFound(_) | LammpsError::Explicit(..)) => ErrorKind::LammpsMissing,
            Error::Lammps(LammpsError::NoMpirun(_)) => ErrorKind::Input,
            Error::Lammps(LammpsError::Interrupted { .. }) => ErrorKind::Interrupted,
            Error::Lammps(_) => ErrorKind::Lammps,
            Error::Sweep(SweepError::BadFlag { .. } | SweepError::OtherScene { .. }) => ErrorKind::Input,
            Error::Sweep(SweepError::Io { .. }) => ErrorKind::Io,
            Error::Sweep(SweepError::BadPlan { .. } | SweepError::BadSummary { .. }) => ErrorKind::Damaged,
            Error::Interrupted { .. } | Error::LammpsInterrupted { .. } => ErrorKind::Interrupted,
            Error::InUse { .. } | Error::InProgress { .. } => ErrorKind::InUse,
            Error::Context { .. } => unreachable!("root() is under every context"),
        }
    }
}

impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Error {
        Error::Io(e)
    }
}

/// JSON the library could not read as the record it expected (writing its own records does
/// not fail): damaged data.
impl From<serde_json::Error> for Error {
    fn from(e: serde_json::Error) -> Error {
        match e.classify() {
            serde_json::error::Category::Io => Error::Io(e.into()),
            _ => Error::Damaged(format!("JSON: {e}")),
        }
    }
}

/// A CSV table the library could not read or write.
impl From<csv::Error> for Error {
    fn from(e: csv::Error) -> Error {
        if e.is_io_error() {
            match e.into_kind() {
                csv::ErrorKind::Io(io) => Error::Io(io),
                k => Error::Damaged(format!("CSV: {k:?}")),
            }
        } else {
            Error::Damaged(format!("CSV: {e}"))
        }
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

/// Returns early with an [`Error::Input`] built like `format!`.
#[macro_export]
macro_rules! fail {
    ($($arg:tt)*) => {
        return Err($crate::error::Error::Input(format!($($arg)*)))
    };
}

/// An [`Error::Input`] built like `format!`.
#[macro_export]
macro_rules! err {
    ($($arg:tt)*) => {
        $crate::error::Error::Input(format!($($arg)*))
    };
}

/// An [`Error::Damaged`] built like `format!`: data on disk that cannot be read as what it
/// claims to be.
#[macro_export]
macro_rules! damaged {
    ($($arg:tt)*) => {
        $crate::error::Error::Damaged(format!($($arg)*))
    };
}

/// An [`Error::Failed`] built like `format!`: an outside tool or a solver failed.
#[macro_export]
macro_rules! failed {
    ($($arg:tt)*) => {
        $crate::error::Error::Failed(format!($($arg)*))
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_are_spelt_as_each_front_end_takes_them() {
        assert_eq!(opt_for(Frontend::Cli, "trail_frames"), "--trail-frames");
        assert_eq!(opt_for(Frontend::Python, "trail_frames"), "trail_frames");
        assert_eq!(switch_for(Frontend::Cli, "force"), "--force");
        assert_eq!(switch_for(Frontend::Python, "force"), "force=True");
        // The process default is the command line (the Python module switches it at import).
        assert_eq!(frontend(), Frontend::Cli);
        assert_eq!(opt("seeds"), "--seeds");
    }

    #[test]
    fn every_error_has_the_kind_of_the_error_under_its_context() {
        let e = Error::Context { what: "reading x".into(), inner: Box::new(Error::Damaged("bad".into())) };
        assert_eq!(e.kind(), ErrorKind::Damaged);
        assert_eq!(e.to_string(), "reading x: bad");
        let io = Error::from(std::io::Error::new(std::io::ErrorKind::StorageFull, "disk full"));
        assert_eq!(io.kind(), ErrorKind::Io);
        assert_eq!(Error::from(SceneError::BadOverride("x".into())).kind(), ErrorKind::Input);
        assert_eq!(Error::from(LammpsError::NotFound("lmp".into())).kind(), ErrorKind::LammpsMissing);
        let failed = LammpsError::Failed { status: "1".into(), last_error: "ERROR".into() };
        assert_eq!(Error::from(failed).kind(), ErrorKind::Lammps);
        let stop = Error::Interrupted { time: 1.0, path: "c".into(), dir: "d".into() };
        assert!(stop.is_interrupted() && stop.kind() == ErrorKind::Interrupted);
        let collapse = EngineError::Collapse { time: 1.0, events: 10, advance: 0.0, threshold: 1e-9 };
        assert_eq!(Error::from(collapse).kind(), ErrorKind::Engine);
        let json: Result<serde_json::Value, _> = serde_json::from_str("{");
        assert_eq!(Error::from(json.unwrap_err()).kind(), ErrorKind::Damaged);
    }
}
