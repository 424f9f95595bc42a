//! Running `lmp` with std::process: find it, stream its progress, stop it on a time limit,
//! keep whatever it wrote when it fails.

use crate::error::LammpsError;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Catches Ctrl-C (SIGINT/SIGTERM) for the rest of the process, so that a LAMMPS run can be
/// stopped and its partial output converted instead of the whole program dying.
pub fn catch_interrupts() {
    crate::interrupt::install();
}

/// Finds `lmp`: an explicit path (which must exist and run: `lmp -h` is tried), else the PATH.
pub fn find(explicit: Option<&Path>) -> Result<PathBuf, LammpsError> {
    if let Some(p) = explicit {
        let name = p.display().to_string();
        if !p.is_file() {
            return Err(LammpsError::Explicit(name, "no such file".into()));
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
            Ok(s) => Err(LammpsError::Explicit(name, format!("`{} -h` exited with {s}; is it LAMMPS?", p.display()))),
            Err(e) => Err(LammpsError::Explicit(name, format!("cannot run it: {e}"))),
        };
    }
    on_path("lmp").ok_or_else(|| LammpsError::NotFound("lmp".into()))
}

/// `lmp` for work that can go on without LAMMPS (a cross-check compares the engine with the
/// theory alone): an explicit path that is missing or does not run is the error; with none
/// given, `lmp` on PATH, or `Ok(Err(why))` when PATH has none, for the caller to say it skips
/// LAMMPS.
pub fn find_or_skip(explicit: Option<&Path>) -> Result<Result<PathBuf, LammpsError>, LammpsError> {
    match find(explicit) {
        Err(e) if explicit.is_some() => Err(e),
        found => Ok(found),
    }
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
fn mpirun(n: u32, lmp: &Path) -> Result<Command, LammpsError> {
    let launcher = on_path("mpirun").ok_or(LammpsError::NoMpirun(n))?;
    let mut c = Command::new(launcher);
    c.args(["-np", &n.to_string()]);
    let cores = crate::pool::cores() as u32;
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

/// The error for a run stopped by `why`.
fn stopped(why: Stop, restart: bool) -> LammpsError {
    match why {
        Stop::Interrupt => LammpsError::Interrupted { restart },
        Stop::TimeLimit(limit) => LammpsError::TimeLimit { limit, restart },
    }
}

/// Puts LAMMPS in its own process group, so that Ctrl-C at a terminal reaches granclust alone
/// (which then asks the deck to stop and write a restart file) instead of killing LAMMPS
/// mid-step; and has the kernel send it SIGTERM if granclust dies without cleaning up
/// (`prctl(PR_SET_PDEATHSIG)`, Linux), so that no orphaned LAMMPS goes on writing into a run
/// directory.
fn detach(cmd: &mut Command) {
    use std::os::unix::process::CommandExt;
    cmd.process_group(0);
    #[cfg(target_os = "linux")]
    // SAFETY: the closure runs in the child between fork and exec and calls only prctl, which
    // is async-signal-safe.
    unsafe {
        cmd.pre_exec(|| {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
}

/// Seconds LAMMPS spent inside its `run` loops and the steps they took (the sums of the
/// "Loop time of X on P procs for K steps" lines of the log `dir/log`): the cost of time
/// stepping without start-up, reading and set-up.
pub fn loop_seconds(dir: &Path, log: &str) -> Option<(f64, u64)> {
    let text = std::fs::read_to_string(dir.join(log)).ok()?;
    let loops: Vec<(f64, u64)> = text
        .lines()
        .filter_map(|l| l.strip_prefix("Loop time of "))
        .filter_map(|rest| {
            let w: Vec<&str> = rest.split_whitespace().collect();
            let seconds = w.first()?.parse::<f64>().ok()?;
            let steps = w.iter().position(|&x| x == "for").and_then(|i| w.get(i + 1)?.parse::<u64>().ok())?;
            Some((seconds, steps))
        })
        .collect();
    (!loops.is_empty()).then(|| loops.iter().fold((0.0, 0), |(s, k), &(a, b)| (s + a, k + b)))
}

/// The file whose existence asks a granclust deck to stop, write a restart file and quit.
pub const STOP_FILE: &str = "stop.granclust";

/// The exit status of a granclust deck that stopped on [`STOP_FILE`] after writing a restart.
pub const STOPPED_STATUS: i32 = 3;

/// Seconds a deck gets to reach its next stop check and write its restart file before it is
/// killed.
pub const STOP_GRACE_SECONDS: f64 = 120.0;

/// One LAMMPS invocation: the input script and log in the run directory, the ranks, a time
/// limit, and whether the script stops itself on [`STOP_FILE`] (granclust decks do; other
/// scripts are killed on a stop).
#[derive(Debug, Clone, Copy)]
pub struct Invocation<'a> {
    /// The input script, relative to the directory.
    pub input: &'a str,
    /// The log file, relative to the directory.
    pub log: &'a str,
    /// MPI ranks (through `mpirun -np N` above 1).
    pub np: Option<u32>,
    /// Wall-clock seconds before the run is stopped.
    pub time_limit: Option<f64>,
    /// Whether the script watches [`STOP_FILE`].
    pub stoppable: bool,
}

impl Invocation<'_> {
    /// `in.granclust` logged to `log.lammps`, stoppable.
    pub fn deck(np: Option<u32>, time_limit: Option<f64>) -> Invocation<'static> {
        Invocation { input: "in.granclust", log: "log.lammps", np, time_limit, stoppable: true }
    }
}

/// Runs `in.granclust` in `dir`, calling `progress(step)` for every thermo line, optionally
/// through `mpirun -np N`. Returns the wall-clock seconds.
pub fn run(
    lmp: &Path,
    dir: &Path,
    np: Option<u32>,
    time_limit: Option<f64>,
    progress: impl FnMut(u64),
) -> Result<f64, LammpsError> {
    run_input(lmp, dir, &Invocation::deck(np, time_limit), progress).map(|(s, _)| s)
}

/// Why the run loop below is stopping LAMMPS.
#[derive(Clone, Copy)]
enum Stop {
    Interrupt,
    TimeLimit(f64),
}

/// What LAMMPS printed on stdout, as far as the run loop keeps it: the last 50 lines (for an
/// error message) and every `GRANCLUST_RESULT` line.
#[derive(Default)]
struct Output {
    last_lines: Vec<String>,
    results: Vec<String>,
}

impl Output {
    fn take(&mut self, line: String) {
        if line.starts_with("GRANCLUST_RESULT") {
            self.results.push(line.clone());
        }
        self.last_lines.push(line);
        if self.last_lines.len() > 50 {
            self.last_lines.remove(0);
        }
    }

    /// The line that says why LAMMPS failed: its last `ERROR` line (stdout, then stderr's
    /// last lines), or its last line.
    fn last_error(&self, err_lines: &[String]) -> String {
        self.last_lines
            .iter()
            .chain(err_lines.iter())
            .rev()
            .find(|l| l.contains("ERROR"))
            .cloned()
            .or_else(|| self.last_lines.last().cloned())
            .unwrap_or_else(|| "no output".into())
    }
}

/// Threads that read the child's stdout into a channel and drain its stderr (a full pipe would
/// block it for ever), keeping stderr's last 50 lines for the error message.
type Readers = (std::sync::mpsc::Receiver<String>, std::thread::JoinHandle<()>, std::thread::JoinHandle<Vec<String>>);

fn readers(child: &mut std::process::Child) -> Readers {
    let stdout = child.stdout.take().expect("piped");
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
    (rx, reader, err_reader)
}

/// Why the run should stop now, if it should: a signal, or the time limit passed.
fn stop_reason(inv: &Invocation, started: Instant) -> Option<Stop> {
    if crate::interrupt::requested() {
        Some(Stop::Interrupt)
    } else {
        inv.time_limit.filter(|&l| started.elapsed().as_secs_f64() > l).map(Stop::TimeLimit)
    }
}

/// Runs one invocation in `dir`; returns the wall-clock seconds and the lines LAMMPS printed
/// that start with `GRANCLUST_RESULT`. On Ctrl-C, SIGTERM or the time limit a stoppable
/// script is asked to stop (it writes a restart file and quits within about a series row),
/// and killed only if it has not quit after [`STOP_GRACE_SECONDS`].
pub fn run_input(
    lmp: &Path,
    dir: &Path,
    inv: &Invocation,
    mut progress: impl FnMut(u64),
) -> Result<(f64, Vec<String>), LammpsError> {
    let mut cmd = match inv.np {
        Some(n) if n > 1 => mpirun(n, lmp)?,
        _ => Command::new(lmp),
    };
    let _ = std::fs::remove_file(dir.join(STOP_FILE));
    cmd.args(["-in", inv.input, "-log", inv.log]).current_dir(dir).stdout(Stdio::piped()).stderr(Stdio::piped());
    cmd.env("OMP_NUM_THREADS", "1");
    detach(&mut cmd);
    let started = Instant::now();
    let mut child = cmd.spawn().map_err(|e| LammpsError::Spawn(lmp.display().to_string(), e))?;
    let (rx, reader, err_reader) = readers(&mut child);
    let mut out = Output::default();
    let mut stopping: Option<(Stop, Instant)> = None;
    // Kills the child when it cannot (or did not) stop by itself.
    let kill = |child: &mut std::process::Child, err_reader: std::thread::JoinHandle<Vec<String>>, why: Stop| {
        let _ = child.kill();
        let _ = child.wait();
        let _ = err_reader.join();
        let _ = std::fs::remove_file(dir.join(STOP_FILE));
        stopped(why, false)
    };
    // `progress` hears of every thermo line and, between them, of the last step every 2 s
    // (so that its owner can tend the run directory while LAMMPS runs).
    let (mut last_step, mut last_call) = (0, Instant::now());
    let status = loop {
        if last_call.elapsed() > Duration::from_secs(2) {
            progress(last_step);
            last_call = Instant::now();
        }
        while let Ok(line) = rx.try_recv() {
            if let Some(step) = line.split_whitespace().next().and_then(|w| w.parse::<u64>().ok()) {
                progress(step);
                (last_step, last_call) = (step, Instant::now());
            }
            out.take(line);
        }
        if let Some(s) = child.try_wait().map_err(|e| LammpsError::Spawn(lmp.display().to_string(), e))? {
            break s;
        }
        if stopping.is_none()
            && let Some(why) = stop_reason(inv, started)
        {
            // A stoppable deck sees the file at its next series row; anything else is killed.
            if inv.stoppable && std::fs::write(dir.join(STOP_FILE), b"stop\n").is_ok() {
                stopping = Some((why, Instant::now()));
            } else {
                return Err(kill(&mut child, err_reader, why));
            }
        }
        if let Some((why, since)) = stopping
            && since.elapsed().as_secs_f64() > STOP_GRACE_SECONDS
        {
            return Err(kill(&mut child, err_reader, why));
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let _ = reader.join();
    let err_lines = err_reader.join().unwrap_or_default();
    if let Some((why, _)) = stopping
        && !status.success()
    {
        let _ = std::fs::remove_file(dir.join(STOP_FILE));
        return Err(stopped(why, status.code() == Some(STOPPED_STATUS)));
    }
    while let Ok(line) = rx.try_recv() {
        out.take(line);
    }
    if !status.success() {
        return Err(LammpsError::Failed { status: status.to_string(), last_error: out.last_error(&err_lines) });
    }
    Ok((started.elapsed().as_secs_f64(), out.results))
}
