//! Running `lmp` with std::process: find it, stream its progress, stop it on a time limit,
//! keep whatever it wrote when it fails.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Why a LAMMPS run did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// No binary.
    #[error("LAMMPS not found: no `{0}` on PATH (install Debian's `lammps` package or pass --lmp PATH)")]
    NotFound(String),
    /// The binary the user named is missing or does not run.
    #[error("LAMMPS not found: --lmp {0}: {1}")]
    Explicit(String, String),
    /// `--np` above 1 without an MPI launcher.
    #[error(
        "--np {0}: no `mpirun` on PATH (Debian: openmpi-bin, which the `lammps` package brings); use --np 1 for a serial run"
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
    /// It ran out of time.
    #[error("LAMMPS stopped after the time limit of {0} s; its partial output is kept")]
    TimeLimit(f64),
    /// The user pressed Ctrl-C.
    #[error("LAMMPS interrupted (Ctrl-C); its partial output is kept")]
    Interrupted,
}

/// Catches Ctrl-C (SIGINT/SIGTERM) for the rest of the process, so that a LAMMPS run can be
/// stopped and its partial output converted instead of the whole program dying.
pub fn catch_interrupts() {
    crate::interrupt::install();
}

/// Finds `lmp`: an explicit path (which must exist and run: `lmp -h` is tried), else the PATH.
pub fn find(explicit: Option<&Path>) -> Result<PathBuf, RunError> {
    if let Some(p) = explicit {
        let name = p.display().to_string();
        if !p.is_file() {
            return Err(RunError::Explicit(name, "no such file".into()));
        }
        let tried = Command::new(p)
            .arg("-h")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .current_dir(std::env::temp_dir())
            .status();
        return match tried {
            Ok(s) if s.success() => Ok(p.to_path_buf()),
            Ok(s) => Err(RunError::Explicit(name, format!("`{} -h` exited with {s}; is it LAMMPS?", p.display()))),
            Err(e) => Err(RunError::Explicit(name, format!("cannot run it: {e}"))),
        };
    }
    on_path("lmp").ok_or_else(|| RunError::NotFound("lmp".into()))
}

/// The first file called `name` in a directory of PATH.
pub fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    std::env::split_paths(&path).map(|d| d.join(name)).find(|c| c.is_file())
}

/// `mpirun -np N LMP`, Open MPI's launcher (Debian's `lammps` is linked against Open MPI and
/// brings `openmpi-bin`): allowed to run as root (Open MPI refuses root unless told, through
/// its documented `OMPI_ALLOW_RUN_AS_ROOT` pair of variables), and `--oversubscribe` when
/// the ranks outnumber the cores here and no Slurm allocation says how many slots there are.
/// Inside a Slurm job Open MPI takes its slots from the allocation (`--ntasks`).
fn mpirun(n: u32, lmp: &Path) -> Result<Command, RunError> {
    let launcher = on_path("mpirun").ok_or(RunError::NoMpirun(n))?;
    let mut c = Command::new(launcher);
    c.args(["-np", &n.to_string()]);
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get()) as u32;
    if n > cores && std::env::var_os("SLURM_JOB_ID").is_none() {
        c.arg("--oversubscribe");
    }
    c.env("OMPI_ALLOW_RUN_AS_ROOT", "1").env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
    // Idle ranks yield the core instead of spinning, so that on a machine shared with other
    // work a spinning rank does not starve the rank it waits for (seen: a 2-rank test beside
    // another 2-rank test on 2 cores ran about 5x slower than the same run's expected time
    // alone; the setting's own effect was not measured separately).
    if std::env::var_os("OMPI_MCA_mpi_yield_when_idle").is_none() {
        c.env("OMPI_MCA_mpi_yield_when_idle", "1");
    }
    c.arg(lmp);
    Ok(c)
}

/// Seconds LAMMPS spent inside its `run` loops (the sum of the "Loop time of X on ..." lines
/// of `dir/log.lammps`): the cost of time stepping without start-up, reading and set-up.
pub fn loop_seconds(dir: &Path) -> Option<f64> {
    let text = std::fs::read_to_string(dir.join("log.lammps")).ok()?;
    let times: Vec<f64> = text
        .lines()
        .filter_map(|l| l.strip_prefix("Loop time of "))
        .filter_map(|rest| rest.split_whitespace().next()?.parse::<f64>().ok())
        .collect();
    (!times.is_empty()).then(|| times.iter().sum())
}

/// Runs `in.granclust` in `dir`, calling `progress(step)` for every thermo line, optionally
/// through `mpirun -np N`. Returns the wall-clock seconds.
pub fn run(
    lmp: &Path,
    dir: &Path,
    np: Option<u32>,
    time_limit: Option<f64>,
    progress: impl FnMut(u64),
) -> Result<f64, RunError> {
    run_input(lmp, dir, "in.granclust", np, time_limit, progress).map(|(s, _)| s)
}

/// Runs the input script `input` in `dir`; returns the wall-clock seconds and the lines
/// LAMMPS printed that start with `GRANCLUST_RESULT`.
pub fn run_input(
    lmp: &Path,
    dir: &Path,
    input: &str,
    np: Option<u32>,
    time_limit: Option<f64>,
    mut progress: impl FnMut(u64),
) -> Result<(f64, Vec<String>), RunError> {
    let mut cmd = match np {
        Some(n) if n > 1 => mpirun(n, lmp)?,
        _ => Command::new(lmp),
    };
    cmd.args(["-in", input, "-log", "log.lammps"]).current_dir(dir).stdout(Stdio::piped()).stderr(Stdio::piped());
    cmd.env("OMP_NUM_THREADS", "1");
    let started = Instant::now();
    let mut child = cmd.spawn().map_err(|e| RunError::Spawn(lmp.display().to_string(), e))?;
    let stdout = child.stdout.take().expect("piped");
    // stderr is drained while LAMMPS runs (a full pipe would block it for ever); its last
    // lines are kept for the error message.
    let stderr = child.stderr.take().expect("piped");
    let err_reader = std::thread::spawn(move || {
        let mut tail: std::collections::VecDeque<String> = std::collections::VecDeque::new();
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            tail.push_back(line);
            if tail.len() > 50 {
                tail.pop_front();
            }
        }
        tail.into_iter().collect::<Vec<String>>()
    });
    let (tx, rx) = std::sync::mpsc::channel::<String>();
    let reader = std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let mut last_lines: Vec<String> = vec![];
    let mut results: Vec<String> = vec![];
    let status = loop {
        while let Ok(line) = rx.try_recv() {
            if let Some(step) = line.split_whitespace().next().and_then(|w| w.parse::<u64>().ok()) {
                progress(step);
            }
            if line.starts_with("GRANCLUST_RESULT") {
                results.push(line.clone());
            }
            last_lines.push(line);
            if last_lines.len() > 50 {
                last_lines.remove(0);
            }
        }
        if crate::interrupt::requested() {
            let _ = child.kill();
            let _ = child.wait();
            let _ = err_reader.join();
            return Err(RunError::Interrupted);
        }
        if let Some(s) = child.try_wait().map_err(|e| RunError::Spawn(lmp.display().to_string(), e))? {
            break s;
        }
        if let Some(limit) = time_limit
            && started.elapsed().as_secs_f64() > limit
        {
            let _ = child.kill();
            let _ = child.wait();
            let _ = err_reader.join();
            return Err(RunError::TimeLimit(limit));
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let _ = reader.join();
    while let Ok(line) = rx.try_recv() {
        if line.starts_with("GRANCLUST_RESULT") {
            results.push(line.clone());
        }
        last_lines.push(line);
    }
    let err_lines = err_reader.join().unwrap_or_default();
    if !status.success() {
        let last_error = last_lines
            .iter()
            .chain(err_lines.iter())
            .rev()
            .find(|l| l.contains("ERROR"))
            .cloned()
            .or_else(|| last_lines.last().cloned())
            .unwrap_or_else(|| "no output".into());
        return Err(RunError::Failed { status: status.to_string(), last_error });
    }
    Ok((started.elapsed().as_secs_f64(), results))
}
